// momenta-sil — the per-joint columns of trace.csv (tests/sil/SCENARIO_FORMAT.md "Outputs").
// The run's own columns (trace_writer.h) and the extensions' (elastic.h, vsa.h,
// closed_arch_loop.h) follow one naming rule, "<prefix><joint>" with the joints numbered from
// 1, and one value order, joint 1 first: both are written here once, so a column's name and
// its values cannot disagree between the writers.
#pragma once

#include <string>
#include <vector>

namespace momenta::sil_runner {

// Appends the column names <prefix>1 .. <prefix><joints>.
inline void add_joint_columns(std::vector<std::string>& columns, const char* prefix, int joints) {
  for (int j = 1; j <= joints; ++j) columns.push_back(prefix + std::to_string(j));
}

// Appends x(0) .. x(size - 1), the values of the columns add_joint_columns named (x: a joint
// vector).
template <class X>
void append_joints(std::vector<double>& row, const X& x) {
  for (int j = 0; j < static_cast<int>(x.size()); ++j) row.push_back(x(j));
}

}  // namespace momenta::sil_runner
