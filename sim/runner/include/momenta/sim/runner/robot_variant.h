// momenta-sil — scenarios whose robot is a URDF ("robot": {"urdf": ...}, SCENARIO_FORMAT.md).
//
// The runner is a template over the generated model (run.cpp, quality.cpp), so a URDF robot
// needs a runner with its model compiled in: a *variant*. Before it loads anything, main()
// calls run_in_robot_variant(): when a scenario named on the command line describes a URDF
// robot other than the one compiled into this binary, it execs tools/sil/robot_variant.sh,
// which generates the model with momenta-codegen (its file:line messages and exit status 2
// pass through), configures and builds once the variant runner in
//   <cache>/sil-robot-<name>-<key>/   (cache: $MOMENTA_SIL_ROBOT_CACHE, default: the folder
//   holding the build tree, so the entry has its depth and ccache hits for the other files)
// (a Ninja tree of this project with MOMENTA_EXTRA_ROBOT set; later runs only let Ninja
// check it is up to date) and execs it with the same arguments.
#pragma once

namespace momenta::sil_runner {

// Returns -1 when this binary can run what the command line names (no URDF robot, or the
// one compiled in). Otherwise execs the variant builder and does not return, or returns an
// exit status (2: two different URDF robots on one command line; 3: the builder cannot be
// started or the variant does not have the robot) after printing why.
int run_in_robot_variant(int argc, char** argv);

}  // namespace momenta::sil_runner
