// momenta-sil — staging directories removed when the process is killed by a signal.
//
// A run writes into DIR/.staging-<pid>/ (outputs.h) and a quality report into
// DIR/.staging-quality-<pid>/ (quality.h); a normal or failed run removes them itself. On
// SIGINT, SIGTERM or SIGHUP the handler installed here removes every registered staging
// directory (its files and one level of subdirectories, e.g. plots/) with async-signal-safe
// calls only (open, getdents64, unlinkat, close, rmdir), then re-raises the signal with its
// default action, so the exit status still says "killed by SIGxxx". A signal that was
// ignored when the first directory was registered (nohup, a background job of a shell
// without job control) stays ignored.
#pragma once

#include <string>

namespace momenta::sil_runner {

// Registers `dir` for removal on a fatal signal and installs the handler (once). Returns a
// slot for unregister_staging_dir, or -1 when `dir` cannot be registered (path longer than
// PATH_MAX or all kStagingSlots in use): the directory is then only removed by the caller.
int register_staging_dir(const std::string& dir);
// Forgets the slot (call after the directory was removed or moved; -1 is ignored).
void unregister_staging_dir(int slot);

constexpr int kStagingSlots = 8;

}  // namespace momenta::sil_runner
