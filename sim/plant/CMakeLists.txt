# sim/plant/: the software-in-the-loop plant (rigid/elastic arm, friction, contacts,
# sensors). Host only: it simulates the world a target build talks to, so a cross build
# (MOMENTA_TARGET_ONLY) skips it.
if(MOMENTA_TARGET_ONLY)
  return()
endif()

# momenta_sil_plant: header-only (include/momenta/sim/plant/{plant,contacts,sensors}.h).
add_library(momenta_sil_plant INTERFACE)
target_include_directories(momenta_sil_plant INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(momenta_sil_plant INTERFACE momenta_core momenta_platform_hal Eigen3::Eigen)
