#pragma once
/// Per-call timing for the benchmarks: every call timed on CLOCK_MONOTONIC into preallocated
/// samples (no allocation in the loop), reported as the counters median_ns and p99_ns.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

namespace cobot_guard::bench {

class CallTimer {
 public:
  CallTimer() { samples_.reserve(1 << 21); }
  template <class F>
  void time(F&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    if (samples_.size() < samples_.capacity()) {
      samples_.push_back(static_cast<double>((t1 - t0).count()));
    }
  }
  void report(benchmark::State& state) {
    if (samples_.empty())
      return;
    std::sort(samples_.begin(), samples_.end());
    state.counters["median_ns"] = samples_[samples_.size() / 2];
    state.counters["p99_ns"] = samples_[samples_.size() * 99 / 100];
  }

 private:
  std::vector<double> samples_;
};

}  // namespace cobot_guard::bench
