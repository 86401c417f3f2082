#include "glassnav/navigation/touch_policy.hpp"

#include "glassnav/error.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

const char* toString(TouchPolicy policy) {
  switch (policy) {
    case TouchPolicy::Paper:
      return "paper";
    case TouchPolicy::Smart:
      return "smart";
    case TouchPolicy::NoContact:
      return "no-contact";
  }
  return "?";
}

TouchPolicy touchPolicyFromString(const std::string& text) {
  if (text == "paper") return TouchPolicy::Paper;
  if (text == "smart") return TouchPolicy::Smart;
  if (text == "no-contact") return TouchPolicy::NoContact;
  fail("unknown touch policy '", text, "' (expected paper, smart or no-contact)");
}

TouchTarget defaultTouchTarget(TouchPolicy policy) {
  return policy == TouchPolicy::Smart ? TouchTarget::Crossing : TouchTarget::Centroid;
}

void TouchDecisionPolicy::choose(SmartDecision& d, double) const {
  d.p_glass = 1.0;
  d.expected_touch = d.touch_if_open;
  d.chose_detour = false;
}

SmartPolicy::SmartPolicy(double detour_advantage, bool weight_by_confidence)
    : detour_advantage_(detour_advantage), weight_by_confidence_(weight_by_confidence) {
  require(std::isfinite(detour_advantage) && detour_advantage > 0 && detour_advantage <= 1,
          "SmartPolicy detour_advantage", detour_advantage, "must be in (0, 1]");
}

void SmartPolicy::choose(SmartDecision& d, double confidence) const {
  d.p_glass = weight_by_confidence_ ? std::clamp(confidence, 0.0, 1.0) : 1.0;
  d.expected_touch = weight_by_confidence_ ? d.p_glass * d.touch_if_glass + (1.0 - d.p_glass) * d.touch_if_open
                                           : d.touch_if_open;
  d.chose_detour = std::isfinite(d.detour) && d.detour <= detour_advantage_ * d.expected_touch;
}

std::unique_ptr<TouchDecisionPolicy> makeTouchPolicy(TouchPolicy policy, double detour_advantage,
                                                     bool weight_by_confidence) {
  switch (policy) {
    case TouchPolicy::Paper:
      return std::make_unique<PaperPolicy>();
    case TouchPolicy::Smart:
      return std::make_unique<SmartPolicy>(detour_advantage, weight_by_confidence);
    case TouchPolicy::NoContact:
      return std::make_unique<NoContactPolicy>();
  }
  fail("makeTouchPolicy: unknown TouchPolicy value ", static_cast<int>(policy));
}

}  // namespace glassnav
