#include "glassnav/contact/contact_monitor.hpp"

#include "glassnav/error.hpp"

namespace glassnav {

ContactMonitor::ContactMonitor(ContactSensor& sensor, FlexContactDetector& detector)
    : sensor_(sensor), detector_(detector) {
  if (sensor.modules() != detector.modules())
    fail("ContactMonitor: the sensor has ", sensor.modules(), " modules but the detector ",
         detector.modules());
}

ReadStatus ContactMonitor::poll(double timeout_s, std::vector<ContactSample>& samples,
                                std::vector<ContactEvent>& events) {
  const std::size_t first = samples.size();
  const ReadStatus status = sensor_.read(samples, timeout_s);
  for (std::size_t i = first; i < samples.size(); ++i) detector_.process(samples[i], events);
  if (status == ReadStatus::LinkLost) detector_.linkLost(sensor_.now(), events);
  // A replay's clock is its last sample, so this only ever fires live, where samples really stopped.
  if (status != ReadStatus::EndOfStream) detector_.checkStall(sensor_.now(), events);
  return status;
}

}  // namespace glassnav
