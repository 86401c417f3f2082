#pragma once
// SplitMix64: a portable, repeatable stream of 64-bit draws (std distributions are not specified bit
// for bit across standard libraries). Private to glassnav::sim.

#include <cstdint>

namespace glassnav::sim_detail {

class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t state) : state_(state) {}
  std::uint64_t operator()() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

 private:
  std::uint64_t state_;
};

}  // namespace glassnav::sim_detail
