/* momenta-qemu-insn: a QEMU TCG plugin that counts the guest instructions executed
 * between two marker addresses, once per pass (tools/firmware/README.md), optionally split
 * at a third marker address executed inside the pass (the pipeline's stages).
 *
 *   qemu-system-arm ... -plugin libmomenta-qemu-insn.so,begin=0xADDR,end=0xADDR,out=FILE[,mark=0xADDR]
 *
 * Every translated instruction gets an inline "counter += 1" (exact: counted when it
 * executes, also when a block is left early). The first instruction of the function at
 * `begin` takes a snapshot of the counter, the first instruction at `end` appends
 * (counter - snapshot) to the list, so one value = the instructions from the begin marker
 * up to (not including) the end marker: the control cycle plus the few instructions of
 * the begin marker itself, the same every cycle. With mark=ADDR, each execution of ADDR
 * inside a pass closes a segment (counter - previous split), and the end marker closes the
 * last one. At exit FILE gets one line per pass ("<pass index> <instructions>" followed,
 * with mark=, by the segments' instructions: they sum to the pass's) and "total
 * <instructions of the whole run>".
 *
 * Debian's QEMU 7.2 loads plugins but ships no qemu-plugin.h: the few API entry points
 * used are declared below from the documented plugin API (version 1, docs/devel/tcg-plugins).
 * Single vCPU (Cortex-M boards have one). */
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- the QEMU plugin API subset (QEMU 7.2 include/qemu/qemu-plugin.h semantics) ---- */
typedef uint64_t qemu_plugin_id_t;
typedef struct qemu_info_t qemu_info_t; /* not read */
struct qemu_plugin_tb;
struct qemu_plugin_insn;
enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS = 0 };
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 = 0 };
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb* tb);
typedef void (*qemu_plugin_vcpu_udata_cb_t)(unsigned int vcpu_index, void* userdata);
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void* userdata);
void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, qemu_plugin_vcpu_tb_trans_cb_t cb);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb* tb);
struct qemu_plugin_insn* qemu_plugin_tb_get_insn(const struct qemu_plugin_tb* tb, size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn* insn);
void qemu_plugin_register_vcpu_insn_exec_cb(struct qemu_plugin_insn* insn, qemu_plugin_vcpu_udata_cb_t cb,
                                            enum qemu_plugin_cb_flags flags, void* userdata);
void qemu_plugin_register_vcpu_insn_exec_inline(struct qemu_plugin_insn* insn, enum qemu_plugin_op op, void* ptr,
                                                uint64_t imm);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb, void* userdata);
#define QEMU_PLUGIN_EXPORT __attribute__((visibility("default")))
/* ---- end of the API subset ---- */

QEMU_PLUGIN_EXPORT int qemu_plugin_version = 1;

static uint64_t g_executed;   /* instructions executed so far */
static uint64_t g_begin_addr, g_end_addr, g_mark_addr;
static int g_have_mark;
static uint64_t g_snapshot, g_split;
static int g_in_pass;
#define MAX_SEGMENTS 15
/* per pass: [0] = the pass's instructions, [1] = number of segments, [2..] = segments */
#define ROW (2 + MAX_SEGMENTS)
static uint64_t g_row[ROW];
static uint64_t* g_counts;
static size_t g_n, g_capacity;
static char g_out_path[4096];
static int g_failed; /* allocation failure: reported at exit, never silent */

static void on_begin(unsigned int vcpu, void* userdata) {
  (void)vcpu;
  (void)userdata;
  g_snapshot = g_executed;
  g_split = g_executed;
  g_row[1] = 0;
  g_in_pass = 1;
}

static void close_segment(void) {
  if (g_row[1] < MAX_SEGMENTS) g_row[2 + g_row[1]] = g_executed - g_split;
  else g_failed = 2; /* more splits than columns: reported at exit */
  ++g_row[1];
  g_split = g_executed;
}

static void on_mark(unsigned int vcpu, void* userdata) {
  (void)vcpu;
  (void)userdata;
  if (g_in_pass) close_segment();
}

static void on_end(unsigned int vcpu, void* userdata) {
  (void)vcpu;
  (void)userdata;
  if (!g_in_pass) return; /* an end without a begin is not a pass */
  g_in_pass = 0;
  if (g_have_mark) close_segment();
  g_row[0] = g_executed - g_snapshot;
  if (g_n == g_capacity) {
    size_t capacity = g_capacity ? 2 * g_capacity : 1024;
    uint64_t* grown = realloc(g_counts, capacity * ROW * sizeof *grown);
    if (!grown) {
      g_failed = 1;
      return;
    }
    g_counts = grown;
    g_capacity = capacity;
  }
  memcpy(&g_counts[g_n * ROW], g_row, sizeof g_row);
  ++g_n;
}

