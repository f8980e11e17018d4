// momenta-sil — run outputs: DIR/summary.json, DIR/trace.csv, DIR/plots/*.svg|png.
//
// Atomic: everything is first written into a staging directory DIR/.staging-<pid>; only a
// complete run moves the files into DIR (rename(2), each file replaced whole), so DIR never
// holds a half-written file, and a failed run leaves DIR as it was (the staging directory
// is removed), also when the runner is killed by SIGINT, SIGTERM or SIGHUP
// (staging_cleanup.h).
#pragma once

#include <momenta/sim/runner/run.h>

#include <cstdio>
#include <memory>
#include <string>

namespace momenta::sil_runner {

class OutputStage {
 public:
  OutputStage();
  ~OutputStage();  // abandons an unfinished stage
  OutputStage(const OutputStage&) = delete;
  OutputStage& operator=(const OutputStage&) = delete;

  // Creates DIR (and parents) and the staging directory. false + error when impossible.
  bool open(const std::string& dir, std::string& error);
  // The CSV sink for run_scenario (valid after open()).
  TraceSink* trace();
  // Writes summary.json and, if asked, the plots, then moves everything into DIR.
  // A plot failure (gnuplot missing or failing) is not fatal: it is reported in
  // summary.json ("plots": {"written": false, "reason": ...}) and in `warning`.
  bool commit(const Scenario& s, const RunResult& result, std::string& warning, std::string& error);
  // Removes the staging directory and everything in it.
  void abandon();

 private:
  class CsvSink;
  std::string dir_, stage_;
  std::unique_ptr<CsvSink> csv_;
  bool open_ = false;
  int cleanup_slot_ = -1;  // staging_cleanup.h: removed on SIGINT/SIGTERM/SIGHUP
};

// `text` as one gnuplot single-quoted string literal: the only way scenario text (its
// "name", the reaction names) reaches the gnuplot script. Inside single quotes gnuplot
// substitutes nothing (no `backquote` commands, no @macros) and '' stands for one quote;
// a newline would end the string and the command, so every control character, DEL, C1
// control and byte that is not valid UTF-8 is replaced: whitespace controls (\t \n \v
// \f \r) by a space, the others by '?'. Printable ASCII and valid UTF-8 are kept, so the
// title stays readable. Tested in tests/sil/test_sil_runner.cpp (SilOutputs).
std::string gnuplot_string_literal(const std::string& text);
// Runs gnuplot on `script` in `dir` (its working directory): "" on success, else why not.
std::string run_gnuplot_script(const std::string& dir, const std::string& script);

// summary.json content (also used by tests).
std::string summary_json(const Scenario& s, const RunResult& r, const std::string& plots_reason, bool plots_written);

}  // namespace momenta::sil_runner
