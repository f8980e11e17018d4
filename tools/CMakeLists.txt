# tools/: host programs users run (./momenta sil, DBC log decoding, VM and firmware runners).
# Each folder is picked up once it has a CMakeLists.txt.
foreach(tool sil dbc vm firmware can traces)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()
