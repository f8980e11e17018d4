// momenta-codegen: URDF (+ robot config) -> momenta/robots/<ID>.h.
// Exit codes: 0 written; 2 bad input or usage (nothing written); 1 internal error.
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "chain.h"
#include "emit_header.h"
#include "robot_config.h"
#include "text_safety.h"

namespace {

using namespace momenta::codegen;

const char* kUsage =
    "usage: momenta-codegen --urdf FILE --root LINK --tip LINK --name ID --out DIR\n"
    "                       [--lock JOINT=VALUE ...] [--config FILE] [--gravity gx,gy,gz]\n"
    "                       [--fixed-point q31_32]\n"
    "Writes DIR/ID.h (atomically). See codegen/README.md. --fixed-point q31_32: refuse (exit 2,\n"
    "nothing written) a robot whose cycle_terms cannot be proven to fit Q31.32 within its limits.\n";

int usage_error(const std::string& why) {
  std::cerr << "momenta-codegen: " << why << "\n" << kUsage;
  return 2;
}

std::string basename_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

bool read_file(const std::string& path, std::string& bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream os;
  os << in.rdbuf();
  bytes = os.str();
  return true;
}

bool parse_number(const std::string& text, double& value) {
  char* end = nullptr;
  errno = 0;
  value = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size() && errno == 0 && std::isfinite(value);
}

// Creates DIR and its parents; `created` lists the ones this run made (innermost last), so a
// failed run can remove them again (remove_created).
bool make_dirs(const std::string& dir, std::vector<std::string>& created) {
  std::string partial;
  std::stringstream ss(dir);
  std::string part;
  if (!dir.empty() && dir[0] == '/') partial = "/";
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    partial += part + "/";
    if (mkdir(partial.c_str(), 0755) == 0) {
      created.push_back(partial);
    } else if (errno != EEXIST) {
      return false;
    }
  }
  return true;
}

void remove_created(const std::vector<std::string>& created) {
  for (auto it = created.rbegin(); it != created.rend(); ++it) rmdir(it->c_str());
}

