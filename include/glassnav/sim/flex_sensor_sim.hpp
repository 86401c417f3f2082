#pragma once
/// @file
/// The simulated contact-sensing modules (paper subsec:flex) as a glassnav::ContactSensor: each module is
/// a straight flex strip from a root on the vehicle to its tip (ContactGeometryConfig::tips, body frame).
/// When the strip reaches into glass, a frame or a box, it bends by θ = atan(depth / length), and the
/// divider voltage moves by sensitivity·θ. Samples carry that voltage with seeded white noise, rotor
/// vibration that grows with speed, and the ADC's quantisation, at a fixed sample rate, so they go
/// through FlexContactDetector exactly as a serial ADC's would.

#include "glassnav/contact/contact_geometry.hpp"
#include "glassnav/contact/contact_sensor.hpp"
#include "glassnav/sim/scene_truth.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <deque>
#include <optional>
#include <random>
#include <vector>

namespace glassnav {

/// Parameters of SimulatedFlexSensor.
struct SimFlexSensorConfig {
  double sample_rate = 100.0;        ///< ADC sample rate [Hz]
  double module_length = 0.114;      ///< bending length of the strip, a 4.5-inch flex sensor [m]
  double rest_voltage = 1.45;        ///< divider voltage of a straight module [V]
  double rest_voltage_step = -0.04;  ///< module k rests at rest_voltage + k·rest_voltage_step [V]
  double sensitivity = 2.0;          ///< voltage change per bend angle (rising with bend) [V/rad]
  double max_bend = 1.0;             ///< the TPU shell stops bending beyond this angle [rad]
  double noise_sigma = 0.004;        ///< white noise of the reading at rest [V]
  double vibration_sigma = 0.004;    ///< extra noise at `vibration_speed`, proportional to speed [V]
  double vibration_speed = 1.0;      ///< speed at which the vibration noise is vibration_sigma [m/s]
  int adc_bits = 12;                 ///< quantisation of the ADC [bit]
  double reference_voltage = 3.3;    ///< ADC full scale [V]
  /// Fault injection: during [fault_start, fault_end) every module reads 0 V (a broken wire), which the
  /// detector reports as a rail fault. Disabled when fault_end ≤ fault_start [s].
  double fault_start = 0.0;
  double fault_end = 0.0;
  std::uint64_t seed = 1;  ///< noise seed

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// Simulated flex modules. Call advance() as simulated time goes on; read() then returns the samples
/// taken in between. Used from one thread.
class SimulatedFlexSensor final : public ContactSensor {
 public:
  /// `truth` is borrowed and must outlive the sensor. Validates both configs (glassnav::Error).
  SimulatedFlexSensor(const SceneTruth& truth, ContactGeometryConfig modules,
                      SimFlexSensorConfig config = {});

  /// Samples every 1/sample_rate from the previous advance() up to `t` [s], the body pose interpolated
  /// between the previous pose and `T_world_body` (the first call only sets the start). `speed` [m/s]
  /// scales the vibration noise.
  void advance(double t, const Eigen::Isometry3d& T_world_body, double speed);

  int modules() const override { return geometry_.modules(); }
  /// Appends the samples taken since the last read (the timeout is ignored: simulated time never waits).
  ReadStatus read(std::vector<ContactSample>& out, double timeout_s) override;
  double now() const override { return t_; }
  SensorStats stats() const override;

  /// Body pose at the sample nearest to `t` among the most recent samples [s]; the latest pose if none.
  Eigen::Isometry3d bodyPoseAt(double t) const;
  /// What module `module` reached into at the latest sample (depth 0 when free).
  const Penetration& penetration(int module) const {
    return penetration_.at(static_cast<std::size_t>(module));
  }
  /// Root of a module in the body frame: its tip moved back by module_length along body −x [m].
  Eigen::Vector3d root(int module) const;
  const ContactGeometry& geometry() const { return geometry_; }
  const SimFlexSensorConfig& config() const { return config_; }

 private:
  double voltage(int module, double depth, double speed);

  const SceneTruth& truth_;
  ContactGeometry geometry_;
  SimFlexSensorConfig config_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::optional<Eigen::Isometry3d> last_pose_;
  double t_ = 0.0;
  std::uint64_t next_sample_ = 0;  // index of the next sample time k / sample_rate
  std::vector<ContactSample> pending_;
  std::deque<std::pair<double, Eigen::Isometry3d>> recent_;  // (sample time, body pose)
  std::vector<Penetration> penetration_;
  std::uint64_t samples_ = 0;
};

}  // namespace glassnav
