// momenta-can-budget (./momenta can-budget): will a configuration fit on the bus?
//
//   momenta-can-budget --rate HZ --dof N --mode classic|fd --bitrate B [--data-bitrate D]
//                      [--reports residual,energy|residual|none] [--heartbeat-ms MS]
//                      [--event-deadline-us US] [--config-period-ms MS] [--jitter-us US]
//                      [--max-load PERCENT] [--dbc FILE]
//   momenta-can-budget --table [--dbc FILE]            the docs table (shipped robots)
//   momenta-can-budget --log CANDUMP --bitrate B [--data-bitrate D]   model bits of a log
//
// Frame sizes, formats and ids come from the DBC (default: the shipped momenta.dbc); which
// frames are sent per cycle from the catalogue's traffic rules (protocol/include/
// momenta/protocol/bus_budget.h); frame times and worst-case response times from bus_timing.h
// (ISO 11898-1 frame layouts; Davis, Burns, Bril & Lukkien 2007 analysis).
// Exit: 0 fits; 1 over budget (a deadline miss or load above --max-load); 2 bad input.
#include <momenta/protocol/bus_budget.h>
#include <momenta/dbc/dbc.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#ifndef MOMENTA_CAN_DBC
#define MOMENTA_CAN_DBC "protocol/momenta.dbc"
#endif

namespace {
constexpr const char* kProgram = "momenta-can-budget";
namespace can = momenta::can;
namespace timing = momenta::can::timing;

struct InputError {
  std::string what;
};

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: %s --rate HZ --dof N --mode classic|fd --bitrate B [--data-bitrate D]\n"
               "          [--reports residual,energy|residual|none] [--heartbeat-ms MS] [--event-deadline-us US]\n"
               "          [--config-period-ms MS] [--jitter-us US] [--max-load PERCENT] [--dbc FILE]\n"
               "       %s --table [--dbc FILE]\n"
               "       %s --log CANDUMP_FILE --bitrate B [--data-bitrate D]\n",
               kProgram, kProgram, kProgram);
}

double number(const std::string& option, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == nullptr || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
    throw InputError{option + ": '" + text + "' is not a number in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]"};
  }
  return v;
}

std::uint32_t bit_rate(const std::string& option, const std::string& text) {
  const double v = number(option, text, 1000.0, 20e6);
  if (v != std::floor(v)) throw InputError{option + ": '" + text + "' is not a whole number of bit/s"};
  return static_cast<std::uint32_t>(v);
}

// Lengths, formats and ids of the listed messages from the DBC (the catalogue's message names).
void apply_dbc(can::Budget& b, const momenta::dbc::Database& db) {
  for (int i = 0; i < b.count; ++i) {
    can::BudgetEntry& e = b.entries[i];
    const momenta::dbc::Message* m = db.find(e.message.name);
    if (m == nullptr) throw InputError{db.source + ": no message '" + e.message.name + "' (the catalogue sends it)"};
    e.length = m->size;
    e.fd = m->fd;
    e.message.id = m->id;
    e.message.extended = m->extended;
  }
}

double us(std::int64_t ps) { return static_cast<double>(ps) * 1e-6; }
double percent(std::int64_t ppm) { return static_cast<double>(ppm) * 1e-4; }

struct Config {
  double rate_hz = 0.0;
  int dof = 0;
  std::string mode;
  std::uint32_t bitrate = 0, data_bitrate = 0;
  bool residual = true, energy = true;
  double heartbeat_ms = 100.0, event_deadline_us = 0.0, config_period_ms = 0.0, jitter_us = 0.0;
  double max_load_percent = 100.0;
};

can::Traffic traffic_of(const Config& c) {
  can::Traffic t;
  t.dof = c.dof;
  t.period_ps = std::llround(1e12 / c.rate_hz);
  const bool fd = c.mode == "fd";
  t.fd_joint_states = t.fd_commands = t.fd_reports = fd;
  t.residual_period_cycles = c.residual ? 1 : 0;
  t.energy_residual = c.energy;
  const double hb_cycles = c.heartbeat_ms * 1e-3 * c.rate_hz;
  t.heartbeat_period_cycles = static_cast<int>(std::llround(hb_cycles));
  if (t.heartbeat_period_cycles < 1 || std::fabs(hb_cycles - t.heartbeat_period_cycles) > 1e-6) {
    throw InputError{"--heartbeat-ms " + std::to_string(c.heartbeat_ms) + " is not a whole number of control periods"};
  }
  t.event_deadline_ps = std::llround(c.event_deadline_us * 1e6);
  t.config_period_ps = std::llround(c.config_period_ms * 1e9);
  t.jitter_ps = std::llround(c.jitter_us * 1e6);
  t.max_load_ppm = std::llround(c.max_load_percent * 1e4);
  return t;
}

