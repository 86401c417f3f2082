#pragma once
/// @file
/// Where the contact-sensing modules touch: tip positions in the body frame (x forward, y left, z up,
/// origin at the vehicle's centre) and the contact point in the world (paper `subsec:touch_action`: "computed
/// using the vehicle's pose and the physical parameters of the contact-sensing module").

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace glassnav {

/// Parameters of ContactGeometry.
struct ContactGeometryConfig {
  /// Tip of each module in the body frame [m]; index = module. Defaults: module 0 left, module 1 right,
  /// 0.35 m forward, past the vehicle's 0.25 m safety sphere.
  std::vector<Eigen::Vector3d> tips{Eigen::Vector3d(0.35, 0.10, 0.0), Eigen::Vector3d(0.35, -0.10, 0.0)};

  /// Throws glassnav::Error if there is no tip, more than kMaxContactModules, or a non-finite one.
  void validate() const;
};

/// Body-frame geometry of the contact-sensing modules.
class ContactGeometry {
 public:
  explicit ContactGeometry(ContactGeometryConfig config = {});

  int modules() const { return static_cast<int>(config_.tips.size()); }
  /// Tip of `module` in the body frame [m]; throws glassnav::Error for an index out of range.
  const Eigen::Vector3d& tip(int module) const;
  /// Contact position in the world of `module` touching while the body is at `T_world_body` [m]. Throws
  /// glassnav::Error for an index out of range or a non-finite pose.
  Eigen::Vector3d contactPoint(const Eigen::Isometry3d& T_world_body, int module) const;
  /// Mean contact position of several modules touching at once [m] (e.g. both tips on one pane).
  Eigen::Vector3d contactPoint(const Eigen::Isometry3d& T_world_body, const std::vector<int>& modules) const;
  /// Largest distance of a tip from the body origin [m]: how far ahead of the centre contact happens.
  double reach() const;

  const ContactGeometryConfig& config() const { return config_; }

 private:
  ContactGeometryConfig config_;
};

}  // namespace glassnav

#include "glassnav/contact/detail/contact_geometry_impl.hpp"
