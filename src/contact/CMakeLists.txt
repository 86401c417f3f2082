# glassnav::contact — contact sensing (paper subsec:flex): sensor interface, serial ADC and replay backends,
# flex-signal detection, module geometry. Standard library and POSIX (termios, poll) only, plus glassnav::core
# for Eigen in ContactGeometry.
glassnav_add_library(contact
  SOURCES flex_detector.cpp line_protocol.cpp serial_adc.cpp replay.cpp contact_monitor.cpp contact_geometry.cpp
  PARTS core)
