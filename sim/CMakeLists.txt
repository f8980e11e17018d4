# sim/: the simulated world the controller is run against (host only; sim/README.md):
#   plant/   the SIL plant: rigid/elastic arm, friction, contacts, sensors (momenta_sil_plant)
#   drives/  SilDrivesNode: the plant behind simulated joint drives on CAN (momenta_sil_drives)
#   runner/  the scenario runner library (momenta_sil_runner; CLI: tools/sil)
# Nothing but tools/ and tests/ may include sim/ (tools/check_layers.sh, ctest layering_check).
if(MOMENTA_TARGET_ONLY)
  return()
endif()
add_subdirectory(plant)
add_subdirectory(drives)
if(MOMENTA_BUILD_TOOLS)
  add_subdirectory(runner)
endif()
