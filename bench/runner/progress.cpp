#include "bench/runner/progress.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "base/error.h"

namespace bap::bench {

ProgressMode parse_progress_mode(const std::string& text) {
  if (text == "auto") return ProgressMode::automatic;
  if (text == "always") return ProgressMode::always;
  if (text == "never") return ProgressMode::never;
  throw UsageError("--progress takes auto, always or never, not '" + text + "'");
}

Progress::Progress(std::size_t total_units, ProgressMode mode)
    : total_(total_units), t0_(std::chrono::steady_clock::now()) {
  switch (mode) {
    case ProgressMode::never: mode_ = Mode::off; break;
    case ProgressMode::always: mode_ = Mode::lines; break;
    case ProgressMode::automatic: mode_ = ::isatty(2) ? Mode::redraw : Mode::lines; break;
  }
}

namespace {
std::string seconds(double s) {
  if (s < 120) return fmt::format("{:.0f} s", s);
  return fmt::format("{:.0f} min {:02.0f} s", std::floor(s / 60), s - 60 * std::floor(s / 60));
}
}  // namespace

std::string Progress::line(const std::string& label, const std::string& what) const {
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  // The counter is of finished units, as the callers' own "k of N" are; the ETA is never "0 s" while
  // a unit is still running (it says "< 1 s"), and once every unit is done what is left is the writing.
  std::string eta = "ETA ?";
  if (done_ >= total_ && total_ > 0) {
    eta = "finishing";
  } else if (done_ > 0) {
    const double left = el / static_cast<double>(done_) * static_cast<double>(total_ - done_);
    eta = left < 1 ? "ETA < 1 s" : "ETA " + seconds(left);
  }
  return fmt::format("[{}/{}] {}{}{} (elapsed {}, {})", std::min(done_, total_), total_, label, what.empty() ? "" : ": ",
                     what, seconds(el), eta);
}

void Progress::step(const std::string& label, const std::string& what) {
  if (mode_ == Mode::off) return;
  std::lock_guard lock(mu_);
  const std::string l = line(label, what);
  if (mode_ == Mode::redraw) {
    fmt::print(stderr, "\r\033[K{}", l);
    drawn_ = true;
  } else {
    fmt::print(stderr, "{}\n", l);
  }
  std::fflush(stderr);
}

void Progress::unit_done() {
  std::lock_guard lock(mu_);
  ++done_;
}

void Progress::set_done(std::size_t done) {
  std::lock_guard lock(mu_);
  done_ = done;
}

void Progress::set_total(std::size_t total) {
  std::lock_guard lock(mu_);
  total_ = total;
}

void Progress::finish() {
  std::lock_guard lock(mu_);
  if (drawn_) fmt::print(stderr, "\r\033[K");
  drawn_ = false;
}

}  // namespace bap::bench
