// The closed loop: camera → segmenter → navigator → trajectory → vehicle → flex modules → detector.
#include "sim_loop.hpp"

#include "glassnav/error.hpp"
#include "glassnav/io/process.hpp"
#include "glassnav/perception/glass_segmenter.hpp"
#include "glassnav/planning/touch_action.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace glassnav::sim_detail {

namespace {

// Perfect tracking: the state of `trajectory` at local time `local`, holding its end at rest after it.
VehicleState sampleState(const MinSnapTrajectory& trajectory, double local) {
  VehicleState s;
  const double end = trajectory.duration();
  const double tt = std::clamp(local, 0.0, end);
  s.position = trajectory.position(tt);
  s.yaw = trajectory.yaw(tt);
  if (local < end) {
    s.velocity = trajectory.velocity(tt);
    s.acceleration = trajectory.acceleration(tt);
    s.yaw_rate = trajectory.yawRate(tt);
  }
  return s;
}

double yawToward(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Vector2d d = (to - from).head<2>();
  return d.norm() > 1e-9 ? std::atan2(d.y(), d.x()) : 0.0;
}

RgbdCameraConfig seeded(RgbdCameraConfig c, std::uint64_t seed) {
  c.seed = seed;
  return c;
}

SegmenterNoiseConfig seeded(SegmenterNoiseConfig c, std::uint64_t seed) {
  c.seed = seed ^ 0x51ed270b27a1f3c5ULL;  // its own stream
  return c;
}

SimFlexSensorConfig seeded(SimFlexSensorConfig c, std::uint64_t seed) {
  c.seed = seed ^ 0x9e3779b97f4a7c15ULL;  // a stream of its own, apart from the camera's
  return c;
}

VehicleState atRest(const Eigen::Vector3d& position, double yaw) {
  VehicleState s;
  s.position = position;
  s.yaw = yaw;
  return s;
}

}  // namespace

RunLoop::RunLoop(const Scene& scene, const SimulatorConfig& config, const NavigatorConfig& navigator,
                 Navigator* nav, ContactBasedNavigator* cb)
    : scene_(scene),
      config_(config),
      nav_(nav),
      cb_(cb),
      camera_config_(seeded(config.camera, config.seed)),
      camera_(scene, camera_config_),
      segmenter_noise_(seeded(config.segmenter_noise, config.seed)),
      truth_(scene),
      flex_(truth_, navigator.contact, seeded(config.flex, config.seed)),
      detector_(flex_.modules(), config.flex_detector),
      monitor_(flex_, detector_),
      T_body_camera_(navigator.planning.touch.T_body_camera),
      v_touch_(navigator.planning.touch.touch_velocity) {
  r_.scene = scene.name;
  r_.method = config.method;
  if (hasPolicy(config.method)) r_.policy = config.policy;
  r_.seed = config.seed;
  state_ = atRest(scene.start, yawToward(scene.start, scene.goals.front()));
  frozen_ = state_;  // at rest at the start until the first command
}

void RunLoop::moveVehicle(double t) {
  if (frozen_)
    state_ = *frozen_;
  else if (trajectory_)
    state_ = sampleState(*trajectory_, t - start_time_);
  T_world_body_ = TouchActionPlanner::bodyPose(state_.position, state_.yaw);
}

void RunLoop::checkGroundTruth(double t, const Eigen::Vector3d& previous) {
  const Proximity near = truth_.nearestObstacle(state_.position, config_.safety_radius);
  const bool colliding = near.hit() && near.distance < config_.safety_radius;
  if (colliding && !in_collision_) {
    r_.collision_log.push_back({t, state_.position, near.kind, near.index, state_.velocity.norm()});
    goal_collided_ = goal_active_;
  }
  in_collision_ = colliding;
  trackClearance(t);
  for (int pane : truth_.panesCrossed(previous, state_.position)) {
    const bool opening = !scene_.panes[static_cast<std::size_t>(pane)].glass;
    auto& crossed = r_.openings_crossed;
    if (opening && std::find(crossed.begin(), crossed.end(), pane) == crossed.end()) crossed.push_back(pane);
  }
}

