// JSON, markdown and summary text of glassnav-sim (field names: docs/SIMULATION.md).
#include "output.hpp"

#include "glassnav/error.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace glassnav::sim_tool {

double round3(double v) {
  return std::round(v * 1000.0) / 1000.0;
}

nlohmann::json vec(const Eigen::Vector3d& v) {
  return {round3(v.x()), round3(v.y()), round3(v.z())};
}

nlohmann::json clearanceJson(double v) {
  return std::isfinite(v) ? nlohmann::json(std::round(v * 1e4) / 1e4) : nlohmann::json(nullptr);
}

namespace {

nlohmann::json surfaceJson(const SurfaceRecord& s) {
  nlohmann::json polygon = nlohmann::json::array();
  for (const auto& p : s.surface.polygonWorld()) polygon.push_back(vec(p));
  return {{"id", s.surface.id},
          {"state", toString(s.surface.state)},
          {"centroid", vec(s.surface.centroid)},
          {"normal", vec(s.surface.normal)},
          {"area", round3(s.surface.area())},
          {"observations", s.surface.observations},
          {"confidence", round3(s.surface.confidence)},
          {"polygon", polygon},
          {"pane", s.pane >= 0 ? nlohmann::json(s.pane) : nlohmann::json(nullptr)},
          {"pane_glass", s.pane_glass}};
}

nlohmann::json goalsJson(const RunResult& r) {
  nlohmann::json goals = nlohmann::json::array();
  for (const GoalResult& g : r.goals)
    goals.push_back({{"goal", vec(g.goal)},
                     {"reached", g.reached},
                     {"status", toString(g.status)},
                     {"duration_s", round3(g.duration)},
                     {"path_length_m", round3(g.path_length)},
                     {"contacts", g.contacts}});
  return goals;
}

nlohmann::json touchesJson(const RunResult& r) {
  nlohmann::json touches = nlohmann::json::array();
  for (const TouchRecord& t : r.touches)
    touches.push_back({{"surface", t.surface_id},
                       {"outcome", toString(t.outcome)},
                       {"point", vec(t.point)},
                       {"time", round3(t.time)}});
  return touches;
}

nlohmann::json contactLogJson(const std::vector<ContactRecord>& log) {
  nlohmann::json contact_log = nlohmann::json::array();
  for (const ContactRecord& c : log)
    contact_log.push_back({{"time", round3(c.time)},
                           {"point", vec(c.point)},
                           {"pane", c.pane},
                           {"speed", round3(c.speed)},
                           {"impact", c.impact}});
  return contact_log;
}

nlohmann::json collisionLogJson(const RunResult& r) {
  nlohmann::json collision_log = nlohmann::json::array();
  for (const CollisionRecord& c : r.collision_log)
    collision_log.push_back({{"time", round3(c.time)},
                             {"position", vec(c.position)},
                             {"kind", toString(c.kind)},
                             {"index", c.index},
                             {"speed", round3(c.speed)}});
  return collision_log;
}

// [t, x, y, z, mode] per track point, and [t, mode, reason] per mode change: arrays keep them compact.
nlohmann::json trackJson(const RunResult& r) {
  nlohmann::json track = nlohmann::json::array();
  for (const TrackPoint& p : r.track)
    track.push_back({round3(p.t), round3(p.position.x()), round3(p.position.y()), round3(p.position.z()),
                     toString(p.mode)});
  return track;
}

nlohmann::json modeLogJson(const RunResult& r) {
  nlohmann::json log = nlohmann::json::array();
  for (const ModeChange& m : r.log) log.push_back({round3(m.t), toString(m.mode), m.reason});
  return log;
}

nlohmann::json rejectedJson(const RunResult& r) {
  nlohmann::json rejected = nlohmann::json::object();
  for (std::size_t i = 0; i < kDetectionRejectionCount; ++i)
    rejected[toString(static_cast<DetectionRejection>(i))] = r.rejected_detections[i];
  return rejected;
}

nlohmann::json surfacesJson(const RunResult& r) {
  nlohmann::json surfaces = nlohmann::json::array();
  for (const SurfaceRecord& s : r.surfaces) surfaces.push_back(surfaceJson(s));
  return surfaces;
}

}  // namespace

nlohmann::json timingToJson(const RunTiming& t) {  // declared in output.hpp
  return {{"render", round3(t.render)},       {"depth_insertion", round3(t.depth_insertion)},
          {"detection", round3(t.detection)}, {"surface_map", round3(t.surface_map)},
          {"planning", round3(t.planning)},   {"navigator", round3(t.navigator)},
          {"other", round3(t.other)}};
}

