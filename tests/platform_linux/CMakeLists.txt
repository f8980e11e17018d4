# tests/platform_linux: loop timer and runner on a fake clock (exact, cannot flake), the
# histogram against a sorted reference, the report sink, the watchdog logic and thread,
# and the Linux RT set-up with its fallback.
if(NOT TARGET momenta_platform_linux)
  return()
endif()
find_package(Threads REQUIRED)
momenta_add_cpputest(platform_loop_timer SOURCES test_loop_timer.cpp
                     LIBS momenta_platform_hal LABELS platform_linux)
momenta_add_cpputest(platform_histogram SOURCES test_histogram.cpp
                     LIBS momenta_platform_hal LABELS platform_linux)
momenta_add_cpputest(platform_report_sink SOURCES test_report_sink.cpp
                     LIBS momenta_platform_hal Threads::Threads LABELS platform_linux)
momenta_add_cpputest(platform_linux_rt SOURCES test_watchdog.cpp test_linux_realtime.cpp
                     LIBS momenta_platform_linux LABELS platform_linux)
# A stuck RT loop end to end: watchdog thread -> hold frame + fault::kWatchdog.
momenta_add_cpputest(platform_stuck_loop SOURCES test_stuck_loop_reaction.cpp
                     LIBS momenta_platform_linux momenta_can_loopback momenta_can_catalogue
                     LABELS platform_linux)
# The per-cycle path allocates nothing: malloc/calloc/realloc wrapped at link time and
# counted inside a scope (test_no_heap.cpp).
momenta_add_cpputest(platform_no_heap SOURCES test_no_heap.cpp
                     LIBS momenta_platform_linux momenta_can_fake momenta_can_loopback
                     LABELS platform_linux)
target_link_options(platform_no_heap PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc
                    -Wl,--wrap=realloc)
