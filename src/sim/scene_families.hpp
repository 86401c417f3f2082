#pragma once
// The families of randomScene other than room (internal to glassnav::sim; random_scene.hpp documents them).

#include "glassnav/sim/random_scene.hpp"

#include <cstdint>

namespace glassnav::sim_detail {

/// An axis-aligned box [min, max] [m] of grey level `grey` [-].
SceneBox box(const Eigen::Vector3d& min, const Eigen::Vector3d& max, double grey);

/// Floor, ceiling and four walls around [0, L] × [0, W] × [0, H] [m], and those bounds.
void addShell(Scene& s, double L, double W, double H);

/// A fair scene of `config.family` (not Room) for `seed`; throws glassnav::Error after 200 unfair draws.
Scene familyScene(std::uint64_t seed, const RandomSceneConfig& config);

}  // namespace glassnav::sim_detail
