// momenta-sil — staging_cleanup.h: remove staging directories on SIGINT/SIGTERM/SIGHUP.
#include <momenta/sim/runner/staging_cleanup.h>

#include <dirent.h>
#include <fcntl.h>
#include <limits.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstddef>
#include <cstring>
#include <atomic>
#include <mutex>

namespace momenta::sil_runner {
namespace {

// Written by the main thread before g_used[i] is set; read by the handler only where set.
char g_paths[kStagingSlots][PATH_MAX];
volatile std::sig_atomic_t g_used[kStagingSlots];
const int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

// Removes the entries of the open directory `dir`, descending `depth` more levels. Only
// async-signal-safe calls (POSIX.1-2008 list; getdents64 is the Linux system call that
// readdir is built on, without readdir's malloc). Unlinking while reading may skip
// entries, so passes repeat until one removes nothing.
void remove_entries(int dir, int depth) {
  alignas(alignof(struct dirent64)) char buffer[4096];
  for (int pass = 0; pass < 16; ++pass) {
    bool removed = false;
    if (::lseek(dir, 0, SEEK_SET) != 0) return;
    for (;;) {
      const ssize_t n = ::getdents64(dir, buffer, sizeof buffer);
      if (n <= 0) break;
      for (ssize_t at = 0; at < n;) {
        const auto* entry = reinterpret_cast<const struct dirent64*>(buffer + at);
        at += entry->d_reclen;
        const char* name = entry->d_name;
        if (std::strcmp(name, ".") == 0 || std::strcmp(name, "..") == 0) continue;
        if (::unlinkat(dir, name, 0) == 0) {
          removed = true;
          continue;
        }
        if (errno != EISDIR || depth <= 0) continue;
        const int sub = ::openat(dir, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
        if (sub >= 0) {
          remove_entries(sub, depth - 1);
          ::close(sub);
        }
        if (::unlinkat(dir, name, AT_REMOVEDIR) == 0) removed = true;
      }
    }
    if (!removed) return;
  }
}

extern "C" void remove_staging_and_die(int sig) {
  for (int i = 0; i < kStagingSlots; ++i) {
    if (g_used[i] == 0) continue;
    const int dir = ::open(g_paths[i], O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (dir >= 0) {
      remove_entries(dir, 2);
      ::close(dir);
    }
    ::rmdir(g_paths[i]);
  }
  // Die of the same signal (default action), so the parent sees WIFSIGNALED(sig).
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  ::raise(sig);
}

void install_handler() {
  for (const int sig : kSignals) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler == SIG_IGN) continue;  // keep "ignored"
    struct sigaction act {};
    act.sa_handler = remove_staging_and_die;
    sigemptyset(&act.sa_mask);
    for (const int other : kSignals) sigaddset(&act.sa_mask, other);  // one cleanup at a time
    ::sigaction(sig, &act, nullptr);
  }
}

std::mutex g_mutex;  // registrations from several threads (the handler takes no lock)

}  // namespace

int register_staging_dir(const std::string& dir) {
  if (dir.empty() || dir.size() >= PATH_MAX) return -1;
  std::lock_guard<std::mutex> lock(g_mutex);
  static std::once_flag installed;
  std::call_once(installed, install_handler);
  for (int i = 0; i < kStagingSlots; ++i) {
    if (g_used[i] != 0) continue;
    std::memcpy(g_paths[i], dir.c_str(), dir.size() + 1);
    std::atomic_signal_fence(std::memory_order_seq_cst);  // the path is complete before the flag
    g_used[i] = 1;
    return i;
  }
  return -1;
}

void unregister_staging_dir(int slot) {
  if (slot < 0 || slot >= kStagingSlots) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  g_used[slot] = 0;
}

}  // namespace momenta::sil_runner
