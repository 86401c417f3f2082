#include "glassnav/planning/time_allocation.hpp"

#include "glassnav/error.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

namespace glassnav {

namespace {

struct Peaks {
  double velocity = 0.0;
  double acceleration = 0.0;
};

// Sampled ‖v‖ and ‖a‖ maxima: `per_segment` samples per segment when > 0, else every `interval` s.
Peaks samplePeaks(const MinSnapTrajectory& traj, int per_segment, double interval) {
  Peaks p;
  for (const auto& s : traj.segments()) {
    const auto& c = s.coefficients;
    Eigen::Matrix<double, 3, 7> dv;
    Eigen::Matrix<double, 3, 6> da;
    for (int k = 1; k < 8; ++k) dv.col(k - 1) = k * c.col(k);
    for (int k = 2; k < 8; ++k) da.col(k - 2) = k * (k - 1) * c.col(k);
    const int n =
        per_segment > 0 ? per_segment : std::max(1, static_cast<int>(std::ceil(s.duration / interval)));
    for (int i = 0; i <= n; ++i) {
      const double t = s.duration * i / n;
      Eigen::Vector3d v = dv.col(6), a = da.col(5);
      for (int k = 5; k >= 0; --k) v = v * t + dv.col(k);
      for (int k = 4; k >= 0; --k) a = a * t + da.col(k);
      p.velocity = std::max(p.velocity, v.squaredNorm());
      p.acceleration = std::max(p.acceleration, a.squaredNorm());
    }
  }
  p.velocity = std::sqrt(p.velocity);
  p.acceleration = std::sqrt(p.acceleration);
  return p;
}

// The uniform time scale that brings a rest-to-rest trajectory exactly onto its limits (v ∝ 1/s, a ∝ 1/s²).
double feasibilityScale(const Peaks& p, const DynamicLimits& l) {
  return std::max({p.velocity / l.max_velocity, std::sqrt(p.acceleration / l.max_acceleration), 1e-9});
}

void checkInput(const std::vector<Eigen::Vector3d>& waypoints, const EndpointDerivatives& start,
                const EndpointDerivatives& end) {
  if (waypoints.size() < 2)
    fail("trajectory generation needs at least 2 waypoints (got ", waypoints.size(), ")");
  for (size_t i = 0; i < waypoints.size(); ++i)
    if (!waypoints[i].allFinite()) fail("trajectory generation: waypoint ", i, " is not finite");
  if (!start.velocity.allFinite() || !start.acceleration.allFinite() || !end.velocity.allFinite() ||
      !end.acceleration.allFinite())
    fail("trajectory generation: start/end velocity and acceleration must be finite");
}

struct Refinement {
  const std::vector<Eigen::Vector3d>* waypoints;
  const std::vector<double>* initial;
  const std::vector<int>* group;  // parameter of each segment
  EndpointDerivatives start, end;
  DynamicLimits limits;
  const TimeAllocationConfig* config;
  int evaluations = 0;
  std::vector<double> durations;
  MinSnapTrajectory trajectory;  // of the last evaluation; its memory and the workspace are reused
  MinSnapWorkspace workspace;
};

// Refinement parameters: per input leg one log-scale for its first piece, one for its interior pieces
// and one for its last piece. The optimum over every single duration has this shape (slow ends
// where a leg turns or starts, uniform cruise in between) at a fraction of the dimensions, so NLopt
// converges in a hundred evaluations instead of several hundred.
std::vector<int> parameterGroups(const std::vector<int>& leg_of_segment, int* count) {
  std::vector<int> group(leg_of_segment.size());
  int next = -1, last_leg = -1, interior = -1;
  for (size_t i = 0; i < leg_of_segment.size(); ++i) {
    const int leg = leg_of_segment[i];
    const bool first = leg != last_leg;
    const bool last = i + 1 == leg_of_segment.size() || leg_of_segment[i + 1] != leg;
    if (first) {
      group[i] = ++next;
      interior = -1;
    } else if (last) {
      group[i] = ++next;
    } else {
      if (interior < 0) interior = ++next;
      group[i] = interior;
    }
    last_leg = leg;
  }
  *count = next + 1;
  return group;
}

double refinementObjective(unsigned n, const double* x, double* grad, void* data) {
  auto& r = *static_cast<Refinement*>(data);
  (void)grad;  // derivative-free algorithm
  ++r.evaluations;
  try {
    double total = 0.0;
    (void)n;
    for (size_t i = 0; i < r.durations.size(); ++i) {
      r.durations[i] = std::max(r.config->min_segment_duration, (*r.initial)[i] * std::exp(x[(*r.group)[i]]));
      total += r.durations[i];
    }
    MinSnapTrajectory& traj = r.trajectory;
    MinSnapTrajectory::solve(*r.waypoints, r.durations, r.start, r.end, traj, r.workspace);
    const double s = feasibilityScale(samplePeaks(traj, r.config->refine_samples_per_segment, 0.0), r.limits);
    // Cost of the same shape scaled onto its limits: snap ∝ s⁻⁷, time ∝ s.
    return traj.snapCost() * std::pow(s, -7) + r.config->time_weight * s * total;
  } catch (const Error&) {
    return std::numeric_limits<double>::max();
  }
}

// NLopt refinement of the log-durations around `initial`; returns the evaluations spent.
int refine(const std::vector<Eigen::Vector3d>& waypoints, const std::vector<int>& leg_of_segment,
           std::vector<double>& durations, const EndpointDerivatives& start, const EndpointDerivatives& end,
           const DynamicLimits& limits, const TimeAllocationConfig& config) {
  int count = 0;
  const std::vector<int> group = parameterGroups(leg_of_segment, &count);
  const unsigned n = static_cast<unsigned>(count);
  const std::vector<double> initial = durations;
  Refinement data{&waypoints, &initial, &group, start, end, limits, &config, 0, durations, {}, {}};
  // BOBYQA (a bound-constrained quadratic model) converges in far fewer evaluations than simplex methods
  // here; it needs at least two parameters.
  nlopt_opt opt = nlopt_create(n >= 2 ? NLOPT_LN_BOBYQA : NLOPT_LN_SBPLX, n);
  if (opt == nullptr) return 0;
  nlopt_set_lower_bounds1(opt, -config.refine_log_range);
  nlopt_set_upper_bounds1(opt, config.refine_log_range);
  nlopt_set_min_objective(opt, refinementObjective, &data);
  nlopt_set_maxeval(opt, config.max_evaluations);
  nlopt_set_xtol_abs1(opt, config.relative_tolerance);
  nlopt_set_ftol_rel(opt, config.relative_tolerance * 1e-2);
  nlopt_set_initial_step1(opt, config.refine_initial_step);
  std::vector<double> x(n, 0.0);
  double best = 0.0;
  const nlopt_result result = nlopt_optimize(opt, x.data(), &best);
  nlopt_destroy(opt);
  // NLopt returns the best point it evaluated; on failure codes the start point stays.
  if (result > 0 || result == NLOPT_MAXEVAL_REACHED)
    for (size_t i = 0; i < durations.size(); ++i)
      durations[i] = std::max(config.min_segment_duration, initial[i] * std::exp(x[group[i]]));
  return data.evaluations;
}

}  // namespace

std::vector<Eigen::Vector3d> splitLongLegs(const std::vector<Eigen::Vector3d>& waypoints, double max_length,
                                           std::vector<int>* leg_of_segment) {
  if (!std::isfinite(max_length) || !(max_length > 0))
    fail("splitLongLegs: max_length must be finite and > 0 m (got ", max_length, ")");
  std::vector<Eigen::Vector3d> out;
  if (leg_of_segment) leg_of_segment->clear();
  if (waypoints.empty()) return out;
  out.push_back(waypoints.front());
  for (size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const Eigen::Vector3d a = waypoints[i], b = waypoints[i + 1];
    if (!a.allFinite() || !b.allFinite())
      fail("splitLongLegs: waypoint ", i, " or ", i + 1, " is not finite");
    const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / max_length - 1e-9)));
    for (int k = 1; k <= pieces; ++k) {
      out.push_back(k == pieces ? b : Eigen::Vector3d(a + (b - a) * (static_cast<double>(k) / pieces)));
      if (leg_of_segment) leg_of_segment->push_back(static_cast<int>(i));
    }
  }
  return out;
}

