/* The part both QEMU instruction-counting plugins share (insn_count_plugin.c, one count;
 * insn_count_percpu_plugin.c, one count per vCPU), written once: the plugin API subset they
 * call and the parsing of their "key=value" arguments.
 *
 * Debian's QEMU 7.2 loads plugins but ships no qemu-plugin.h: the few API entry points
 * used are declared here from the documented plugin API (version 1, docs/devel/tcg-plugins;
 * QEMU 7.2 include/qemu/qemu-plugin.h semantics). */
#ifndef MOMENTA_QEMU_PLUGIN_API_H
#define MOMENTA_QEMU_PLUGIN_API_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
void qemu_plugin_register_vcpu_tb_exec_cb(struct qemu_plugin_tb* tb, qemu_plugin_vcpu_udata_cb_t cb,
                                          enum qemu_plugin_cb_flags flags, void* userdata);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb* tb);
struct qemu_plugin_insn* qemu_plugin_tb_get_insn(const struct qemu_plugin_tb* tb, size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn* insn);
void qemu_plugin_register_vcpu_insn_exec_cb(struct qemu_plugin_insn* insn, qemu_plugin_vcpu_udata_cb_t cb,
                                            enum qemu_plugin_cb_flags flags, void* userdata);
void qemu_plugin_register_vcpu_insn_exec_inline(struct qemu_plugin_insn* insn, enum qemu_plugin_op op, void* ptr,
                                                uint64_t imm);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb, void* userdata);
#define QEMU_PLUGIN_EXPORT __attribute__((visibility("default")))
/* the plugin's entry point, defined by each plugin */
QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t* info, int argc, char** argv);

/* "key=value" -> value if the key matches, else NULL. */
static inline const char* plugin_option(const char* arg, const char* key) {
  const size_t n = strlen(key);
  return strncmp(arg, key, n) == 0 && arg[n] == '=' ? arg + n + 1 : NULL;
}

/* A marker address given as a number (0x... or decimal); 0 when the text is not one. */
static inline int plugin_parse_address(const char* text, uint64_t* out) {
  char* end = NULL;
  const unsigned long long v = strtoull(text, &end, 0);
  if (end == text || *end != '\0') return 0;
  *out = (uint64_t)v & ~(uint64_t)1; /* a Thumb symbol's bit 0 is not part of the address */
  return 1;
}

/* At exit: `write` fills the file named by out=; one that cannot be opened is said on stderr
 * (the runner then finds no counts and fails). */
static inline void plugin_write_output(const char* path, const char* plugin, void (*write)(FILE* f)) {
  FILE* f = fopen(path, "w");
  if (!f) {
    fprintf(stderr, "%s: cannot write '%s'\n", plugin, path);
    return;
  }
  write(f);
  fclose(f);
}

#endif
