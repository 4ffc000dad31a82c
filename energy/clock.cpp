#include "energy/clock.h"

#include <fmt/format.h>

#include <time.h>

#include <thread>

#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#define BAP_HAVE_TSC 1
#define BAP_GENERIC_TIMER 0
#elif defined(__aarch64__)
#define BAP_HAVE_TSC 1  // the generic timer stands in for it
#define BAP_GENERIC_TIMER 1
#else
#define BAP_HAVE_TSC 0
#define BAP_GENERIC_TIMER 0
#endif

namespace bap {

std::uint64_t thread_cpu_now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000u + static_cast<std::uint64_t>(ts.tv_nsec);
}

bool tsc_supported() { return BAP_HAVE_TSC != 0; }

bool tsc_is_x86() { return BAP_HAVE_TSC && !BAP_GENERIC_TIMER; }

const char* reference_counter_label() { return BAP_GENERIC_TIMER ? "arm generic timer cntvct_el0" : "tsc"; }

std::uint64_t read_tsc_start() {
#if BAP_GENERIC_TIMER
  std::uint64_t t;
  asm volatile("isb\n\tmrs %0, cntvct_el0" : "=r"(t) : : "memory");  // isb: no early read
  return t;
#elif BAP_HAVE_TSC
  _mm_lfence();
  return __rdtsc();
#else
  return 0;
#endif
}

std::uint64_t read_tsc_end() {
#if BAP_GENERIC_TIMER
  std::uint64_t t;
  asm volatile("isb\n\tmrs %0, cntvct_el0\n\tisb" : "=r"(t) : : "memory");
  return t;
#elif BAP_HAVE_TSC
  unsigned aux = 0;
  std::uint64_t t = __rdtscp(&aux);
  _mm_lfence();
  return t;
#else
  return 0;
#endif
}

std::uint64_t generic_timer_frequency() {
#if BAP_GENERIC_TIMER
  std::uint64_t f;
  asm volatile("mrs %0, cntfrq_el0" : "=r"(f));
  return f;
#else
  return 0;
#endif
}

std::string TscCalibration::label() const {
  if (!available) return std::string(reference_counter_label()) + " unavailable: " + why_unavailable;
  if (BAP_GENERIC_TIMER)
    return fmt::format("arm generic timer cntvct_el0 reference ticks @ {:.4f} GHz (cntfrq_el0; {:.4f} GHz measured vs "
                       "steady_clock over {:.0f} ms; not core cycles)",
                       hz / 1e9, measured_hz / 1e9, calibration_ms);
  return fmt::format("tsc reference cycles @ {:.4f} GHz (calibrated vs steady_clock over {:.0f} ms; not core cycles)",
                     hz / 1e9, calibration_ms);
}

TscCalibration calibrate_tsc(std::chrono::milliseconds span) {
  TscCalibration c;
  if (!tsc_supported()) {
    c.why_unavailable = "not an x86-64 or aarch64 build (no rdtsc, no cntvct_el0)";
    return c;
  }
  // Bracket each clock read with TSC reads and keep the tighter pair, so a preemption between the two
  // reads does not skew the rate.
  auto pair = [] {
    std::uint64_t best_gap = ~0ull, tsc = 0, ns = 0;
    for (int i = 0; i < 5; ++i) {
      std::uint64_t a = read_tsc_start();
      std::uint64_t t = steady_now_ns();
      std::uint64_t b = read_tsc_end();
      if (b - a < best_gap) {
        best_gap = b - a;
        tsc = a + (b - a) / 2;
        ns = t;
      }
    }
    return std::pair{tsc, ns};
  };
  auto [tsc0, ns0] = pair();
  std::this_thread::sleep_for(span);
  auto [tsc1, ns1] = pair();
  if (ns1 <= ns0 || tsc1 <= tsc0) {
    c.why_unavailable = fmt::format("{} did not advance during calibration", reference_counter_label());
    return c;
  }
  c.available = true;
  c.hz = static_cast<double>(tsc1 - tsc0) * 1e9 / static_cast<double>(ns1 - ns0);
  c.calibration_ms = static_cast<double>(ns1 - ns0) / 1e6;
  if (BAP_GENERIC_TIMER) {
    // The architected rate is cntfrq_el0's; the measured one is kept beside it as a check. Firmware
    // that leaves cntfrq_el0 at 0 gets the measured rate.
    c.measured_hz = c.hz;
    if (const std::uint64_t f = generic_timer_frequency()) c.hz = static_cast<double>(f);
  }
  return c;
}

const TscCalibration& tsc_calibration() {
  static const TscCalibration c = calibrate_tsc();
  return c;
}

std::vector<Measurement> ClockMeter::read() const {
  std::vector<Measurement> out;
  out.push_back({"wall_time", static_cast<double>(elapsed_ns()), "ns", Provenance::measured("clock:steady_clock")});
  if (tsc_supported()) {
    const auto& cal = tsc_calibration();
    std::string detail = cal.available ? fmt::format("{} (reference cycles @ {:.4f} GHz, not core cycles)",
                                                     reference_counter_label(), cal.hz / 1e9)
                                       : fmt::format("{} (reference cycles, frequency uncalibrated, not core cycles)",
                                                     reference_counter_label());
    out.push_back({"tsc_reference_cycles", static_cast<double>(elapsed_tsc()), "reference cycles",
                   Provenance::measured(detail)});
  } else {
    out.push_back(Measurement::unavailable("tsc_reference_cycles", "reference cycles",
                                           "tsc: not an x86-64 or aarch64 build"));
  }
  return out;
}

}  // namespace bap