void RunLoop::trackClearance(double t) {
  // The glass a touch aims at is exempt while touching: reaching it is the method, not a graze.
  int skip = -1;
  if (nav_ && mode_ == NavigatorMode::Touching)
    if (const std::optional<TouchAction> touch = nav_->currentTouch())
      skip = truth_.paneNear(touch->target, touch->normal);
  // Only geometry nearer than the smallest clearance so far can lower it: the search radius prunes.
  const Proximity near =
      truth_.nearestObstacle(state_.position, r_.min_clearance_m + config_.safety_radius, skip);
  if (!near.hit()) return;
  const double clearance = near.distance - config_.safety_radius;
  if (clearance >= r_.min_clearance_m) return;
  r_.min_clearance_m = clearance;
  r_.speed_at_min_clearance_mps = state_.velocity.norm();
  r_.min_clearance_time_s = t;
}

void RunLoop::senseContact(double t) {
  const double speed = state_.velocity.norm();
  bool touching_glass = false;
  Eigen::Vector3d point = state_.position;
  int pane = -1;
  if (nav_) {
    flex_.advance(t, T_world_body_, speed);
    bool touching_solid = false;
    ContactRecord solid;
    for (int m = 0; m < flex_.modules(); ++m) {
      const Penetration& p = flex_.penetration(m);
      if (p.depth <= 0 || p.kind == TruthKind::None) continue;
      if (p.kind == TruthKind::Glass && !touching_glass)
        touching_glass = true, point = p.point, pane = p.index;
      if (p.kind != TruthKind::Glass && !touching_solid) {
        touching_solid = true;
        solid = {t, p.point, p.index, speed, speed > config_.impact_speed_factor * v_touch_};
      }
    }
    if (touching_solid && !solid_contact_) {
      r_.solid_contact_log.push_back(solid);
      if (solid.impact) ++r_.solid_tip_strikes;
    }
    solid_contact_ = touching_solid;
    samples_.clear();
    events_.clear();
    monitor_.poll(0.0, samples_, events_);
    for (const ContactEvent& e : events_) {
      const Eigen::Isometry3d T_event = flex_.bodyPoseAt(e.t);
      nav_->addContactEvent(e, T_event);
      // The executor stops a touch at its first contact (NavigatorCommand::touching).
      if (e.type == ContactEventType::Contact && cmd_.touching && !frozen_) {
        frozen_ = atRest(T_event.translation(), state_.yaw);
        state_ = *frozen_;
      }
    }
  } else {
    const double bumper = config_.contact_based.bumper_radius;
    const Proximity b = truth_.nearestObstacle(state_.position, bumper);
    const bool hit = b.hit() && b.distance < bumper;
    if (hit && !bumper_contact_ && goal_active_) {  // the bumper absorbs it: the vehicle stops
      ++r_.bumper_contacts;
      cb_->addBumperContact(t, b.point);
      frozen_ = atRest(state_.position, state_.yaw);
    }
    bumper_contact_ = hit;
    if (hit && b.kind == TruthKind::Glass) touching_glass = true, point = b.point, pane = b.index;
  }
  if (touching_glass && !glass_contact_ && t - last_glass_contact_ > config_.contact_merge_gap)
    r_.contact_log.push_back({t, point, pane, speed, speed > config_.impact_speed_factor * v_touch_});
  if (touching_glass) last_glass_contact_ = t;
  glass_contact_ = touching_glass;
}

