// momenta-sil — elastic-joint additions to the outputs (elastic.cpp): the "elastic" block of
// summary.json and the plot plots/elastic_joint<j>.{svg,png} (residual r_j with its contact
// threshold and the measured τ_J, link and motor velocity q̇_j / θ̇_j, head acceleration and
// contact force). Both are empty for a rigid plant.
#pragma once

#include <momenta/sim/runner/run.h>
#include <momenta/sim/runner/scenario.h>

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace momenta::sil_runner {

// Adds summary["elastic"] (elastic_spec.h ElasticMetrics, and "versus" with the ratios).
void add_elastic_summary(const Scenario& s, const RunResult& r, nlohmann::ordered_json& summary);

// gnuplot commands appended to plots.gp (columns looked up by their trace header names);
// the file it writes is appended to `files` (relative to the output directory).
std::string elastic_plot_script(const Scenario& s, const RunResult& r, const std::string& ext,
                                std::vector<std::string>& files);

}  // namespace momenta::sil_runner