// Write to a temporary file beside the target, then rename: readers never see half a file.
bool write_atomically(const std::string& path, const std::string& text, std::string& why) {
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) { why = "cannot create " + tmp + ": " + std::strerror(errno); return false; }
    out << text;
    out.flush();
    if (!out) { why = "cannot write " + tmp; std::remove(tmp.c_str()); return false; }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    why = "cannot rename " + tmp + " to " + path + ": " + std::strerror(errno);
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  ChainRequest request;
  std::string id, out_dir, config_path, gravity_text, fixed_point;
  std::string command = "momenta-codegen";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](std::string& dst) -> bool {
      if (i + 1 >= argc) return false;
      dst = argv[++i];
      return true;
    };
    std::string v;
    if (arg == "--help" || arg == "-h") { std::cout << kUsage; return 0; }
    if (arg != "--urdf" && arg != "--root" && arg != "--tip" && arg != "--name" && arg != "--out" &&
        arg != "--lock" && arg != "--config" && arg != "--gravity" && arg != "--fixed-point")
      return usage_error("unknown argument '" + arg + "'");
    if (!value(v)) return usage_error(arg + " needs a value");
    if (arg == "--urdf") { request.urdf_path = v; command += " --urdf " + basename_of(v); }
    else if (arg == "--root") { request.root_link = v; command += " --root " + v; }
    else if (arg == "--tip") { request.tip_link = v; command += " --tip " + v; }
    else if (arg == "--name") { id = v; command += " --name " + v; }
    else if (arg == "--out") out_dir = v;
    else if (arg == "--config") { config_path = v; command += " --config " + basename_of(v); }
    else if (arg == "--gravity") { gravity_text = v; command += " --gravity " + v; }
    else if (arg == "--fixed-point") {
      // a check, not an output option: the header is the same with or without it
      if (v != "q31_32") return usage_error("--fixed-point: only q31_32 is known, got '" + v + "'");
      fixed_point = v;
    }
    else if (arg == "--lock") {
      const auto eq = v.find('=');
      double value_num = 0.0;
      if (eq == std::string::npos || eq == 0 || !parse_number(v.substr(eq + 1), value_num))
        return usage_error("--lock expects JOINT=VALUE (a finite number), got '" + v + "'");
      if (request.locked_joints.count(v.substr(0, eq)))
        return usage_error("joint '" + v.substr(0, eq) + "' locked twice");
      request.locked_joints[v.substr(0, eq)] = value_num;
      command += " --lock " + v;
    }
  }
  if (request.urdf_path.empty()) return usage_error("--urdf is required");
  if (request.root_link.empty()) return usage_error("--root is required");
  if (request.tip_link.empty()) return usage_error("--tip is required");
  if (id.empty()) return usage_error("--name is required");
  if (out_dir.empty()) return usage_error("--out is required");
  std::string id_why;
  if (!valid_header_id(id, id_why)) return usage_error("--name " + display_name(id) + " " + id_why);

  std::array<double, 3> gravity{};
  if (!gravity_text.empty()) {
    std::stringstream ss(gravity_text);
    std::string part;
    int k = 0;
    while (std::getline(ss, part, ',')) {
      if (k >= 3 || !parse_number(part, gravity[static_cast<std::size_t>(k)]))
        return usage_error("--gravity expects gx,gy,gz (finite numbers), got '" + gravity_text + "'");
      ++k;
    }
    if (k != 3) return usage_error("--gravity expects gx,gy,gz, got '" + gravity_text + "'");
  }

  try {
    std::string urdf_bytes;
    if (!read_file(request.urdf_path, urdf_bytes)) {
      std::cerr << request.urdf_path << ": cannot read file: " << std::strerror(errno) << "\n";
      return 2;
    }
    Chain chain;
    InputError err;
    if (!load_chain(request, chain, err)) {
      std::cerr << err.message() << "\n";
      return 2;
    }
    RobotConfig config;
    default_robot_config(chain, config);
    HeaderOptions options;
    if (!config_path.empty()) {
      if (!load_robot_config(config_path, chain, config, err)) {
        std::cerr << err.message() << "\n";
        return 2;
      }
      std::string config_bytes;
      read_file(config_path, config_bytes);
      options.config_hash = fnv1a64_hex(config_bytes);
    }
    if (!gravity_text.empty()) config.gravity = gravity;
    for (const std::string& w : chain.warnings) std::cerr << "momenta-codegen: warning: " << w << "\n";

    options.id = id;
    options.urdf_name = basename_of(request.urdf_path);
    options.urdf_hash = fnv1a64_hex(urdf_bytes);
    options.command = command;
    FixedPointSummary proof;
    const std::string header = generate_robot_header(chain, config, options, &proof);
    // --fixed-point q31_32: the Q31.32 cycle (firmware --target cortex-m3) needs every
    // intermediate of cycle_terms and of the observer's solve (forward_dynamics_from_terms)
    // proven below 2^30 for all states within the limits (fixed_point_bounds.h); refused
    // otherwise, nothing written.
    if (!fixed_point.empty()) {
      const auto refuse = [&](const char* what, bool bounded, int unbounded, double max_abs) {
        std::cerr << request.urdf_path << ": cannot prove that " << what << " fits Q31.32 for every state within the limits: ";
        if (!bounded)
          std::cerr << unbounded << " intermediates have no bound (a joint without position, velocity or effort "
                    << "limit, a prismatic joint, or a body without positive definite inertia: lambda_min(M) >= "
                    << proof.lambda_lower_bound << " kg m^2)\n";
        else
          std::cerr << "the largest intermediate may reach " << max_abs << " (Q31.32 needs < 2^30)\n";
        return 2;
      };
      constexpr double kRail = 1073741824.0;  // 2^30: the rounding errors must not reach 2^31 either
      if (!(proof.cycle_terms_bounded && proof.cycle_terms_max_abs < kRail))
        return refuse("cycle_terms", proof.cycle_terms_bounded, proof.cycle_terms_unbounded_nodes, proof.cycle_terms_max_abs);
      if (!(proof.with_solve_bounded && proof.with_solve_max_abs < kRail))
        return refuse("the observer's solve (forward_dynamics_from_terms)", proof.with_solve_bounded,
                      proof.with_solve_unbounded_nodes, proof.with_solve_max_abs);
    }
    // The struct name must not be any other identifier of the header (kDof, Eigen, std,
    // Vector, a function name, ...): the header would not compile.
    if (identifier_used_elsewhere(header, id))
      return usage_error("--name " + display_name(id) + " is a name the generated header itself uses");

    std::vector<std::string> created;
    if (!make_dirs(out_dir, created)) {
      std::cerr << out_dir << ": cannot create directory: " << std::strerror(errno) << "\n";
      remove_created(created);
      return 2;
    }
    std::string why;
    if (!write_atomically(out_dir + "/" + id + ".h", header, why)) {
      std::cerr << "momenta-codegen: " << why << "\n";
      remove_created(created);
      return 2;
    }
  } catch (const std::exception& e) {
    std::cerr << "momenta-codegen: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