std::vector<double> trapezoidalDurations(const std::vector<Eigen::Vector3d>& waypoints, double start_speed,
                                         double end_speed, const DynamicLimits& limits, double min_duration,
                                         double corner_speed_fraction) {
  limits.validate();
  require(std::isfinite(corner_speed_fraction) && corner_speed_fraction > 0 && corner_speed_fraction <= 1,
          "trapezoidalDurations: corner_speed_fraction", corner_speed_fraction, "must be in (0, 1]");
  const size_t m = waypoints.size() < 2 ? 0 : waypoints.size() - 1;
  const double vm = limits.max_velocity, am = limits.max_acceleration;
  std::vector<double> length(m), speed(m + 1, vm);
  for (size_t i = 0; i < m; ++i) length[i] = (waypoints[i + 1] - waypoints[i]).norm();
  if (m == 0) return {};
  for (size_t k = 1; k < m; ++k) {
    const Eigen::Vector3d a = waypoints[k] - waypoints[k - 1], b = waypoints[k + 1] - waypoints[k];
    if (a.norm() < 1e-9 || b.norm() < 1e-9) continue;
    const double cos_turn = std::clamp(a.dot(b) / (a.norm() * b.norm()), -1.0, 1.0);
    speed[k] = std::max(corner_speed_fraction * vm, vm * 0.5 * (1.0 + cos_turn));
  }
  speed[0] = std::min(std::max(start_speed, 0.0), vm);
  speed[m] = std::min(std::max(end_speed, 0.0), vm);
  for (size_t k = 0; k < m; ++k)
    speed[k + 1] = std::min(speed[k + 1], std::sqrt(speed[k] * speed[k] + 2 * am * length[k]));
  for (size_t k = m; k-- > 0;)
    speed[k] = std::min(speed[k], std::sqrt(speed[k + 1] * speed[k + 1] + 2 * am * length[k]));
  std::vector<double> durations(m);
  for (size_t k = 0; k < m; ++k) {
    const double v0 = speed[k], v1 = speed[k + 1], len = length[k];
    // Peak speed of accelerate–(cruise)–decelerate over len, capped by v_m.
    const double peak = std::min(vm, std::sqrt(std::max(0.0, (2 * am * len + v0 * v0 + v1 * v1) / 2)));
    double t;
    if (peak < std::max(v0, v1) - 1e-12) {
      // The passes left a residual mismatch (start speed too high): constant acceleration across.
      t = len > 0 ? 2 * len / std::max(v0 + v1, 1e-9) : 0.0;
    } else {
      const double d_acc = (peak * peak - v0 * v0) / (2 * am), d_dec = (peak * peak - v1 * v1) / (2 * am);
      t = (peak - v0) / am + (peak - v1) / am + std::max(0.0, len - d_acc - d_dec) / std::max(peak, 1e-9);
    }
    durations[k] = std::max(min_duration, t);
  }
  return durations;
}

