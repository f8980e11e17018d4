// `./momenta model eval` runner: evaluates one generated robot model on JSON states.
//
// Compiled by tools/model_eval.sh against a freshly generated header:
//   c++ -std=c++17 -DMOMENTA_ROBOT_HEADER='<momenta/robots/ID.h>' -DMOMENTA_ROBOT=momenta::robots::ID
// stdin: one JSON object per line {"q":[...],"qd":[...],"qdd":[...]} (N numbers each; other
// keys are ignored, blank lines skipped). stdout: one JSON object per line (issue 2, §3):
//   {"M":[[..]], "g":[..], "c":[..], "tau":[..], "p":[..], "STqd":[..], "T":x, "U":x,
//    "tip":{"p":[x,y,z],"R":[[..],[..],[..]]}, "J":[[..] x 6]}
// every number printed with %.17g (round-trips a double). A bad line (not JSON, missing
// key, wrong length, non-finite number) stops with a message naming the line, exit 2.
#include MOMENTA_ROBOT_HEADER

#include <momenta/strict_json.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <type_traits>

namespace {

using Robot = MOMENTA_ROBOT;
constexpr int N = Robot::kDof;
using Vector = Robot::Vector<double>;

struct LineError {
  std::string reason;
};

Vector read_vector(const nlohmann::json& obj, const char* key) {
  auto it = obj.find(key);
  if (it == obj.end()) throw LineError{std::string("missing \"") + key + "\""};
  if (!it->is_array()) throw LineError{std::string("\"") + key + "\" is not an array"};
  if (it->size() != static_cast<size_t>(N)) {
    throw LineError{std::string("\"") + key + "\" has " + std::to_string(it->size()) + " entries, expected " +
                    std::to_string(N)};
  }
  Vector v;
  for (int i = 0; i < N; ++i) {
    const nlohmann::json& x = (*it)[static_cast<size_t>(i)];
    if (!x.is_number() || !std::isfinite(x.get<double>())) {
      throw LineError{std::string("\"") + key + "\"[" + std::to_string(i) + "] is not a finite number"};
    }
    v(i) = x.get<double>();
  }
  return v;
}

void put(std::string& out, double x) {
  if (!std::isfinite(x)) {  // JSON has no inf/nan
    out += "null";
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  out += buf;
}

template <class V>
void put_vector(std::string& out, const V& v) {
  out += '[';
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i) out += ',';
    put(out, v(i));
  }
  out += ']';
}

template <class M>
void put_rows(std::string& out, const M& m) {
  out += '[';
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    if (r) out += ',';
    put_vector(out, m.row(r));
  }
  out += ']';
}

// One `"key":value` of the output line, after `sep` (the layout of the file comment above,
// written once): put_field for a number or a vector [..], put_rows_field for a matrix as rows
// [[..],..] (named, not deduced: with one joint a vector and a matrix are the same type).
void put_key(std::string& out, const char* key, const char* sep) {
  out += sep;
  out += '"';
  out += key;
  out += "\":";
}
template <class X>
void put_field(std::string& out, const char* key, const X& x, const char* sep = ", ") {
  put_key(out, key, sep);
  if constexpr (std::is_arithmetic_v<X>) {
    put(out, x);
  } else {
    put_vector(out, x);
  }
}
template <class X>
void put_rows_field(std::string& out, const char* key, const X& m, const char* sep = ", ") {
  put_key(out, key, sep);
  put_rows(out, m);
}

}  // namespace

int main() {
  std::string line;
  long line_no = 0;
  while (std::getline(std::cin, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    Vector q, qd, qdd;
    try {
      nlohmann::json obj;
      // strict_json: a duplicate key (the last would win), a NUL byte (the rest of the line
      // would be ignored) or a number out of the double range is an error with its column
      momenta::strict_json::Failure failure;
      if (!momenta::strict_json::parse_strict(line, obj, failure, /*ignore_comments=*/false)) {
        if (!failure.key_path.empty() || failure.reason.rfind("NUL", 0) == 0 ||
            failure.reason.rfind("number out of range", 0) == 0)
          throw LineError{failure.reason + " (column " + std::to_string(failure.column) + ")"};
        const bool nan_or_inf = line.find("NaN") != std::string::npos || line.find("nan") != std::string::npos ||
                                line.find("Infinity") != std::string::npos || line.find("inf") != std::string::npos;
        throw LineError{std::string("not valid JSON") + (nan_or_inf ? " (NaN/Infinity are not JSON numbers)" : "") +
                        " (" + failure.reason + ")"};
      }
      if (!obj.is_object()) throw LineError{"not a JSON object"};
      q = read_vector(obj, "q");
      qd = read_vector(obj, "qd");
      qdd = read_vector(obj, "qdd");
    } catch (const LineError& e) {
      std::fflush(stdout);
      std::fprintf(stderr, "momenta model eval: stdin line %ld: %s\n", line_no, e.reason.c_str());
      return 2;
    }

    Robot::Matrix<double> M;
    Vector g, c, tau, p, STqd;
    Robot::Pose<double> tip;
    Robot::Jacobian<double> J;
    Robot::mass_matrix(q, M);
    Robot::gravity_torque(q, g);
    Robot::coriolis_torque(q, qd, c);
    Robot::inverse_dynamics(q, qd, qdd, tau);
    Robot::momentum(q, qd, p);
    Robot::christoffel_transpose_qd(q, qd, STqd);
    const double T = Robot::kinetic_energy(q, qd);
    const double U = Robot::potential_energy(q);
    Robot::tip_pose_and_jacobian(q, tip, J);

    std::string out = "{";
    put_rows_field(out, "M", M, "");
    put_field(out, "g", g);
    put_field(out, "c", c);
    put_field(out, "tau", tau);
    put_field(out, "p", p);
    put_field(out, "STqd", STqd);
    put_field(out, "T", T);
    put_field(out, "U", U);
    out += ", \"tip\":{";
    put_field(out, "p", tip.p, "");
    put_rows_field(out, "R", tip.R, ",");
    out += "}";
    put_rows_field(out, "J", J);
    out += "}\n";
    std::fputs(out.c_str(), stdout);
  }
  return 0;
}
