# glassnav::contact_core — header-only (INTERFACE, Eigen through glassnav::core): the contact-sensing
# interface and events, the flex detector (flex_detector.hpp), the ADC line protocol (line_protocol.hpp)
# and the module geometry (contact_geometry.hpp); definitions in include/glassnav/contact/detail/.
glassnav_add_library(contact_core HEADER_ONLY
  PARTS core)

# glassnav::contact — contact sensing (paper subsec:flex): the serial ADC and replay backends and the
# contact monitor. Standard library and POSIX (termios, poll) only; links glassnav::contact_core
# for the detector, protocol and geometry.
glassnav_add_library(contact
  SOURCES serial_adc.cpp replay.cpp contact_monitor.cpp
  PARTS core contact_core)