can::Budget run(const Config& c, const momenta::dbc::Database& db) {
  can::Budget b = can::list_messages(traffic_of(c));
  if (b.error != can::BudgetError::kNone) throw InputError{can::to_string(b.error)};
  apply_dbc(b, db);
  can::evaluate(b, timing::BusRates{c.bitrate, c.mode == "fd" ? c.data_bitrate : 0u},
                std::llround(c.max_load_percent * 1e4));
  if (b.error != can::BudgetError::kNone) throw InputError{can::to_string(b.error)};
  return b;
}

void print_budget(const Config& c, const can::Budget& b) {
  std::printf("%s: %d joints, %g Hz (period %.1f us), %s, %u bit/s", kProgram, c.dof, c.rate_hz, us(b.cycle_ps),
              c.mode == "fd" ? "CAN FD" : "classical CAN", c.bitrate);
  if (c.mode == "fd") std::printf(" / data %u bit/s", c.data_bitrate);
  std::printf("\n\n%-17s %6s %5s %-7s %10s %10s %9s %9s %10s %10s  %s\n", "message", "id", "bytes", "format", "T [us]",
              "D [us]", "C nom", "C worst", "R [us]", "slack", "verdict");
  for (int i = 0; i < b.count; ++i) {
    const can::BudgetEntry& e = b.entries[i];
    const timing::Response& r = e.response;
    char R[32], slack[32];
    if (r.busy_ps == 0) {  // the level-m busy period does not end: higher-priority load >= 100 %
      std::snprintf(R, sizeof R, "unbounded");
      std::snprintf(slack, sizeof slack, "-");
    } else {
      std::snprintf(R, sizeof R, "%s%.1f", r.complete ? "" : ">=", us(r.R_ps));
      std::snprintf(slack, sizeof slack, "%.1f", us(e.message.D_ps - r.R_ps));
    }
    std::printf("%-17s 0x%03X %5d %-7s %10.1f %10.1f %9.1f %9.1f %10s %10s  %s%s\n", e.message.name, e.message.id,
                e.length, e.fd ? "FD" : "classic", us(e.message.T_ps), us(e.message.D_ps), us(e.C_nominal_ps),
                us(e.message.C_ps), R, slack,
                r.schedulable ? "ok" : "MISS", e.periodic ? "" : " (sporadic, minimum inter-arrival T)");
  }
  const double cycle_us = us(b.cycle_ps);
  std::printf("\nbus load nominal %.2f %% (%.1f us per cycle: periodic frames, no stuff bits)\n",
              percent(b.nominal_load_ppm), percent(b.nominal_load_ppm) * 1e-2 * cycle_us);
  std::printf("bus load worst   %.2f %% (%.1f us per cycle: all messages at their fastest, worst-case stuffing)\n",
              percent(b.worst_load_ppm), percent(b.worst_load_ppm) * 1e-2 * cycle_us);
  std::printf("margin           %.2f %% of the bus (limit %.1f %%)\n", c.max_load_percent - percent(b.worst_load_ppm),
              c.max_load_percent);
  const can::BudgetEntry& ev = b.entries[b.event_entry];
  std::printf("CollisionEvent   worst-case response %.1f us, deadline %.1f us\n", us(ev.response.R_ps),
              us(ev.message.D_ps));
  if (b.fits) {
    std::printf("verdict: FITS\n");
  } else {
    std::printf("verdict: OVER BUDGET (%d message(s) miss their deadline%s)\n", b.misses,
                percent(b.worst_load_ppm) > c.max_load_percent ? ", worst-case load above the limit" : "");
  }
}