nlohmann::json runToJson(const RunResult& r) {
  const nlohmann::json goals = goalsJson(r), touches = touchesJson(r), surfaces = surfacesJson(r);
  const nlohmann::json contact_log = contactLogJson(r.contact_log), collision_log = collisionLogJson(r);
  const nlohmann::json track = trackJson(r), rejected = rejectedJson(r), log = modeLogJson(r);
  return {{"scene", r.scene},
          {"method", toString(r.method)},
          {"policy", r.policy ? nlohmann::json(toString(*r.policy)) : nlohmann::json(nullptr)},
          {"seed", r.seed},
          {"goals", goals},
          {"reached_all", r.reached_all},
          {"terminated_safely", r.terminated_safely},
          {"duration_s", round3(r.duration_s)},
          {"path_length_m", round3(r.path_length_m)},
          {"contacts", r.contacts},
          {"impacts", r.impacts},
          {"collisions", r.collisions},
          {"solid_tip_strikes", r.solid_tip_strikes},
          {"min_clearance_m", clearanceJson(r.min_clearance_m)},
          {"speed_at_min_clearance_mps", round3(r.speed_at_min_clearance_mps)},
          {"min_clearance_time_s", round3(r.min_clearance_time_s)},
          {"last_resort_stops", r.last_resort_stops},
          {"rejected_detections", rejected},
          {"glass_bounded_readings", r.glass_bounded_readings},
          {"touches", touches},
          {"surfaces", surfaces},
          {"peak_rss_mb", round3(r.peak_rss_mb)},
          {"error", r.error.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.error)},
          {"openings_crossed", r.openings_crossed},
          {"touched_surfaces", r.touchedSurfaces()},
          {"replans", r.replans},
          {"failed_replans", r.failed_replans},
          {"detours_instead_of_touch", r.detours_instead_of_touch},
          {"unreachable_surfaces", r.unreachable_surfaces},
          {"bumper_contacts", r.bumper_contacts},
          {"contact_log", contact_log},
          {"solid_contact_log", contactLogJson(r.solid_contact_log)},
          {"collision_log", collision_log},
          {"frames", r.frames},
          {"sim_time_s", round3(r.sim_time_s)},
          {"wall_time_s", round3(r.wall_time_s)},
          {"timing", timingToJson(r.timing)},
          {"log", log},
          {"track", track}};
}

RunTiming totalTiming(const std::vector<RunResult>& runs) {
  RunTiming sum;
  for (const RunResult& r : runs) sum += r.timing;
  return sum;
}

std::string runSummary(const RunResult& r) {
  std::ostringstream os;
  os << r.scene << ": " << toString(r.method);
  if (r.policy) os << " (" << toString(*r.policy) << ")";
  os << ", seed " << r.seed << "\n";
  for (std::size_t i = 0; i < r.goals.size(); ++i) {
    const GoalResult& g = r.goals[i];
    char b[160];
    std::snprintf(b, sizeof b, "  goal %zu (%.2f, %.2f, %.2f): %s after %.1f s, %.1f m\n", i, g.goal.x(),
                  g.goal.y(), g.goal.z(), toString(g.status), g.duration, g.path_length);
    os << b;
  }
  for (const TouchRecord& t : r.touches) {
    char b[160];
    std::snprintf(b, sizeof b, "  touch surface %d at (%.2f, %.2f, %.2f): %s (t = %.1f s)\n", t.surface_id,
                  t.point.x(), t.point.y(), t.point.z(), toString(t.outcome), t.time);
    os << b;
  }
  char b[320];
  std::snprintf(
      b, sizeof b,
      "  duration %.2f s, path %.2f m, contacts %d, impacts %d, collisions %d, reached all: %s, "
      "terminated safely: %s\n  %ld frames, %.1f simulated s in %.1f wall s (%.1f x real time), peak RSS "
      "%.0f MB\n",
      r.duration_s, r.path_length_m, r.contacts, r.impacts, r.collisions, r.reached_all ? "yes" : "no",
      r.terminated_safely ? "yes" : "no", r.frames, r.sim_time_s, r.wall_time_s,
      r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0, r.peak_rss_mb);
  os << b;
  if (std::isfinite(r.min_clearance_m)) {
    std::snprintf(
        b, sizeof b,
        "  min clearance %.3f m at %.2f m/s (t = %.1f s), last-resort stops %d, solid tip strikes %d\n",
        r.min_clearance_m, r.speed_at_min_clearance_mps, r.min_clearance_time_s, r.last_resort_stops,
        r.solid_tip_strikes);
    os << b;
  }
  if (!r.error.empty()) os << "  ERROR: the run ended early: " << r.error << "\n";
  return os.str();
}

void writeText(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  if (!f) fail(path, ": cannot open for writing");
  f << text;
  if (!f) fail(path, ": write failed");
}

}  // namespace glassnav::sim_tool
