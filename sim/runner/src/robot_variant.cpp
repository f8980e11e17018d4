// momenta-sil — re-exec into the runner variant built for a scenario's URDF robot
// (robot_variant.h). Host tool.
#include <momenta/sim/runner/robot_variant.h>
#include <momenta/sim/runner/scenario.h>

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#ifndef MOMENTA_SIL_SOURCE_DIR
#error "MOMENTA_SIL_SOURCE_DIR (the project source folder) must be defined by the build"
#endif
#ifndef MOMENTA_SIL_CODEGEN
#error "MOMENTA_SIL_CODEGEN (the momenta-codegen binary) must be defined by the build"
#endif
#ifndef MOMENTA_SIL_ROBOT_CACHE
#error "MOMENTA_SIL_ROBOT_CACHE (default cache folder of the variants) must be defined by the build"
#endif

namespace momenta::sil_runner {

namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

int run_in_robot_variant(int argc, char** argv) {
  // Every argument naming an existing .json file is a candidate scenario (the single
  // scenario, calibrate's scenarios, quality's --base); files whose "robot" is not an object
  // (a shipped name, a thresholds file) are skipped, and so are descriptions with problems:
  // the loader reports those with the rest of the file's problems.
  std::vector<RobotDescription> found;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::error_code ec;
    if (!ends_with(a, ".json") || !std::filesystem::is_regular_file(a, ec)) continue;
    std::ifstream in(a, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    RobotDescription d;
    std::vector<std::string> ignored;
    if (!read_robot_description(text.str(), a, d, ignored)) continue;
    bool seen = false;
    for (const auto& f : found) seen = seen || f.key == d.key;
    if (!seen) found.push_back(d);
  }
  if (found.empty()) return -1;
  if (found.size() > 1) {
    std::fprintf(stderr, "momenta-sil: the scenarios name %zu different URDF robots (%s, %s, ...): one robot per run\n",
                 found.size(), found[0].urdf.c_str(), found[1].urdf.c_str());
    return 2;
  }
  const RobotDescription& d = found.front();
  if (d.key == extra_robot_key()) return -1;
  const char* variant = std::getenv("MOMENTA_SIL_VARIANT");
  if (variant != nullptr && d.key == variant) {
    std::fprintf(stderr, "momenta-sil: internal error: the variant built for %s (key %s) does not have it compiled in\n",
                 d.urdf.c_str(), d.key.c_str());
    return 3;
  }
  const char* cache_env = std::getenv("MOMENTA_SIL_ROBOT_CACHE");
  const std::string cache = cache_env != nullptr && *cache_env != '\0' ? cache_env : MOMENTA_SIL_ROBOT_CACHE;
  const std::string script = std::string(MOMENTA_SIL_SOURCE_DIR) + "/tools/sil/robot_variant.sh";
  std::vector<std::string> args = {script, "--codegen", MOMENTA_SIL_CODEGEN, "--cache", cache, "--key", d.key,
                                   "--name", d.name, "--urdf", d.urdf, "--root", d.root, "--tip", d.tip};
  if (!d.config.empty()) {
    args.push_back("--config");
    args.push_back(d.config);
  }
  for (const auto& l : d.locks) {
    char v[40];
    std::snprintf(v, sizeof v, "%.17g", l.second);
    args.push_back("--lock");
    args.push_back(l.first + "=" + v);
  }
  args.push_back("--");
  for (int i = 1; i < argc; ++i) args.emplace_back(argv[i]);
  std::vector<char*> cargs;
  for (auto& s : args) cargs.push_back(s.data());
  cargs.push_back(nullptr);
  std::fflush(stdout);
  ::execv(script.c_str(), cargs.data());
  std::fprintf(stderr, "momenta-sil: cannot run %s: %s\n", script.c_str(), std::strerror(errno));
  return 3;
}

}  // namespace momenta::sil_runner