// Docs table: shipped robots x 1/2/4 kHz x classic 500k/1M, FD at 1M arbitration with 1M or 5M
// data (reports: residual stream + energy residual; heartbeat 100 ms; event deadline 1 period).
int print_table(const momenta::dbc::Database& db) {
  struct Robot { const char* name; int dof; };
  const Robot robots[] = {{"panda", 7}, {"ur5", 6}, {"planar2r", 2}};
  struct Bus { const char* label; const char* mode; std::uint32_t nominal, data; };
  const Bus buses[] = {{"classic 500k", "classic", 500000u, 0u},
                       {"classic 1M", "classic", 1000000u, 0u},
                       {"FD 1M/1M", "fd", 1000000u, 1000000u},
                       {"FD 1M/5M", "fd", 1000000u, 5000000u}};
  std::printf("| robot (DoF) | rate |");
  for (const Bus& bus : buses) std::printf(" %s |", bus.label);
  std::printf("\n|---|---|");
  for (std::size_t i = 0; i < sizeof buses / sizeof buses[0]; ++i) std::printf("---|");
  std::printf("\n");
  for (const Robot& r : robots) {
    for (double rate : {1000.0, 2000.0, 4000.0}) {
      std::printf("| %s (%d) | %g kHz |", r.name, r.dof, rate / 1000.0);
      for (const Bus& bus : buses) {
        Config c;
        c.rate_hz = rate;
        c.dof = r.dof;
        c.mode = bus.mode;
        c.bitrate = bus.nominal;
        c.data_bitrate = bus.data;
        const can::Budget b = run(c, db);
        const timing::Response& ev = b.entries[b.event_entry].response;
        char event[32];
        if (ev.busy_ps == 0) {
          std::snprintf(event, sizeof event, "unbounded");
        } else {
          std::snprintf(event, sizeof event, "%.0f us", us(ev.R_ps));
        }
        std::printf(" %s %.0f %% (nominal %.0f %%), event %s |", b.fits ? "fits" : "**no**", percent(b.worst_load_ppm),
                    percent(b.nominal_load_ppm), event);
      }
      std::printf("\n");
    }
  }
  return 0;
}