void RunLoop::renderFrame(double t) {
  if (t < next_frame_ - 1e-9) return;
  next_frame_ += 1.0 / config_.camera_rate;
  std::vector<GlassInstance> instances;
  {
    const ScopedTimer timer(render_s_);
    camera_.render(T_world_body_ * T_body_camera_, static_cast<std::uint64_t>(r_.frames), frame_);
    if (!cb_) {
      instances = instancesFromLabels(frame_.mask, frame_.confidence);
      for (GlassInstance& g : instancesFromLabels(frame_.mask_overlap, frame_.confidence)) {
        g.behind_opening = true;
        instances.push_back(std::move(g));
      }
    }
  }
  frame_.timestamp = t;
  ++r_.frames;
  if (cb_) {  // vision ignored: depth only
    cb_->addDepth(DepthImageView::fromU16(frame_.depth.ptr<std::uint16_t>(), frame_.depth.cols,
                                          frame_.depth.rows, frame_.depth_scale),
                  *frame_.T_world_camera);
    return;
  }
  if (config_.method == SimMethod::Oracle) {  // the oracle's segmenter knows which panes are glass
    const auto opening = [&](const GlassInstance& g) {
      return !scene_.panes[static_cast<std::size_t>(g.label - 1)].glass;
    };
    instances.erase(std::remove_if(instances.begin(), instances.end(), opening), instances.end());
  }
  instances = segmenter_noise_.apply(std::move(instances), frame_.mask, frame_.depth);  // off: unchanged
  nav_->addFrame(frame_, instances);
}

void RunLoop::startGoal(double t, bool tell_navigator) {
  if (tell_navigator) {
    if (nav_)
      nav_->setGoal(scene_.goals[goal_]);
    else
      cb_->setGoal(scene_.goals[goal_]);
  }
  goal_active_ = true;
  goal_start_ = t;
  goal_path_start_ = r_.path_length_m;
  goal_contacts_start_ = r_.contact_log.size();
  goal_collided_ = false;
  hover_since_ = -1.0;
}

void RunLoop::finishGoal(double t, bool reached, GoalStatus status) {
  GoalResult g;
  g.goal = scene_.goals[goal_];
  g.reached = reached;
  g.status = goal_collided_ ? GoalStatus::Collision : status;
  g.duration = t - goal_start_;
  g.path_length = r_.path_length_m - goal_path_start_;
  g.contacts = static_cast<int>(r_.contact_log.size() - goal_contacts_start_);
  r_.goals.push_back(g);
  ++goal_;
  goal_active_ = false;
}

void RunLoop::navigate(double t) {
  // The first goal once the flex detector has calibrated at rest.
  if (!goal_active_ && goal_ == 0 && t >= config_.calibration_time && (cb_ || detector_.calibrated())) {
    first_goal_time_ = t;
    startGoal(t, true);
  }
  if (goal_ == 0 && !goal_active_ && t > config_.calibration_time + 10.0)
    fail("Simulator: the flex detector did not calibrate within ", t, " s");
  if (!goal_active_) return;
  cmd_ = nav_ ? nav_->step(t, state_) : cb_->step(t, state_);
  if (cmd_.new_trajectory || cmd_.mode != mode_) r_.log.push_back({t, cmd_.mode, cmd_.reason});
  mode_ = cmd_.mode;
  if (cmd_.new_trajectory && cmd_.trajectory) {
    trajectory_ = cmd_.trajectory;
    start_time_ = cmd_.start_time;
    frozen_.reset();
  }
  hover_since_ = mode_ == NavigatorMode::Hovering ? (hover_since_ < 0 ? t : hover_since_) : -1.0;
  if (mode_ == NavigatorMode::Reached)
    finishGoal(t, true, GoalStatus::Reached);
  else if (hover_since_ >= 0 && t - hover_since_ >= config_.no_path_hover_time)
    finishGoal(t, false, GoalStatus::NoPath);
  else if (t - goal_start_ >= config_.goal_timeout)
    finishGoal(t, false, GoalStatus::Timeout);
  if (!goal_active_ && goal_ < scene_.goals.size()) startGoal(t, true);  // on from wherever the vehicle is
}

