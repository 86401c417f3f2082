#pragma once
/// @file
/// Camera trajectories for rendering sequences: look-at poses, orbits and straight lines, as poses of
/// the camera's optical frame (x right, y down, z forward) in the z-up world.

#include "glassnav/io/trajectory.hpp"

#include <Eigen/Geometry>

#include <vector>

namespace glassnav {

/// Optical-frame pose at `eye` looking at `target`, image "up" toward +z. Throws glassnav::Error when
/// eye == target or the view direction is vertical.
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

/// `count` poses on a horizontal circle of `radius` [m] around `center` at height center.z + `height`
/// [m], each looking at `center`, timestamps start + i / rate [s].
std::vector<StampedPose> orbitTrajectory(const Eigen::Vector3d& center, double radius, double height,
                                         int count, double rate = 10.0, double start = 0.0);

/// `count` poses evenly spaced from `from` to `to` (inclusive), looking along the motion, timestamps
/// start + i / rate [s]. Throws glassnav::Error for from == to, a vertical line or count < 1.
std::vector<StampedPose> lineTrajectory(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int count,
                                        double rate = 10.0, double start = 0.0);

}  // namespace glassnav
