#include "energy/impl/poller.h"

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
  thread_ = std::thread([this] {
    std::unique_lock<std::mutex> lock(mutex_);
    while (running_) {
      if (wake_.wait_for(lock, period_, [this] { return !running_; })) break;
      lock.unlock();
      sample();
      lock.lock();
    }
  });
}

std::vector<PolledValue> Poller::stop() {
  if (!thread_.joinable()) return std::move(series_);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = false;
  }
  wake_.notify_all();
  thread_.join();
  sample();
  return std::move(series_);
}

}  // namespace bap::energy_impl
