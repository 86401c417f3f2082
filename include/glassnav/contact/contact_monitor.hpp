#pragma once
/// @file
/// ContactMonitor: the loop a navigator or tool runs — read the sensor, feed the detector, notice stalls
/// and lost devices — in one call, whichever backend the sensor is.

#include "glassnav/contact/contact_event.hpp"
#include "glassnav/contact/contact_sensor.hpp"
#include "glassnav/contact/flex_detector.hpp"

#include <vector>

namespace glassnav {

/// Couples a ContactSensor to a FlexContactDetector. Both are borrowed and must outlive the monitor.
class ContactMonitor {
 public:
  /// Throws glassnav::Error if the two disagree on the module count.
  ContactMonitor(ContactSensor& sensor, FlexContactDetector& detector);

  /// Waits at most `timeout_s` [s] for samples, runs them through the detector and appends the samples
  /// read to `samples` and the resulting events (in time order) to `events`.
  ReadStatus poll(double timeout_s, std::vector<ContactSample>& samples, std::vector<ContactEvent>& events);

  ContactSensor& sensor() { return sensor_; }
  FlexContactDetector& detector() { return detector_; }

 private:
  ContactSensor& sensor_;
  FlexContactDetector& detector_;
};

}  // namespace glassnav
