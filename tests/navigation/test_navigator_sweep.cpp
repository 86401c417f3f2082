// Seeded random sweep: halls with random panes (glass or openings) between start and goal, every
// policy. Properties: the flight ends (goal reached, or hovering at rest), the safety sphere never
// meets real glass, every touch outcome matches the truth, no pane is touched twice, NoContact never
// touches; sensor faults during touches only abort them. The number of scenarios comes from
// GLASSNAV_NAV_SWEEP (default 12).
#include "nav_fixtures.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <random>
#include <sstream>

using namespace glassnav;
using namespace glassnav::test;

namespace {

struct Scenario {
  std::vector<GlassSurface> panes;
  std::vector<bool> glass;
  TouchPolicy policy = TouchPolicy::Paper;
};

Scenario randomScenario(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Scenario s;
  const TouchPolicy policies[] = {TouchPolicy::Paper, TouchPolicy::Smart, TouchPolicy::NoContact};
  s.policy = policies[rng() % 3];
  const int n = 1 + static_cast<int>(rng() % 4);
  for (int i = 0; i < n; ++i) {
    // Panes in rows 1.6 m apart: real panes do not intersect, and centroids beyond τ_c stay apart.
    const double x = 1.8 + 1.6 * i + 0.3 * u(rng);
    const double w = 0.6 + 1.6 * u(rng), h = 0.6 + 1.8 * u(rng);
    const double y = -1.5 + 3.0 * u(rng), z = 0.4 + 1.6 * u(rng);
    // Mostly across the way (normal ≈ x), sometimes turned by up to 17°.
    const double turn = (u(rng) < 0.3 ? 0.6 : 0.0) * (u(rng) - 0.5);
    const Eigen::Vector3d c(x, y, z), along(-std::sin(turn), std::cos(turn), 0);
    s.panes.push_back(makePane(
        {c - along * w / 2 - Eigen::Vector3d(0, 0, h / 2), c + along * w / 2 - Eigen::Vector3d(0, 0, h / 2),
         c + along * w / 2 + Eigen::Vector3d(0, 0, h / 2), c - along * w / 2 + Eigen::Vector3d(0, 0, h / 2)},
        0.5 + 0.5 * u(rng)));
    s.glass.push_back(u(rng) < 0.6);
  }
  return s;
}

}  // namespace

TEST_CASE("random halls: the flight ends safely and every touch tells the truth") {
  const char* env = std::getenv("GLASSNAV_NAV_SWEEP");
  const int count = env ? std::atoi(env) : 20;
  std::mt19937 rng(2025);
  const AxisAlignedBox hall{Eigen::Vector3d(-1, -3, 0), Eigen::Vector3d(10, 3, 2.6)};
  int aborted = 0, confirmed = 0, invalidated = 0, detours = 0;
  for (int k = 0; k < count; ++k) {
    const Scenario sc = randomScenario(rng);
    CAPTURE(k, toString(sc.policy), sc.panes.size());
    NavigatorConfig config = testConfig(hall, sc.policy);
    config.weight_by_confidence = k % 2 == 1;
    Navigator nav(testIntrinsics(), config);
    // Odd scenarios: each pane is detected only when the vehicle comes within 1.3–4 m of it (at speed;
    // 1.3 m still leave room to brake from v_m at a_m with the safety sphere clear).
    const bool late = k % 2 == 1;
    std::vector<double> seen_at(sc.panes.size());
    for (double& d : seen_at) d = std::uniform_real_distribution<double>(1.3, 4.0)(rng);
    std::vector<bool> seen(sc.panes.size(), !late);
    if (!late) nav.addDetections(sc.panes);
    Flight f(nav, {0, 0, 1.2});
    f.before_step = [&](Flight& g) {
      for (size_t i = 0; i < sc.panes.size(); ++i)
        if (!seen[i] &&
            distanceToSurfacePolygon(sc.panes[i].frame, sc.panes[i].polygon, g.state.position) < seen_at[i]) {
          nav.addDetections({sc.panes[i]});
          seen[i] = true;
        }
    };
    for (size_t i = 0; i < sc.panes.size(); ++i)
      if (sc.glass[i]) f.glass.push_back(sc.panes[i]);
    // Every third scenario: the contact sensor faults during some touches and recovers 3 s later.
    const bool faults = k % 3 == 2;
    double recover_at = -1.0;
    std::bernoulli_distribution fault_now(0.01);
    f.after_step = [&](Flight& g) {
      ContactEvent e;
      e.t = g.t;
      if (faults && g.command.touching && recover_at < 0 && fault_now(rng)) {
        e.type = ContactEventType::Fault;
        nav.addContactEvent(e, g.bodyPose());
        recover_at = g.t + 3.0;
      } else if (recover_at >= 0 && g.t >= recover_at) {
        e.type = ContactEventType::Recovered;
        nav.addContactEvent(e, g.bodyPose());
        recover_at = -1.0;
      }
    };
    nav.setGoal({8.5, 0, 1.2});
    const bool ended = f.runToEnd(240.0);
    INFO(f.command.reason);
    std::ostringstream what;
    for (size_t i = 0; i < sc.panes.size(); ++i)
      what << "pane " << i << (sc.glass[i] ? " glass" : " open") << " c " << sc.panes[i].centroid.transpose()
           << " area " << sc.panes[i].area() << "\n";
    for (const auto& r : nav.stats().touches)
      what << "touch " << r.surface_id << " " << toString(r.outcome) << " at " << r.point.transpose() << "\n";
    for (const auto& r : f.reasons) what << "  > " << r << "\n";
    INFO(what.str());
    // Panes are spaced beyond τ_c, so each is its own surface (if it was seen at all).
    CHECK(nav.surfaces().size() <= sc.panes.size());
    REQUIRE(ended);
    // Confirmed panes are voxels in the map, whose sphere check compares voxel centres: it can let the
    // sphere in by up to √3 voxel sizes (VolumetricMap::isFree); potential panes are exact obstacles.
    const double voxel_slack = std::sqrt(3.0) * nav.config().volumetric.resolution;
    CHECK(f.min_glass_distance > nav.config().planning.vehicle_radius - voxel_slack);
    std::vector<int> touched(nav.surfaces().size(), 0);
    for (const TouchRecord& r : nav.stats().touches) {
      REQUIRE(r.surface_id >= 0);
      aborted += r.outcome == TouchOutcome::Aborted;
      confirmed += r.outcome == TouchOutcome::Confirmed;
      invalidated += r.outcome == TouchOutcome::Invalidated;
      if (r.outcome == TouchOutcome::Aborted) continue;
      ++touched[static_cast<size_t>(r.surface_id)];
      // Surfaces fused from overlapping panes take the id of the first; look the truth up by the point.
      bool on_glass = false;
      for (const auto& g : f.glass)
        on_glass = on_glass || distanceToSurfacePolygon(g.frame, g.polygon, r.point) < 0.05;
      CHECK((r.outcome == TouchOutcome::Confirmed) == on_glass);
    }
    for (int n : touched) CHECK(n <= 1);
    if (sc.policy == TouchPolicy::NoContact) CHECK(nav.stats().touches.empty());
    detours += nav.stats().detours_instead_of_touch;
  }
  // The sweep reaches every branch it is meant to exercise.
  if (count >= 20) {
    CHECK(aborted > 0);
    CHECK(confirmed > 0);
    CHECK(invalidated > 0);
    CHECK(detours > 0);
  }
}
