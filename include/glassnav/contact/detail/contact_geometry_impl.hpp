#pragma once
// Definitions of contact_geometry.hpp, included at its end (header-only: glassnav::contact_core).

#include "glassnav/contact/contact_geometry.hpp"

#include "glassnav/contact/contact_sensor.hpp"
#include "glassnav/error.hpp"

#include <algorithm>

namespace glassnav {

inline void ContactGeometryConfig::validate() const {
  require(!tips.empty() && tips.size() <= static_cast<std::size_t>(kMaxContactModules),
          "ContactGeometryConfig.tips size", tips.size(), "must be in [1, 16]");
  for (std::size_t i = 0; i < tips.size(); ++i)
    if (!tips[i].allFinite())
      fail("ContactGeometryConfig.tips[", i, "] must be finite (got ", tips[i].transpose(), " m)");
}

inline ContactGeometry::ContactGeometry(ContactGeometryConfig config) : config_(std::move(config)) {
  config_.validate();
}

inline const Eigen::Vector3d& ContactGeometry::tip(int module) const {
  require(module >= 0 && module < modules(), "ContactGeometry module", module, "is out of range");
  return config_.tips[static_cast<std::size_t>(module)];
}

inline Eigen::Vector3d ContactGeometry::contactPoint(const Eigen::Isometry3d& T_world_body,
                                                     int module) const {
  const Eigen::Vector3d& p = tip(module);
  if (!T_world_body.matrix().allFinite())
    fail("ContactGeometry::contactPoint: T_world_body is not finite (translation ",
         T_world_body.translation().transpose(), ")");
  return T_world_body * p;
}

inline Eigen::Vector3d ContactGeometry::contactPoint(const Eigen::Isometry3d& T_world_body,
                                                     const std::vector<int>& modules) const {
  if (modules.empty()) fail("ContactGeometry::contactPoint: no module given");
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int m : modules) sum += contactPoint(T_world_body, m);
  return sum / static_cast<double>(modules.size());
}

inline double ContactGeometry::reach() const {
  double r = 0.0;
  for (const auto& t : config_.tips) r = std::max(r, t.norm());
  return r;
}

}  // namespace glassnav