RunResult RunLoop::run(const SimProgressFn& progress) {
  const auto wall_start = std::chrono::steady_clock::now();
  double next_record = 0.0, next_progress = 0.0, t = 0.0;
  try {
    for (long k = 0; goal_ < scene_.goals.size(); ++k) {
      t = static_cast<double>(k) * config_.time_step;
      const Eigen::Vector3d previous = state_.position;
      moveVehicle(t);
      r_.path_length_m += (state_.position - previous).norm();
      checkGroundTruth(t, previous);
      senseContact(t);
      renderFrame(t);
      navigate(t);
      if (t >= next_record - 1e-9) {
        next_record += config_.record_interval;
        r_.track.push_back({t, state_.position, mode_});
      }
      if (progress && t >= next_progress) {
        next_progress += 1.0;
        progress({static_cast<int>(goal_), static_cast<int>(scene_.goals.size()), t, mode_});
      }
    }
  } catch (const std::exception& e) {
    // A failure inside the navigator or its planners ends the run: reported, not hidden; the goals left
    // are timeouts (never reached).
    r_.error = detail::concat("t = ", t, " s: ", e.what());
    while (goal_ < scene_.goals.size()) {
      if (!goal_active_) startGoal(t, false);
      finishGoal(t, false, GoalStatus::Timeout);
    }
  }
  r_.sim_time_s = t;
  r_.duration_s = t - first_goal_time_;
  r_.track.push_back({t, state_.position, mode_});
  finishRun();
  r_.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  r_.peak_rss_mb = peakRssMb();
  const NavigatorTiming& n = nav_ ? nav_->stats().timing : cb_->stats().timing;
  RunTiming& timing = r_.timing;
  timing.render = render_s_;
  timing.depth_insertion = n.depth_insertion;
  timing.detection = n.detection;
  timing.surface_map = n.surface_map;
  timing.planning = n.planning;
  timing.navigator = n.own();
  timing.other = r_.wall_time_s - render_s_ - n.total;
  return std::move(r_);
}

void RunLoop::finishRun() {
  r_.collisions = static_cast<int>(r_.collision_log.size());
  r_.contacts = static_cast<int>(r_.contact_log.size());
  r_.impacts = static_cast<int>(std::count_if(r_.contact_log.begin(), r_.contact_log.end(),
                                              [](const ContactRecord& x) { return x.impact; }));
  r_.reached_all =
      std::all_of(r_.goals.begin(), r_.goals.end(), [](const GoalResult& g) { return g.reached; });
  const GoalStatus last = r_.goals.back().status;
  r_.terminated_safely = r_.collisions == 0 && (last == GoalStatus::Reached || last == GoalStatus::NoPath) &&
                         state_.velocity.norm() < 0.1;
  if (cb_) {  // no committed-safe rule, so no last-resort stops (r_.last_resort_stops stays 0)
    r_.replans = cb_->stats().replans;
    r_.failed_replans = cb_->stats().failed_replans;
    return;
  }
  const NavigatorStats& s = nav_->stats();
  r_.touches = s.touches;
  r_.replans = s.replans;
  r_.failed_replans = s.failed_replans;
  r_.detours_instead_of_touch = s.detours_instead_of_touch;
  r_.unreachable_surfaces = s.unreachable_surfaces;
  r_.last_resort_stops = s.last_resort_stops;
  r_.rejected_detections = s.rejected_detections;
  r_.glass_bounded_readings = s.glass_bounded_readings;
  for (const GlassSurface& g : nav_->surfaces().surfaces()) {
    SurfaceRecord rec;
    rec.surface = g;
    rec.pane = truth_.matchPane(g.centroid, g.normal);
    rec.pane_glass = rec.pane >= 0 && scene_.panes[static_cast<std::size_t>(rec.pane)].glass;
    r_.surfaces.push_back(std::move(rec));
  }
}

}  // namespace glassnav::sim_detail
