// Simulated flex modules: bending from ground-truth penetration, noise, vibration, ADC quantisation.
#include "glassnav/sim/flex_sensor_sim.hpp"

#include "glassnav/error.hpp"

#include <algorithm>
#include <cmath>

namespace glassnav {

void SimFlexSensorConfig::validate() const {
  require(std::isfinite(sample_rate) && sample_rate > 0 && sample_rate <= 10000,
          "SimFlexSensorConfig.sample_rate", sample_rate, "must be in (0, 10000] Hz");
  require(std::isfinite(module_length) && module_length > 0, "SimFlexSensorConfig.module_length",
          module_length, "must be finite and > 0 m");
  require(std::isfinite(reference_voltage) && reference_voltage > 0, "SimFlexSensorConfig.reference_voltage",
          reference_voltage, "must be finite and > 0 V");
  require(std::isfinite(rest_voltage) && rest_voltage > 0 && rest_voltage < reference_voltage,
          "SimFlexSensorConfig.rest_voltage", rest_voltage,
          "must lie strictly between 0 V and reference_voltage");
  require(std::isfinite(rest_voltage_step), "SimFlexSensorConfig.rest_voltage_step", rest_voltage_step,
          "must be finite V");
  require(std::isfinite(sensitivity) && sensitivity != 0, "SimFlexSensorConfig.sensitivity", sensitivity,
          "must be finite and non-zero V/rad");
  require(std::isfinite(max_bend) && max_bend > 0 && max_bend <= M_PI / 2, "SimFlexSensorConfig.max_bend",
          max_bend, "must be in (0, pi/2] rad");
  require(std::isfinite(noise_sigma) && noise_sigma >= 0, "SimFlexSensorConfig.noise_sigma", noise_sigma,
          "must be finite and >= 0 V");
  require(std::isfinite(vibration_sigma) && vibration_sigma >= 0, "SimFlexSensorConfig.vibration_sigma",
          vibration_sigma, "must be finite and >= 0 V");
  require(std::isfinite(vibration_speed) && vibration_speed > 0, "SimFlexSensorConfig.vibration_speed",
          vibration_speed, "must be finite and > 0 m/s");
  require(adc_bits >= 1 && adc_bits <= 24, "SimFlexSensorConfig.adc_bits", adc_bits,
          "must be in [1, 24] bit");
  require(std::isfinite(fault_start) && std::isfinite(fault_end), "SimFlexSensorConfig.fault_start/fault_end",
          fault_end, "must be finite s");
}

SimulatedFlexSensor::SimulatedFlexSensor(const SceneTruth& truth, ContactGeometryConfig modules,
                                         SimFlexSensorConfig config)
    : truth_(truth), geometry_(std::move(modules)), config_(config), rng_(config.seed) {
  geometry_.config().validate();
  config_.validate();
  for (int m = 0; m < geometry_.modules(); ++m) {
    const double v = config_.rest_voltage + m * config_.rest_voltage_step;
    if (!(v > 0 && v < config_.reference_voltage))
      fail("SimFlexSensorConfig.rest_voltage_step puts module ", m, " at ", v,
           " V, outside (0, reference_voltage)");
  }
  penetration_.resize(static_cast<std::size_t>(geometry_.modules()));
}

Eigen::Vector3d SimulatedFlexSensor::root(int module) const {
  return geometry_.tip(module) - config_.module_length * Eigen::Vector3d::UnitX();
}

double SimulatedFlexSensor::voltage(int module, double depth, double speed) {
  const double bend = std::min(config_.max_bend, std::atan2(depth, config_.module_length));
  const double sigma =
      config_.noise_sigma + config_.vibration_sigma * std::min(2.0, speed / config_.vibration_speed);
  double v = config_.rest_voltage + module * config_.rest_voltage_step + config_.sensitivity * bend;
  v += sigma * normal_(rng_);
  const double counts = std::pow(2.0, config_.adc_bits) - 1.0;
  const double code = std::clamp(std::round(v / config_.reference_voltage * counts), 0.0, counts);
  return code * config_.reference_voltage / counts;
}

void SimulatedFlexSensor::advance(double t, const Eigen::Isometry3d& T_world_body, double speed) {
  if (!std::isfinite(t) || !T_world_body.matrix().allFinite() || !std::isfinite(speed))
    fail("SimulatedFlexSensor::advance: non-finite time, pose or speed (t = ", t, ")");
  if (!last_pose_) {
    last_pose_ = T_world_body;
    t_ = t;
    next_sample_ = static_cast<std::uint64_t>(std::max(0.0, std::floor(t * config_.sample_rate))) + 1;
    return;
  }
  if (t < t_) fail("SimulatedFlexSensor::advance: time went backwards (", t, " s < ", t_, " s)");
  const Eigen::Quaterniond q0(last_pose_->linear()), q1(T_world_body.linear());
  const Eigen::Vector3d p0 = last_pose_->translation(), p1 = T_world_body.translation();
  const bool faulted = config_.fault_end > config_.fault_start;
  for (;;) {
    const double ts = static_cast<double>(next_sample_) / config_.sample_rate;
    if (ts > t + 1e-12) break;
    ++next_sample_;
    const double w = t > t_ ? std::clamp((ts - t_) / (t - t_), 0.0, 1.0) : 1.0;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q0.slerp(w, q1).toRotationMatrix();
    T.translation() = p0 + w * (p1 - p0);
    ContactSample sample;
    sample.t = ts;
    for (int m = 0; m < modules(); ++m) {
      penetration_[static_cast<std::size_t>(m)] = truth_.penetration(T * root(m), T * geometry_.tip(m));
      const bool broken = faulted && ts >= config_.fault_start && ts < config_.fault_end;
      const double v = voltage(m, penetration_[static_cast<std::size_t>(m)].depth, speed);
      sample.values.push_back(broken ? 0.0 : v);
    }
    pending_.push_back(std::move(sample));
    recent_.emplace_back(ts, T);
    if (recent_.size() > 256) recent_.pop_front();
    ++samples_;
  }
  last_pose_ = T_world_body;
  t_ = t;
}

ReadStatus SimulatedFlexSensor::read(std::vector<ContactSample>& out, double /*timeout_s*/) {
  for (auto& s : pending_) out.push_back(std::move(s));
  pending_.clear();
  return ReadStatus::Ok;
}

SensorStats SimulatedFlexSensor::stats() const {
  SensorStats s;
  s.samples = samples_;
  return s;
}

Eigen::Isometry3d SimulatedFlexSensor::bodyPoseAt(double t) const {
  if (recent_.empty()) return last_pose_ ? *last_pose_ : Eigen::Isometry3d::Identity();
  const auto it = std::min_element(recent_.begin(), recent_.end(), [t](const auto& a, const auto& b) {
    return std::abs(a.first - t) < std::abs(b.first - t);
  });
  return it->second;
}

}  // namespace glassnav
