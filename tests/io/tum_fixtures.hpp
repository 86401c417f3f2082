#pragma once
// Seeded synthetic frames and a small camera for the TUM reader/writer tests.

#include "glassnav/io/tum_sequence.hpp"

#include <opencv2/core.hpp>

#include <random>

namespace glassnav::test {

inline SequenceCamera smallCamera() {
  SequenceCamera c;
  c.intrinsics.width = 64;
  c.intrinsics.height = 48;
  c.intrinsics.fx = c.intrinsics.fy = 50.0;
  c.intrinsics.cx = 31.5;
  c.intrinsics.cy = 23.5;
  c.depth_scale = 5000.0;
  return c;
}

/// A frame with random images, a block mask with labels 1..3 (or `big_label` in one block) and a random
/// pose, all from `seed`.
inline RgbdFrame randomFrame(std::uint64_t seed, double timestamp, int big_label = 0) {
  const auto c = smallCamera();
  cv::RNG rng(seed);
  RgbdFrame f;
  f.timestamp = timestamp;
  f.rgb.create(c.intrinsics.height, c.intrinsics.width, CV_8UC3);
  rng.fill(f.rgb, cv::RNG::UNIFORM, 0, 256);
  f.depth.create(c.intrinsics.height, c.intrinsics.width, CV_16UC1);
  rng.fill(f.depth, cv::RNG::UNIFORM, 0, 65536);
  f.mask = cv::Mat::zeros(c.intrinsics.height, c.intrinsics.width, CV_16UC1);
  f.mask(cv::Rect(2, 2, 10, 8)).setTo(1);
  f.mask(cv::Rect(20, 10, 12, 20)).setTo(2);
  f.mask(cv::Rect(40, 30, 8, 8)).setTo(big_label ? big_label : 3);
  f.confidence = {
      {1, 0.5 + 0.01 * static_cast<double>(seed % 40)}, {2, 0.875}, {big_label ? big_label : 3, 1.0 / 3.0}};
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> U(-5, 5);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(U(g), Eigen::Vector3d(U(g), U(g), U(g)).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(U(g), U(g), U(g));
  f.T_world_camera = T;
  return f;
}

inline bool sameImage(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && (a.empty() || cv::norm(a, b, cv::NORM_INF) == 0);
}

}  // namespace glassnav::test
