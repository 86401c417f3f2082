// The touch-or-detour policies alone: what each touches, and Smart's choice from planned durations.
#include "glassnav/error.hpp"
#include "glassnav/navigation/touch_policy.hpp"

#include <catch2/catch.hpp>

#include <limits>

using namespace glassnav;

namespace {

SmartDecision costs(double detour, double open, double glass) {
  SmartDecision d;
  d.detour = detour;
  d.touch_if_open = open;
  d.touch_if_glass = glass;
  return d;
}

}  // namespace

TEST_CASE("each policy says whether it touches and whether it weighs detours") {
  const auto paper = makeTouchPolicy(TouchPolicy::Paper, 0.8, false);
  const auto smart = makeTouchPolicy(TouchPolicy::Smart, 0.8, false);
  const auto none = makeTouchPolicy(TouchPolicy::NoContact, 0.8, false);
  CHECK(paper->kind() == TouchPolicy::Paper);
  CHECK(smart->kind() == TouchPolicy::Smart);
  CHECK(none->kind() == TouchPolicy::NoContact);
  CHECK(paper->touches());
  CHECK(smart->touches());
  CHECK_FALSE(none->touches());
  CHECK_FALSE(paper->weighsDetours());
  CHECK(smart->weighsDetours());
  // A policy that does not weigh detours never chooses one, however short.
  SmartDecision d = costs(1.0, 100.0, 100.0);
  paper->choose(d, 0.9);
  CHECK_FALSE(d.chose_detour);
  CHECK(d.expected_touch == 100.0);
}

TEST_CASE("Smart flies a detour only within detour_advantage of the touch it replaces") {
  const SmartPolicy smart(0.8, false);
  SmartDecision d = costs(7.9, 10.0, 30.0);
  smart.choose(d, 0.5);
  CHECK(d.chose_detour);  // 7.9 <= 0.8 x 10 (unweighted: the touch's best case, an opening)
  CHECK(d.p_glass == 1.0);
  CHECK(d.expected_touch == 10.0);
  d = costs(8.1, 10.0, 30.0);
  smart.choose(d, 0.5);
  CHECK_FALSE(d.chose_detour);
  // No detour found: never chosen, even against a touch that has no plan either.
  const double inf = std::numeric_limits<double>::infinity();
  d = costs(inf, inf, inf);
  smart.choose(d, 0.5);
  CHECK_FALSE(d.chose_detour);
}

TEST_CASE("Smart weighted by confidence compares the detour with the expected touch") {
  const SmartPolicy smart(1.0, true);
  SmartDecision d = costs(15.0, 10.0, 30.0);
  smart.choose(d, 0.25);  // expected = 0.25 x 30 + 0.75 x 10 = 15
  CHECK(d.p_glass == 0.25);
  CHECK(d.expected_touch == Approx(15.0));
  CHECK(d.chose_detour);
  d = costs(15.0, 10.0, 30.0);
  smart.choose(d, 0.2);  // 14 < 15
  CHECK_FALSE(d.chose_detour);
  d = costs(15.0, 10.0, 30.0);
  smart.choose(d, 7.0);  // clamped to 1
  CHECK(d.p_glass == 1.0);
  CHECK(d.expected_touch == 30.0);
}

TEST_CASE("SmartPolicy checks detour_advantage") {
  CHECK_THROWS_WITH(SmartPolicy(0.0, false), Catch::Contains("detour_advantage") && Catch::Contains("0"));
  CHECK_THROWS_AS(SmartPolicy(1.5, false), Error);
  CHECK_NOTHROW(SmartPolicy(1.0, false));
}
