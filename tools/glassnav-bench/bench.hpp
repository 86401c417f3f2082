#pragma once
// Stage registry of glassnav-bench: each bench_*.cpp registers its stages with GLASSNAV_BENCH_STAGE,
// main.cpp times them and prints one JSON object.

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace glassnav::bench {

/// Measured samples of one stage, in microseconds, plus optional extra numbers for the JSON.
struct StageResult {
  std::vector<double> samples_us;
  std::vector<std::pair<std::string, double>> extra;  ///< e.g. {"samples_per_s", 1e6}
};

/// Options every stage receives.
struct Options {
  int repeat = 0;          ///< 0: the stage's own default sample count
  bool quick = false;      ///< fewer samples (CI smoke run)
  std::uint64_t seed = 1;  ///< RNG seed
  std::string yolo_model;  ///< YOLOv8-seg export (640) for perception/yolo_seg_*; empty: the build's replica
};

using StageFn = std::function<StageResult(const Options&)>;

struct Stage {
  std::string name;
  StageFn run;
};

std::vector<Stage>& registry();

struct Registrar {
  Registrar(std::string name, StageFn fn) { registry().push_back({std::move(name), std::move(fn)}); }
};

/// Times `fn` `n` times and returns the samples [µs]. `fn` may return a value to keep it from being
/// optimised away.
template <typename F>
std::vector<double> timeIt(int n, F&& fn) {
  std::vector<double> out;
  out.reserve(n);
  for (int i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    const auto t1 = std::chrono::steady_clock::now();
    out.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  return out;
}

/// Sample count: the user's --repeat, else `full` (or `quick` with --quick).
inline int count(const Options& o, int full, int quick) {
  return o.repeat > 0 ? o.repeat : (o.quick ? quick : full);
}

}  // namespace glassnav::bench

#define GLASSNAV_BENCH_CAT2(a, b) a##b
#define GLASSNAV_BENCH_CAT(a, b) GLASSNAV_BENCH_CAT2(a, b)
/// GLASSNAV_BENCH_STAGE("name", [](const glassnav::bench::Options& o) { ... return result; });
/// Variadic so that lambdas with commas need no extra parentheses.
#define GLASSNAV_BENCH_STAGE(name, ...) \
  static ::glassnav::bench::Registrar GLASSNAV_BENCH_CAT(glassnav_bench_stage_, __LINE__)(name, __VA_ARGS__)