// Model bits of every frame in a candump -L log (what canbusload counts on the same traffic).
int print_log(const std::string& path, std::uint32_t nominal, std::uint32_t data) {
  std::ifstream in(path);
  if (!in) throw InputError{path + ": cannot open"};
  const timing::BusRates bus{nominal, data};
  std::string line;
  long n = 0, line_no = 0, frames = 0, fd_frames = 0;
  std::uint64_t bits_none = 0, bits_worst = 0;
  std::int64_t time_none = 0, time_worst = 0;
  double t0 = 0.0, t1 = 0.0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    momenta::dbc::LogFrame f;
    try {
      f = momenta::dbc::parse_candump_line(line);
    } catch (const momenta::dbc::DbcError& e) {
      throw InputError{path + ":" + std::to_string(line_no) + ": " + e.what()};
    }
    if (f.error || f.remote) continue;
    const int len = static_cast<int>(f.data.size());
    const timing::FrameBits a = f.fd ? timing::fd_frame_bits(len, f.extended, f.bit_rate_switch, timing::Stuffing::kNone)
                                     : timing::classic_frame_bits(len, f.extended, timing::Stuffing::kNone);
    const timing::FrameBits w = f.fd ? timing::fd_frame_bits(len, f.extended, f.bit_rate_switch, timing::Stuffing::kWorstCase)
                                     : timing::classic_frame_bits(len, f.extended, timing::Stuffing::kWorstCase);
    if (!a.ok || !w.ok) throw InputError{path + ":" + std::to_string(line_no) + ": payload length not sendable"};
    if (f.fd && data == 0u) throw InputError{path + ":" + std::to_string(line_no) + ": CAN FD frame but no --data-bitrate"};
    if (n++ == 0) t0 = f.t_s;
    t1 = f.t_s;
    ++frames;
    if (f.fd) ++fd_frames;
    bits_none += a.total();
    bits_worst += w.total();
    time_none += timing::frame_time_ps(a, bus);
    time_worst += timing::frame_time_ps(w, bus);
  }
  const double span = t1 - t0;
  std::printf("log %s: %ld frames (%ld FD) over %.3f s\n", path.c_str(), frames, fd_frames, span);
  std::printf("model bits: nominal %llu, worst %llu\n", static_cast<unsigned long long>(bits_none),
              static_cast<unsigned long long>(bits_worst));
  if (span > 0.0) {
    std::printf("model load at %u bit/s: nominal %.3f %%, worst %.3f %% (bus time / log span)\n", nominal,
                us(time_none) * 1e-4 / span, us(time_worst) * 1e-4 / span);
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  try {
    Config c;
    std::string dbc_path = MOMENTA_CAN_DBC, log_path;
    bool table = false, have_rate = false, have_dof = false, have_bitrate = false, have_data = false;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw InputError{a + " needs a value"};
        return argv[++i];
      };
      if (a == "--rate") {
        c.rate_hz = number(a, value(), 1.0, 100000.0);
        have_rate = true;
      } else if (a == "--dof") {
        const double d = number(a, value(), 1, can::kMaxJoints);
        if (d != std::floor(d)) throw InputError{"--dof must be a whole number 1..8"};
        c.dof = static_cast<int>(d);
        have_dof = true;
      } else if (a == "--mode") {
        c.mode = value();
        if (c.mode != "classic" && c.mode != "fd") throw InputError{"--mode must be classic or fd, not '" + c.mode + "'"};
      } else if (a == "--bitrate") {
        c.bitrate = bit_rate(a, value());
        have_bitrate = true;
      } else if (a == "--data-bitrate") {
        c.data_bitrate = bit_rate(a, value());
        have_data = true;
      } else if (a == "--reports") {
        const std::string r = value();
        if (r == "residual,energy" || r == "energy,residual") {
          c.residual = c.energy = true;
        } else if (r == "residual") {
          c.residual = true;
          c.energy = false;
        } else if (r == "none") {
          c.residual = c.energy = false;
        } else {
          throw InputError{"--reports must be residual,energy | residual | none, not '" + r + "'"};
        }
      } else if (a == "--heartbeat-ms") {
        c.heartbeat_ms = number(a, value(), 0.001, 100000.0);
      } else if (a == "--event-deadline-us") {
        c.event_deadline_us = number(a, value(), 1.0, 1e9);
      } else if (a == "--config-period-ms") {
        c.config_period_ms = number(a, value(), 0.001, 1e6);
      } else if (a == "--jitter-us") {
        c.jitter_us = number(a, value(), 0.0, 1e9);
      } else if (a == "--max-load") {
        c.max_load_percent = number(a, value(), 0.1, 100.0);
      } else if (a == "--dbc") {
        dbc_path = value();
      } else if (a == "--table") {
        table = true;
      } else if (a == "--log") {
        log_path = value();
      } else if (a == "-h" || a == "--help") {
        usage(stdout);
        return 0;
      } else {
        throw InputError{"unknown option '" + a + "'"};
      }
    }
    if (!log_path.empty()) {
      if (!have_bitrate) throw InputError{"--log needs --bitrate"};
      if (have_data && c.data_bitrate < c.bitrate) throw InputError{"--data-bitrate must be >= --bitrate"};
      return print_log(log_path, c.bitrate, have_data ? c.data_bitrate : 0u);
    }
    momenta::dbc::Database db;
    try {
      db = momenta::dbc::load_dbc(dbc_path);
    } catch (const momenta::dbc::DbcError& e) {
      throw InputError{e.what()};
    }
    if (table) return print_table(db);
    if (!have_rate || !have_dof || c.mode.empty() || !have_bitrate) {
      throw InputError{"--rate, --dof, --mode and --bitrate are required"};
    }
    if (c.mode == "fd" && !have_data) throw InputError{"--mode fd needs --data-bitrate"};
    if (c.mode == "classic" && have_data) throw InputError{"--data-bitrate is for --mode fd (a classical bus has one bit rate)"};
    if (c.mode == "fd" && c.data_bitrate < c.bitrate) throw InputError{"--data-bitrate must be >= --bitrate"};
    if (c.bitrate > 1000000u) throw InputError{"--bitrate (nominal/arbitration) above 1 Mbit/s is outside ISO 11898-2"};
    const can::Budget b = run(c, db);
    print_budget(c, b);
    return b.fits ? 0 : 1;
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", kProgram, e.what.c_str());
    usage(stderr);
    return 2;
  }
}
