#include "momenta/platform/linux/linux_clock.h"

#include <errno.h>
#include <time.h>

namespace momenta {
namespace platform {
namespace linux_rt {

std::int64_t LinuxMonotonicClock::now_ns() const {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);  // cannot fail for CLOCK_MONOTONIC with a valid pointer
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

void LinuxAbsoluteSleeper::sleep_until_ns(std::int64_t t_ns) {
  if (t_ns < 0) return;
  struct timespec t;
  t.tv_sec = static_cast<time_t>(t_ns / 1000000000LL);
  t.tv_nsec = static_cast<long>(t_ns % 1000000000LL);
  // clock_nanosleep returns the error number (not -1/errno).
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
  }
}

}  // namespace linux_rt
}  // namespace platform
}  // namespace momenta
