#pragma once
// Definitions of contact_event.hpp, included at its end (header-only: glassnav::contact_core).

#include "glassnav/contact/contact_event.hpp"

namespace glassnav {

inline std::string_view toString(ContactEventType type) {
  switch (type) {
    case ContactEventType::Contact:
      return "contact";
    case ContactEventType::Release:
      return "release";
    case ContactEventType::Fault:
      return "fault";
    case ContactEventType::Recovered:
      return "recovered";
  }
  return "unknown";
}

inline std::string_view toString(FaultReason reason) {
  switch (reason) {
    case FaultReason::None:
      return "none";
    case FaultReason::Stall:
      return "stall";
    case FaultReason::Rail:
      return "rail";
    case FaultReason::LinkLost:
      return "link-lost";
  }
  return "unknown";
}

}  // namespace glassnav
