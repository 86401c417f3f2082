#pragma once
/// @file
/// Events of the contact-sensing modules: what a navigator consumes from FlexContactDetector.

#include <string_view>

namespace glassnav {

/// Kind of a contact event.
enum class ContactEventType {
  Contact,    ///< onset: the module bent past its threshold for the debounce count
  Release,    ///< the module came back inside its release (hysteresis) threshold
  Fault,      ///< the module's signal cannot be trusted (stalled, stuck at a rail, device lost)
  Recovered,  ///< good samples are back after a fault; the module starts released
};

/// Why a module faulted (None for the other event types).
enum class FaultReason {
  None,
  Stall,     ///< no sample for longer than FlexDetectorConfig::stall_timeout
  Rail,      ///< the value stayed at 0 V or the reference voltage for FlexDetectorConfig::rail_duration
  LinkLost,  ///< the backend reported that its device went away
};

/// One event of one module.
struct ContactEvent {
  double t = 0.0;  ///< time, in the sensor's time base [s]
  ContactEventType type = ContactEventType::Contact;
  int module = 0;                          ///< 0-based module index [-]
  double value = 0.0;                      ///< the module's voltage that caused the event [V]
  double threshold = 0.0;                  ///< the threshold crossed (see docs/CONTACT.md) [V]
  FaultReason reason = FaultReason::None;  ///< for Fault events
};

/// "contact", "release", "fault" or "recovered": the names of the JSON event contract.
std::string_view toString(ContactEventType type);
/// "none", "stall", "rail" or "link-lost".
std::string_view toString(FaultReason reason);

}  // namespace glassnav

#include "glassnav/contact/detail/contact_event_impl.hpp"
