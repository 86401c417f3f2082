#pragma once
/// @file
/// The touch-or-detour decision of subsec:navigation as policy objects, one per TouchPolicy: whether
/// potential glass in the way is touched at all (NoContact never does), and, for Smart, whether a detour
/// is flown instead of a touch given the planned durations of both. The navigator plans; the policy
/// decides. Stateless, Eigen-free, tested alone (tests/navigation/test_touch_policy.cpp).

#include "glassnav/planning/planning_config.hpp"

#include <memory>
#include <string>

namespace glassnav {

/// How the navigator treats potential glass in its way.
enum class TouchPolicy {
  Paper,     ///< touch the first intersected surface (subsec:navigation; aim: planning.touch.target)
  Smart,     ///< touch it, or fly a detour instead when touching cannot pay off
  NoContact  ///< never touch: every potential surface is an obstacle (the non-contact baseline)
};
/// "paper", "smart", "no-contact".
const char* toString(TouchPolicy policy);
/// Parses the names of toString(TouchPolicy); throws glassnav::Error otherwise.
TouchPolicy touchPolicyFromString(const std::string& text);
/// Where a policy's touches aim as the method defines it (PlanningConfig::touch.target): Paper the
/// centroid (subsec:navigation), Smart the crossing point of the safety check, NoContact (never
/// touches) the centroid. The navigator honours planning.touch.target; this is what to set it to.
TouchTarget defaultTouchTarget(TouchPolicy policy);

/// One Smart-policy decision between touching a surface and flying a detour around it (all durations
/// are planned trajectory times [s]; +∞ where no plan was found).
struct SmartDecision {
  int surface_id = -1;  ///< GlassSurface::id of the first surface in the way
  double time = 0.0;    ///< navigator time of the decision [s]
  double detour = 0.0;  ///< detour with the surface and every blocking one on it treated as obstacles [s]
  double touch_if_open = 0.0;   ///< approach + full touch (δ_s+δ_e)/v_touch + on from the end position [s]
  double touch_if_glass = 0.0;  ///< approach + touch to contact + return + detour from the ready pose [s]
  double p_glass = 1.0;         ///< P(glass) used for the expectation (1 unless weight_by_confidence) [-]
  double expected_touch = 0.0;  ///< cost compared with `detour` [s]
  bool chose_detour = false;    ///< true: flew the detour
};

/// The touch-or-detour decision. Implementations: PaperPolicy, SmartPolicy, NoContactPolicy.
class TouchDecisionPolicy {
 public:
  virtual ~TouchDecisionPolicy() = default;
  virtual TouchPolicy kind() const = 0;
  /// False: potential surfaces are never touched, every actionable one is an obstacle (NoContact).
  virtual bool touches() const { return true; }
  /// True: a detour is weighed against each touch; the navigator plans the durations of `d` (detour,
  /// touch_if_open, touch_if_glass) and asks choose().
  virtual bool weighsDetours() const { return false; }
  /// Fills p_glass, expected_touch and chose_detour of `d` from its planned durations, with
  /// `confidence` [-] the surface's segmentation confidence. The base never chooses a detour.
  virtual void choose(SmartDecision& d, double confidence) const;
};

/// Touches the first potential surface in the way, always (subsec:navigation).
class PaperPolicy : public TouchDecisionPolicy {
 public:
  TouchPolicy kind() const override { return TouchPolicy::Paper; }
};

/// Never touches (the non-contact baseline of tab:sim).
class NoContactPolicy : public TouchDecisionPolicy {
 public:
  TouchPolicy kind() const override { return TouchPolicy::NoContact; }
  bool touches() const override { return false; }
};

/// Beyond the paper: flies a detour when its planned duration is at most `detour_advantage` × the touch
/// it replaces. Unweighted, the touch is judged by its best case (the surface is open: touch_if_open),
/// so a detour no longer than touching an opening can never lose; weighted by confidence, by its
/// expectation over P(glass) = confidence.
class SmartPolicy : public TouchDecisionPolicy {
 public:
  /// `detour_advantage` in (0, 1] [-] (NavigatorConfig::detour_advantage); throws glassnav::Error
  /// naming the value otherwise.
  SmartPolicy(double detour_advantage, bool weight_by_confidence);
  TouchPolicy kind() const override { return TouchPolicy::Smart; }
  bool weighsDetours() const override { return true; }
  void choose(SmartDecision& d, double confidence) const override;

 private:
  double detour_advantage_;
  bool weight_by_confidence_;
};

/// The policy object of `policy`; Smart with `detour_advantage` and `weight_by_confidence`.
std::unique_ptr<TouchDecisionPolicy> makeTouchPolicy(TouchPolicy policy, double detour_advantage,
                                                     bool weight_by_confidence);

}  // namespace glassnav