TrajectoryResult solveWithDurations(const std::vector<Eigen::Vector3d>& waypoints,
                                    const std::vector<double>& durations, const EndpointDerivatives& start,
                                    const EndpointDerivatives& end, const DynamicLimits& limits,
                                    double check_interval) {
  limits.validate();
  checkInput(waypoints, start, end);
  TrajectoryResult r;
  r.waypoints = waypoints;
  for (size_t i = 0; i + 1 < waypoints.size(); ++i) r.leg_of_segment.push_back(static_cast<int>(i));
  r.trajectory = MinSnapTrajectory::solve(waypoints, durations, start, end);
  const Peaks p = samplePeaks(r.trajectory, 0, check_interval);
  r.max_velocity = p.velocity;
  r.max_acceleration = p.acceleration;
  r.within_limits = p.velocity <= limits.max_velocity * (1 + 1e-9) &&
                    p.acceleration <= limits.max_acceleration * (1 + 1e-9);
  for (double d : durations) r.initial_duration += d;
  r.status = PlanStatus::Ok;
  return r;
}

namespace {

// Message for a start or end state beyond the limits; empty when both are within them.
std::string endpointViolation(const EndpointDerivatives& start, const EndpointDerivatives& end,
                              const DynamicLimits& limits, double tol) {
  for (const auto* e : {&start, &end}) {
    const char* which = e == &start ? "start" : "end";
    if (e->velocity.norm() > limits.max_velocity * tol ||
        e->acceleration.norm() > limits.max_acceleration * tol)
      return detail::concat(which, " state exceeds the limits (|v| = ", e->velocity.norm(),
                            " m/s, |a| = ", e->acceleration.norm(), " m/s^2)");
  }
  return {};
}

// Consecutive waypoints closer than 1 µm are merged: a zero-length leg has no sensible duration and
// would force a stop-and-go that slows the whole trajectory down. `input_leg` gets the input leg of
// each merged leg.
std::vector<Eigen::Vector3d> mergeCoincident(const std::vector<Eigen::Vector3d>& waypoints,
                                             std::vector<int>* input_leg) {
  std::vector<Eigen::Vector3d> merged{waypoints.front()};
  for (size_t i = 1; i < waypoints.size(); ++i)
    if ((waypoints[i] - merged.back()).norm() > 1e-6) {
      merged.push_back(waypoints[i]);
      input_leg->push_back(static_cast<int>(i - 1));
    }
  if (merged.size() == 1) {  // all the same point: a hover of the shortest duration
    merged.push_back(waypoints.back());
    input_leg->push_back(0);
  }
  return merged;
}

// Sampled check and time scaling: the smallest uniform scale s of the durations whose trajectory
// meets the limits. For rest-to-rest problems the first prediction is exact (v ∝ 1/s, a ∝ 1/s²);
// with moving ends the scale is bracketed and bisected (geometrically) to within 0.5 %.
class TimeScaler {
 public:
  struct Trial {
    MinSnapTrajectory traj;
    Peaks peaks;  // sampled with refined maxima, kept for the result
    double alpha = 0.0;
  };

