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
 * The plugin API subset and the argument parsing are qemu_plugin_api.h (shared with the
 * per-vCPU plugin). Single vCPU (Cortex-M boards have one). */
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "qemu_plugin_api.h"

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

static void write_counts(FILE* f) {
  for (size_t i = 0; i < g_n; ++i) {
    const uint64_t* row = &g_counts[i * ROW];
    fprintf(f, "%zu %" PRIu64, i, row[0]);
    for (uint64_t s = 0; s < row[1] && s < MAX_SEGMENTS; ++s) fprintf(f, " %" PRIu64, row[2 + s]);
    fprintf(f, "\n");
  }
  fprintf(f, "total %" PRIu64 "\n", g_executed);
  if (g_failed == 1) fprintf(f, "error out of memory: passes after %zu were not recorded\n", g_n);
  if (g_failed == 2) fprintf(f, "error a pass had more than %d segments: the rest were not recorded\n", MAX_SEGMENTS);
}

static void on_plugin_exit(qemu_plugin_id_t id, void* userdata) {
  (void)id;
  (void)userdata;
  plugin_write_output(g_out_path, "momenta-qemu-insn", write_counts);
  free(g_counts);
}

int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t* info, int argc, char** argv) {
  (void)info;
  int have_begin = 0, have_end = 0;
  for (int i = 0; i < argc; ++i) {
    const char* v;
    if ((v = plugin_option(argv[i], "begin"))) {
      have_begin = plugin_parse_address(v, &g_begin_addr);
      if (!have_begin) fprintf(stderr, "momenta-qemu-insn: begin=%s is not an address\n", v);
    } else if ((v = plugin_option(argv[i], "end"))) {
      have_end = plugin_parse_address(v, &g_end_addr);
      if (!have_end) fprintf(stderr, "momenta-qemu-insn: end=%s is not an address\n", v);
    } else if ((v = plugin_option(argv[i], "mark"))) {
      g_have_mark = plugin_parse_address(v, &g_mark_addr);
      if (!g_have_mark) {
        fprintf(stderr, "momenta-qemu-insn: mark=%s is not an address\n", v);
        return -1;
      }
    } else if ((v = plugin_option(argv[i], "out"))) {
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
