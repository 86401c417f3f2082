#pragma once
/// @file
/// A bounded history of timestamped body poses, interpolated: events that arrive late or on another clock
/// (a contact from the ADC thread, a camera frame) need the pose at *their* time, not the latest one
/// (Navigator::addContactEvent). Header-only, Eigen only.

#include "glassnav/error.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstddef>
#include <deque>
#include <optional>

namespace glassnav {

/// Parameters of PoseBuffer.
struct PoseBufferConfig {
  /// Poses kept at most; the oldest is dropped first. 1024 at 100 Hz is about 10 s, longer than any
  /// sensor latency worth compensating [-].
  std::size_t capacity = 1024;
  /// Two consecutive poses farther apart than this are not interpolated between: the vehicle may have
  /// done anything in a gap of the state estimator's output [s].
  double max_gap = 0.1;

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const {
    require(capacity >= 2, "PoseBufferConfig.capacity", capacity, "must be >= 2");
    require(std::isfinite(max_gap) && max_gap > 0, "PoseBufferConfig.max_gap", max_gap, "must be > 0 s");
  }
};

/// Timestamped T_world_body poses in time order, at most `capacity` of them. Not thread-safe: guard it
/// with the caller's mutex when the estimator and a sensor thread share it.
class PoseBuffer {
 public:
  /// Validates `config` (glassnav::Error).
  explicit PoseBuffer(PoseBufferConfig config = {}) : config_(config) { config_.validate(); }

  /// Appends the pose at time `t` [s]. The same `t` as the newest replaces it (a repeated message);
  /// an older `t` or a non-finite time or pose throws glassnav::Error naming the value.
  void add(double t, const Eigen::Isometry3d& T_world_body) {
    require(std::isfinite(t), "PoseBuffer::add: t", t, "must be finite");
    require(T_world_body.matrix().allFinite(), "PoseBuffer::add: pose at t =", t, "must be finite");
    if (!poses_.empty()) {
      require(t >= poses_.back().t, "PoseBuffer::add: t", t, "must not be older than the newest pose");
      if (t == poses_.back().t) {
        poses_.back() = Stamped{t, T_world_body.translation(), Eigen::Quaterniond(T_world_body.rotation())};
        return;
      }
    }
    poses_.push_back(Stamped{t, T_world_body.translation(), Eigen::Quaterniond(T_world_body.rotation())});
    if (poses_.size() > config_.capacity) poses_.pop_front();
  }

  /// The pose at `t` [s]: interpolated between the two poses around it (translation linearly, rotation
  /// by slerp), exact at a stored time. Nothing when `t` lies outside [oldest(), newest()] or in a gap
  /// longer than max_gap: a stale or extrapolated pose would put a contact in the wrong place.
  std::optional<Eigen::Isometry3d> at(double t) const {
    if (poses_.empty() || !std::isfinite(t) || t < poses_.front().t || t > poses_.back().t) return std::nullopt;
    std::size_t lo = 0, hi = poses_.size() - 1;  // poses_[lo].t <= t <= poses_[hi].t
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      (poses_[mid].t <= t ? lo : hi) = mid;
    }
    const Stamped& a = poses_[lo];
    const Stamped& b = poses_[hi];
    if (t == a.t) return a.pose();
    if (t == b.t) return b.pose();
    if (b.t - a.t > config_.max_gap) return std::nullopt;
    const double s = (t - a.t) / (b.t - a.t);
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.linear() = a.q.slerp(s, b.q).toRotationMatrix();
    out.translation() = (1.0 - s) * a.p + s * b.p;
    return out;
  }

  std::size_t size() const { return poses_.size(); }
  bool empty() const { return poses_.empty(); }
  /// Time of the oldest and the newest pose [s]; nothing when empty.
  std::optional<double> oldest() const { return poses_.empty() ? std::nullopt : std::optional<double>(poses_.front().t); }
  std::optional<double> newest() const { return poses_.empty() ? std::nullopt : std::optional<double>(poses_.back().t); }
  void clear() { poses_.clear(); }
  const PoseBufferConfig& config() const { return config_; }

 private:
  struct Stamped {
    double t;
    Eigen::Vector3d p;
    Eigen::Quaterniond q;
    Eigen::Isometry3d pose() const {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = q.toRotationMatrix();
      T.translation() = p;
      return T;
    }
  };
  PoseBufferConfig config_;
  std::deque<Stamped> poses_;
};

}  // namespace glassnav
