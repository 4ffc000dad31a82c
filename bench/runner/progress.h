#pragma once
// Progress on stderr for long commands (tables, search, frontier), `--progress auto|always|never`.
// auto: on a terminal one line redrawn in place; elsewhere (CI logs) one line per step.
// always: one line per step wherever stderr goes. never: silent.
// Each line: "[done/total] label: step (elapsed 12 s, ETA 30 s)", done counting finished units; the
// ETA is the mean time per finished unit times the units left, "< 1 s" rather than 0 while work is
// left, and "finishing" once every unit is done.
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace bap::bench {

enum class ProgressMode { automatic, always, never };

ProgressMode parse_progress_mode(const std::string& text);  // throws UsageError

class Progress {
 public:
  Progress(std::size_t total_units, ProgressMode mode);
  Progress(std::size_t total_units, const std::string& mode) : Progress(total_units, parse_progress_mode(mode)) {}
  ~Progress() { finish(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // A step inside the current unit ("fps33 jog", "QCP search b=8"). Thread-safe.
  void step(const std::string& label, const std::string& what);
  // One unit finished (counts towards the ETA); prints nothing itself. Thread-safe.
  void unit_done();
  // Finished units, for callbacks that report fractions (search: grid tasks).
  void set_done(std::size_t done);
  void set_total(std::size_t total);
  void finish();  // clears a redrawn line
  bool enabled() const { return mode_ != Mode::off; }

 private:
  enum class Mode { off, lines, redraw };
  std::string line(const std::string& label, const std::string& what) const;
  std::size_t total_, done_ = 0;
  Mode mode_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point t0_;
  mutable std::mutex mu_;
};

}  // namespace bap::bench
