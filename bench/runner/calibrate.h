#pragma once
// How many calls of an operation make one timed repetition (the runner's calibration, shared with the
// duet workers).
#include <cstddef>
#include <functional>

namespace bap::bench {

// Calls of `op` that make a repetition of about `rep_seconds` CPU time: batches of 1, 2, 4, ... calls
// until one lasts an eighth of it; each batch size is timed twice and the faster kept, so one preemption
// or page fault does not set the count.
std::size_t calls_for(const std::function<void()>& op, double rep_seconds);

}  // namespace bap::bench
