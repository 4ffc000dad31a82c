#pragma once
// A thread that reads a value every `period` and keeps (time, value) pairs: how slow whole-machine sensors
// (hwmon power, the battery gauge) are watched through a window without the timed thread doing it.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace bap::energy_impl {

struct PolledValue {
  std::uint64_t t_ns = 0;  // steady_clock
  double value = 0;
  double aux = 0;  // a second reading taken with it (the battery's voltage beside its charge)
};

class Poller {
 public:
  // Fills value (and aux); t_ns is set by the poller. Empty: the read failed.
  using Read = std::function<std::optional<PolledValue>()>;
  Poller() = default;
  ~Poller() { stop(); }
  Poller(const Poller&) = delete;
  Poller& operator=(const Poller&) = delete;

  // Starts a fresh series: reads once now, then every `period` until stop().
  void start(Read read, std::chrono::nanoseconds period);
  // Reads once more, joins the thread and returns the series (a failed read is left out, and counted).
  std::vector<PolledValue> stop();
  std::size_t failed_reads() const { return failed_; }

 private:
  void sample();
  Read read_;
  std::chrono::nanoseconds period_{};
  std::thread thread_;
  std::mutex mutex_;  // guards series_ and failed_
  std::atomic<bool> running_{false};
  std::vector<PolledValue> series_;
  std::size_t failed_ = 0;
};

}  // namespace bap::energy_impl
