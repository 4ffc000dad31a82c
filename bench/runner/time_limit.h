#pragma once
// --time-limit SECONDS for long runs (tables, frontier, search): once the limit has passed, no new
// unit of work starts (a clip, a frontier point, a QCP (b, nd) task); what is done is written, the
// report says what was skipped, and the command exits kExitTimeLimit.
#include <chrono>
#include <functional>

namespace bap::bench {

class TimeLimit {
 public:
  // 0: no limit. Counted from construction (the command's start).
  explicit TimeLimit(double seconds) : seconds_(seconds), t0_(std::chrono::steady_clock::now()) {}
  bool enabled() const { return seconds_ > 0; }
  double seconds() const { return seconds_; }
  // Thread-safe: one clock read.
  bool passed() const {
    return enabled() && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count() >= seconds_;
  }
  // For options structs that take a stop predicate; `this` must outlive it.
  std::function<bool()> predicate() const {
    if (!enabled()) return {};
    return [this] { return passed(); };
  }

 private:
  double seconds_;
  std::chrono::steady_clock::time_point t0_;
};


}  // namespace bap::bench
