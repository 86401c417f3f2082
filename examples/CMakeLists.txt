# Numbered integration examples; each is also a ctest test (label "example"), so CI runs every one.
set(example_data ${PROJECT_SOURCE_DIR}/data)

add_executable(01_fit_glass_boundary 01_fit_glass_boundary.cpp)
target_link_libraries(01_fit_glass_boundary PRIVATE glassnav::polygon)
glassnav_target_defaults(01_fit_glass_boundary)
if(GLASSNAV_BUILD_TESTS)
  add_test(NAME example.01_fit_glass_boundary COMMAND 01_fit_glass_boundary ${example_data}/points/window_views.xyz)
  set_tests_properties(example.01_fit_glass_boundary PROPERTIES LABELS example
                       PASS_REGULAR_EXPRESSION "fused: [0-9]+ vertices, area 1\\.[6-9]")
endif()

# 02–05: how an autopilot stack composes the parts without middleware (issue 7). Examples that
# render with the simulated camera link glassnav::sim; the others only the parts they use.
if(TARGET glassnav::sim)
  add_executable(02_detect_one_frame 02_detect_one_frame.cpp)
  target_link_libraries(02_detect_one_frame PRIVATE glassnav::sim glassnav::perception)
  glassnav_target_defaults(02_detect_one_frame)
  if(GLASSNAV_BUILD_TESTS)
    add_test(NAME example.02_detect_one_frame COMMAND 02_detect_one_frame ${example_data}/scenes/corridor.json)
    set_tests_properties(example.02_detect_one_frame PROPERTIES LABELS example
                         PASS_REGULAR_EXPRESSION "3 detections, 0 rejected.*cut by the image border.*in full view: 0\\.0[0-4]")
  endif()
endif()

if(TARGET glassnav::sim)
  add_executable(03_glass_map_sequence 03_glass_map_sequence.cpp)
  target_link_libraries(03_glass_map_sequence PRIVATE glassnav::sim glassnav::perception glassnav::map)
  glassnav_target_defaults(03_glass_map_sequence)
  if(GLASSNAV_BUILD_TESTS)
    add_test(NAME example.03_glass_map_sequence COMMAND 03_glass_map_sequence ${example_data}/scenes/corridor.json
                                                        ${example_data}/scenes/corridor.traj.txt)
    set_tests_properties(example.03_glass_map_sequence PROPERTIES LABELS example
                         PASS_REGULAR_EXPRESSION "surfaces: 5, panes seen: 5 of 5, duplicates: 0")
  endif()
endif()

add_executable(04_touch_from_contact 04_touch_from_contact.cpp)
target_link_libraries(04_touch_from_contact PRIVATE glassnav::planning glassnav::map glassnav::contact)
glassnav_target_defaults(04_touch_from_contact)
if(GLASSNAV_BUILD_TESTS)
  add_test(NAME example.04_touch_from_contact COMMAND 04_touch_from_contact)
  set_tests_properties(example.04_touch_from_contact PROPERTIES LABELS example
                       PASS_REGULAR_EXPRESSION "surface 0 confirmed, shifted by 0\\.0[3-6][0-9] m.*centroid free: no.*return to the ready pose: ok")
endif()

if(TARGET glassnav::sim)
  add_executable(05_navigator_loop 05_navigator_loop.cpp)
  target_link_libraries(05_navigator_loop PRIVATE glassnav::navigation glassnav::sim)
  glassnav_target_defaults(05_navigator_loop)
  if(GLASSNAV_BUILD_TESTS)
    add_test(NAME example.05_navigator_loop COMMAND 05_navigator_loop paper)
    set_tests_properties(example.05_navigator_loop PROPERTIES LABELS example
                         PASS_REGULAR_EXPRESSION "goal reached.*: confirmed.*: invalidated.*touches: 2")
  endif()
endif()

# 06: the serial ADC, the pose history and the navigator in threads at real rates (issue 17); its test
# streams the ADC into a pseudo-terminal (tests/contact/test_serial_loop_example.cpp).
find_package(Threads REQUIRED)
add_executable(06_serial_adc_loop 06_serial_adc_loop.cpp)
target_link_libraries(06_serial_adc_loop PRIVATE glassnav::navigation glassnav::contact glassnav::io
                                                 glassnav::perception Threads::Threads)
glassnav_target_defaults(06_serial_adc_loop)
