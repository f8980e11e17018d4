# tests/core/: proof of core/ (residuals, observers, detection, isolation, identification,
# the collision pipeline).
# Each area has its own folder, picked up once it has a CMakeLists.txt.
foreach(area trig residuals estimation detection fixed_point control reaction pipeline contract)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
