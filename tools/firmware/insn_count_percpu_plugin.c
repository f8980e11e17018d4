/* momenta-qemu-insn-percpu: the instruction-counting plugin (insn_count_plugin.c) for a
 * board with several vCPUs (mps2-an521: two Cortex-M33), one count per vCPU.
 *
 *   qemu-system-arm -icount ... -plugin libmomenta-qemu-insn-percpu.so,begin=0xADDR,end=0xADDR[,begin=..,end=..],out=FILE
 *
 * Each vCPU's passes from the first instruction at a `begin` address to the first at an
 * `end` address are counted in that vCPU's own instructions (up to 4 of each: one pair per
 * image, each core brackets its per-cycle work with its image's marker functions). QEMU 7.2's inline counter is one memory word for all vCPUs, so the
 * counter is attributed: a TB-entry callback notes which vCPU runs, and when another vCPU
 * starts a block the instructions counted since the last switch are credited to the one
 * that ran them. Exact under round-robin TCG (one vCPU at a time: -icount forces it; the
 * runner always passes -icount), the way the inline add of every translated instruction is
 * exact. FILE: "<vcpu> <pass> <instructions>" per pass, then "total <vcpu> <instructions>".
 *
 * The plugin API subset and the argument parsing are qemu_plugin_api.h (shared with the
 * single-vCPU plugin). */
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "qemu_plugin_api.h"

QEMU_PLUGIN_EXPORT int qemu_plugin_version = 1;

#define MAX_VCPUS 8
#define MAX_PASSES 65536
static uint64_t g_executed;            /* inline counter: every vCPU's instructions */
static uint64_t g_switch_mark;         /* g_executed when g_running started its block run */
static unsigned g_running = 0;         /* the vCPU that ran since g_switch_mark */
static uint64_t g_credited[MAX_VCPUS]; /* instructions credited per vCPU up to g_switch_mark */
static uint64_t g_snapshot[MAX_VCPUS];
static int g_in_pass[MAX_VCPUS];
static uint32_t g_pass_vcpu[MAX_PASSES];
static uint64_t g_pass_count[MAX_PASSES];
static size_t g_n;
static int g_overflow, g_bad_vcpu;
#define MAX_MARKERS 4
static uint64_t g_begin_addr[MAX_MARKERS], g_end_addr[MAX_MARKERS];
static int g_n_begin, g_n_end;
static char g_out_path[4096];

static uint64_t executed_by(unsigned vcpu) {
  return g_credited[vcpu] + (vcpu == g_running ? g_executed - g_switch_mark : 0u);
}

static void on_tb(unsigned int vcpu, void* userdata) {
  (void)userdata;
  if (vcpu >= MAX_VCPUS) {
    g_bad_vcpu = 1;
    return;
  }
  if (vcpu != g_running) {
    g_credited[g_running] += g_executed - g_switch_mark;
    g_switch_mark = g_executed;
    g_running = vcpu;
  }
}

static void on_begin(unsigned int vcpu, void* userdata) {
  (void)userdata;
  if (vcpu >= MAX_VCPUS) return;
  g_snapshot[vcpu] = executed_by(vcpu);
  g_in_pass[vcpu] = 1;
}

static void on_end(unsigned int vcpu, void* userdata) {
  (void)userdata;
  if (vcpu >= MAX_VCPUS || !g_in_pass[vcpu]) return;
  g_in_pass[vcpu] = 0;
  if (g_n == MAX_PASSES) {
    g_overflow = 1;
    return;
  }
  g_pass_vcpu[g_n] = vcpu;
  g_pass_count[g_n] = executed_by(vcpu) - g_snapshot[vcpu];
  ++g_n;
}

static void on_translate(qemu_plugin_id_t id, struct qemu_plugin_tb* tb) {
  (void)id;
  /* registered first: runs before the block's first instruction (and its markers) */
  qemu_plugin_register_vcpu_tb_exec_cb(tb, on_tb, QEMU_PLUGIN_CB_NO_REGS, NULL);
  const size_t n = qemu_plugin_tb_n_insns(tb);
  for (size_t i = 0; i < n; ++i) {
    struct qemu_plugin_insn* insn = qemu_plugin_tb_get_insn(tb, i);
    const uint64_t addr = qemu_plugin_insn_vaddr(insn);
    for (int m = 0; m < g_n_begin; ++m) {
      if (addr == g_begin_addr[m]) qemu_plugin_register_vcpu_insn_exec_cb(insn, on_begin, QEMU_PLUGIN_CB_NO_REGS, NULL);
    }
    for (int m = 0; m < g_n_end; ++m) {
      if (addr == g_end_addr[m]) qemu_plugin_register_vcpu_insn_exec_cb(insn, on_end, QEMU_PLUGIN_CB_NO_REGS, NULL);
    }
    qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &g_executed, 1);
  }
}

static void write_counts(FILE* f) {
  size_t pass[MAX_VCPUS] = {0};
  for (size_t i = 0; i < g_n; ++i) fprintf(f, "%u %zu %" PRIu64 "\n", g_pass_vcpu[i], pass[g_pass_vcpu[i]]++, g_pass_count[i]);
  g_credited[g_running] += g_executed - g_switch_mark;
  g_switch_mark = g_executed;
  for (unsigned v = 0; v < MAX_VCPUS; ++v) {
    if (g_credited[v] != 0u) fprintf(f, "total %u %" PRIu64 "\n", v, g_credited[v]);
  }
  if (g_overflow) fprintf(f, "error more than %d passes: the rest were not recorded\n", MAX_PASSES);
  if (g_bad_vcpu) fprintf(f, "error a vCPU index >= %d: its instructions were not attributed\n", MAX_VCPUS);
}

static void on_plugin_exit(qemu_plugin_id_t id, void* userdata) {
  (void)id;
  (void)userdata;
  plugin_write_output(g_out_path, "momenta-qemu-insn-percpu", write_counts);
}

int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t* info, int argc, char** argv) {
  (void)info;
  for (int i = 0; i < argc; ++i) {
    const char* v;
    if ((v = plugin_option(argv[i], "begin"))) {
      if (g_n_begin == MAX_MARKERS || !plugin_parse_address(v, &g_begin_addr[g_n_begin])) {
        fprintf(stderr, "momenta-qemu-insn-percpu: begin=%s: not an address, or more than %d\n", v, MAX_MARKERS);
        return -1;
      }
      ++g_n_begin;
    } else if ((v = plugin_option(argv[i], "end"))) {
      if (g_n_end == MAX_MARKERS || !plugin_parse_address(v, &g_end_addr[g_n_end])) {
        fprintf(stderr, "momenta-qemu-insn-percpu: end=%s: not an address, or more than %d\n", v, MAX_MARKERS);
        return -1;
      }
      ++g_n_end;
    } else if ((v = plugin_option(argv[i], "out"))) {
      snprintf(g_out_path, sizeof g_out_path, "%s", v);
    } else {
      fprintf(stderr, "momenta-qemu-insn-percpu: unknown argument '%s' (begin=ADDR,end=ADDR,out=FILE)\n", argv[i]);
      return -1;
    }
  }
  if (g_n_begin == 0 || g_n_end == 0 || g_out_path[0] == '\0') {
    fprintf(stderr, "momenta-qemu-insn-percpu: needs begin=ADDR,end=ADDR,out=FILE (addresses as numbers)\n");
    return -1;
  }
  qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
  qemu_plugin_register_atexit_cb(id, on_plugin_exit, NULL);
  return 0;
}
