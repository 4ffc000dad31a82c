#include "energy/impl/poller.h"

#include <algorithm>

#include "energy/clock.h"

namespace bap::energy_impl {

void Poller::sample() {
  const std::uint64_t t = steady_now_ns();
  std::optional<PolledValue> v = read_();
  std::lock_guard<std::mutex> lock(mutex_);
  if (v) v->t_ns = t, series_.push_back(*v);
  else ++failed_;
}

void Poller::start(Read read, std::chrono::nanoseconds period) {
  stop();
  read_ = std::move(read);
  period_ = period;
  series_.clear();
  failed_ = 0;
  sample();
  running_ = true;
  // Sleeps in slices of at most 2 ms and checks the flag, rather than a condition variable's timed
  // wait: under qemu-user (where the aarch64 build is tested) that wait spins and starves stop().
  thread_ = std::thread([this] {
    using clock = std::chrono::steady_clock;
    auto next = clock::now() + period_;
    while (running_.load(std::memory_order_acquire)) {
      const auto now = clock::now();
      if (now < next) {
        std::this_thread::sleep_for(std::min<clock::duration>(next - now, std::chrono::milliseconds(2)));
        continue;
      }
      sample();
      next += period_;
      if (next < now) next = now + period_;  // a slow read: no burst of catch-up reads
    }
  });
}

std::vector<PolledValue> Poller::stop() {
  if (!thread_.joinable()) return std::move(series_);
  running_.store(false, std::memory_order_release);
  thread_.join();
  sample();
  return std::move(series_);
}

}  // namespace bap::energy_impl
