# Included by the top level after drivers/, in every build (host and Cortex-M cross builds):
# every HAL header + the MCU-capable drivers (fake, loopback), templates instantiated, under
# product flags and -Wconversion (hal_target_check.cpp). Here, not in drivers/fake, because
# it checks hal/ and two drivers together: it sits above both, where the target checks live.
add_library(momenta_hal_target_check OBJECT ${CMAKE_CURRENT_LIST_DIR}/hal_target_check.cpp)
target_link_libraries(momenta_hal_target_check PRIVATE momenta_can_fake momenta_can_loopback)
momenta_product_flags(momenta_hal_target_check)
target_compile_options(momenta_hal_target_check PRIVATE -Wconversion -Wsign-conversion)
