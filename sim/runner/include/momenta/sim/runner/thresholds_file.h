// Calibrated thresholds files (`./momenta calibrate ... --out FILE`, format momenta-thresholds/1,
// tools/sil/README.md): the one reader, shared by the scenario loader (detector.thresholds_file),
// the quality report (--thresholds) and the controller program (momenta-controller --thresholds).
// Host code (std::string, nlohmann-json); the node itself stays free of I/O and takes the values
// through its Config.
#pragma once

#include <string>
#include <vector>

namespace momenta::sil_runner {

// Reads contact_Nm / collision_Nm of `path` for a robot named `robot_name` with `dof` joints.
// false + why (path and reason): missing file, not JSON, no "robot" string, another robot, a
// missing array, a wrong joint count, a value that is not a finite number > 0, or
// collision_Nm[j] <= contact_Nm[j].
bool read_thresholds_file(const std::string& path, const std::string& robot_name, int dof,
                          std::vector<double>& contact, std::vector<double>& collision, std::string& why);

}  // namespace momenta::sil_runner