static void on_translate(qemu_plugin_id_t id, struct qemu_plugin_tb* tb) {
  (void)id;
  const size_t n = qemu_plugin_tb_n_insns(tb);
  for (size_t i = 0; i < n; ++i) {
    struct qemu_plugin_insn* insn = qemu_plugin_tb_get_insn(tb, i);
    const uint64_t addr = qemu_plugin_insn_vaddr(insn);
    /* The marker callbacks are registered before the inline add: they read the counter
     * before their own instruction is counted (the same for both markers). */
    if (addr == g_begin_addr) qemu_plugin_register_vcpu_insn_exec_cb(insn, on_begin, QEMU_PLUGIN_CB_NO_REGS, NULL);
    if (addr == g_end_addr) qemu_plugin_register_vcpu_insn_exec_cb(insn, on_end, QEMU_PLUGIN_CB_NO_REGS, NULL);
    if (g_have_mark && addr == g_mark_addr) {
      qemu_plugin_register_vcpu_insn_exec_cb(insn, on_mark, QEMU_PLUGIN_CB_NO_REGS, NULL);
    }
    qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &g_executed, 1);
  }
}

static void on_plugin_exit(qemu_plugin_id_t id, void* userdata) {
  (void)id;
  (void)userdata;
  FILE* f = fopen(g_out_path, "w");
  if (!f) {
    fprintf(stderr, "momenta-qemu-insn: cannot write '%s'\n", g_out_path);
    return;
  }
  for (size_t i = 0; i < g_n; ++i) {
    const uint64_t* row = &g_counts[i * ROW];
    fprintf(f, "%zu %" PRIu64, i, row[0]);
    for (uint64_t s = 0; s < row[1] && s < MAX_SEGMENTS; ++s) fprintf(f, " %" PRIu64, row[2 + s]);
    fprintf(f, "\n");
  }
  fprintf(f, "total %" PRIu64 "\n", g_executed);
  if (g_failed == 1) fprintf(f, "error out of memory: passes after %zu were not recorded\n", g_n);
  if (g_failed == 2) fprintf(f, "error a pass had more than %d segments: the rest were not recorded\n", MAX_SEGMENTS);
  fclose(f);
  free(g_counts);
}

/* "key=value" -> value if the key matches, else NULL. */
static const char* option(const char* arg, const char* key) {
  const size_t n = strlen(key);
  return strncmp(arg, key, n) == 0 && arg[n] == '=' ? arg + n + 1 : NULL;
}

static int parse_address(const char* text, uint64_t* out) {
  char* end = NULL;
  const unsigned long long v = strtoull(text, &end, 0);
  if (end == text || *end != '\0') return 0;
  *out = (uint64_t)v & ~(uint64_t)1; /* a Thumb symbol's bit 0 is not part of the address */
  return 1;
}

QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t* info, int argc, char** argv);
int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t* info, int argc, char** argv) {
  (void)info;
  int have_begin = 0, have_end = 0;
  for (int i = 0; i < argc; ++i) {
    const char* v;
    if ((v = option(argv[i], "begin"))) {
      have_begin = parse_address(v, &g_begin_addr);
      if (!have_begin) fprintf(stderr, "momenta-qemu-insn: begin=%s is not an address\n", v);
    } else if ((v = option(argv[i], "end"))) {
      have_end = parse_address(v, &g_end_addr);
      if (!have_end) fprintf(stderr, "momenta-qemu-insn: end=%s is not an address\n", v);
    } else if ((v = option(argv[i], "mark"))) {
      g_have_mark = parse_address(v, &g_mark_addr);
      if (!g_have_mark) {
        fprintf(stderr, "momenta-qemu-insn: mark=%s is not an address\n", v);
        return -1;
      }
    } else if ((v = option(argv[i], "out"))) {
      snprintf(g_out_path, sizeof g_out_path, "%s", v);
    } else {
      fprintf(stderr, "momenta-qemu-insn: unknown argument '%s' (begin=ADDR,end=ADDR,out=FILE[,mark=ADDR])\n", argv[i]);
      return -1;
    }
  }
  if (!have_begin || !have_end || g_out_path[0] == '\0') {
    fprintf(stderr, "momenta-qemu-insn: needs begin=ADDR,end=ADDR,out=FILE\n");
    return -1;
  }
  qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
  qemu_plugin_register_atexit_cb(id, on_plugin_exit, NULL);
  return 0;
}
