# Contact tests use real pseudo-terminals (openpty: in glibc's libc since 2.34, libutil before).
find_package(nlohmann_json 3.2 REQUIRED)
glassnav_add_test(contact
  SOURCES test_line_protocol.cpp test_flex_detector.cpp test_replay.cpp test_serial_adc.cpp
          test_contact_geometry.cpp test_tool.cpp test_serial_loop_example.cpp
  LINK glassnav::contact nlohmann_json::nlohmann_json util)
if(TARGET glassnav-contact)
  # The end-to-end tests run the built tool.
  target_compile_definitions(test_contact PRIVATE GLASSNAV_CONTACT_TOOL="$<TARGET_FILE:glassnav-contact>")
  add_dependencies(test_contact glassnav-contact)
endif()
if(TARGET 06_serial_adc_loop AND TARGET glassnav-render)
  # examples/06_serial_adc_loop end to end, on a sequence the render tool writes.
  target_compile_definitions(test_contact PRIVATE GLASSNAV_SERIAL_LOOP_EXAMPLE="$<TARGET_FILE:06_serial_adc_loop>"
                                                  GLASSNAV_RENDER_TOOL="$<TARGET_FILE:glassnav-render>")
  add_dependencies(test_contact 06_serial_adc_loop glassnav-render)
endif()
