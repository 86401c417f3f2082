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