  TimeScaler(const TrajectoryResult& r, const std::vector<double>& durations,
             const EndpointDerivatives& start, const EndpointDerivatives& end, const DynamicLimits& limits,
             const TimeAllocationConfig& config, double tol)
      : r_(r), durations_(durations), start_(start), end_(end), limits_(limits), config_(config), tol_(tol) {}

  // The fastest feasible trial found within the iteration budget, if any.
  std::optional<Trial> search() {
    const Trial unit = evaluate(1.0);
    record(1.0, unit);
    // A hair above the prediction so that round-off cannot leave it just above the limit.
    const double predicted = unit.alpha * (1 + 1e-6);
    if (std::abs(predicted - 1.0) > 1e-6 && predicted <= config_.max_time_scale)
      record(predicted, evaluate(predicted));
    const int budget = config_.max_scaling_iterations;
    const double max_scale = config_.max_time_scale;
    while (hi_ == 0.0 && iterations_ < budget && lo_ < max_scale) {
      const double s = std::min(max_scale, std::max(2.0 * std::max(lo_, 1.0), lo_ * unit.alpha));
      record(s, evaluate(s));
    }
    if (hi_ > 0.0 && lo_ == 0.0) {
      // Feasible everywhere seen: look for a faster one below (moving ends can make the prediction short).
      for (double s = hi_ * 0.5; lo_ == 0.0 && iterations_ < budget && best_->alpha < 0.995; s *= 0.5)
        record(s, evaluate(s));
    }
    while (hi_ > 0.0 && lo_ > 0.0 && hi_ / lo_ > 1.005 && best_->alpha < 0.995 && iterations_ < budget) {
      const double s = std::sqrt(lo_ * hi_);
      record(s, evaluate(s));
    }
    return std::move(best_);
  }

