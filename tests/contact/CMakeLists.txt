# Contact tests use real pseudo-terminals (openpty: in glibc's libc since 2.34, libutil before).
find_package(nlohmann_json 3.2 REQUIRED)
glassnav_add_test(contact
  SOURCES test_line_protocol.cpp test_flex_detector.cpp test_replay.cpp test_serial_adc.cpp
          test_contact_geometry.cpp test_tool.cpp
  LINK glassnav::contact nlohmann_json::nlohmann_json util)
if(TARGET glassnav-contact)
  # The end-to-end tests run the built tool.
  target_compile_definitions(test_contact PRIVATE GLASSNAV_CONTACT_TOOL="$<TARGET_FILE:glassnav-contact>")
  add_dependencies(test_contact glassnav-contact)
endif()