  int iterations() const { return iterations_; }
  bool reachedMaxScale() const { return lo_ >= config_.max_time_scale; }

 private:
  Trial evaluate(double scale) {
    std::vector<double> d = durations_;
    for (double& x : d) x = std::max(config_.min_segment_duration, x * scale);
    Trial t{MinSnapTrajectory::solve(r_.waypoints, d, start_, end_), {}, 0.0};
    ++iterations_;
    t.peaks = {t.traj.maxVelocity(config_.check_interval), t.traj.maxAcceleration(config_.check_interval)};
    t.alpha = std::max({t.peaks.velocity / limits_.max_velocity,
                        std::sqrt(t.peaks.acceleration / limits_.max_acceleration), 1e-9});
    return t;
  }

  void record(double scale, Trial t) {
    if (t.alpha <= tol_) {
      if (hi_ == 0.0 || scale < hi_) {
        hi_ = scale;
        best_ = std::move(t);
      }
    } else {
      lo_ = std::max(lo_, scale);
    }
  }

  const TrajectoryResult& r_;
  const std::vector<double>& durations_;
  const EndpointDerivatives& start_;
  const EndpointDerivatives& end_;
  const DynamicLimits& limits_;
  const TimeAllocationConfig& config_;
  const double tol_;
  int iterations_ = 0;
  double lo_ = 0.0, hi_ = 0.0;  // largest infeasible and smallest feasible scale seen (0: none yet)
  std::optional<Trial> best_;
};

}  // namespace

TrajectoryResult generateTrajectory(const std::vector<Eigen::Vector3d>& waypoints,
                                    const EndpointDerivatives& start, const EndpointDerivatives& end,
                                    const DynamicLimits& limits, const TimeAllocationConfig& config) {
  limits.validate();
  config.validate();
  checkInput(waypoints, start, end);
  TrajectoryResult r;
  const double tol = 1 + 1e-9;
  r.message = endpointViolation(start, end, limits, tol);
  if (!r.message.empty()) return r;
  std::vector<int> input_leg;  // input leg index of each merged leg
  const std::vector<Eigen::Vector3d> merged = mergeCoincident(waypoints, &input_leg);
  r.waypoints = splitLongLegs(merged, config.max_segment_length, &r.leg_of_segment);
  for (int& leg : r.leg_of_segment) leg = input_leg[static_cast<size_t>(leg)];
  // The trapezoid runs at a fraction of a_m: a smooth polynomial speeding up averages well below its
  // peak acceleration, so a trapezoid at the full a_m leaves the end pieces too short.
  DynamicLimits trapezoid = limits;
  trapezoid.max_acceleration *= config.trapezoid_acceleration_fraction;
  std::vector<double> durations =
      trapezoidalDurations(r.waypoints, start.velocity.norm(), end.velocity.norm(), trapezoid,
                           config.min_segment_duration, config.corner_speed_fraction);
  for (double d : durations) r.initial_duration += d;
  if (config.refine && durations.size() > 1)
    r.evaluations = refine(r.waypoints, r.leg_of_segment, durations, start, end, limits, config);

  TimeScaler scaler(r, durations, start, end, limits, config, tol);
  std::optional<TimeScaler::Trial> best = scaler.search();
  r.scaling_iterations = scaler.iterations();
  if (!best) {
    r.message = detail::concat("time scaling found no duration scale meeting the limits in ",
                               r.scaling_iterations, " trials",
                               scaler.reachedMaxScale()
                                   ? detail::concat(" (up to TimeAllocationConfig.max_time_scale = ",
                                                    config.max_time_scale, ")")
                                   : std::string());
    return r;
  }
  r.trajectory = std::move(best->traj);
  r.max_velocity = best->peaks.velocity;
  r.max_acceleration = best->peaks.acceleration;
  r.within_limits = true;
  r.status = PlanStatus::Ok;
  return r;
}

}  // namespace glassnav
