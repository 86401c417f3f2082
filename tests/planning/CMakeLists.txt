find_package(nlohmann_json 3.2 REQUIRED)  # the JSON test reads TRAJ.json back
glassnav_add_test(planning
  SOURCES test_min_snap.cpp test_time_allocation.cpp test_yaw.cpp test_path_search.cpp test_replanner.cpp
          test_motion_planner.cpp test_safety_check.cpp test_touch_action.cpp test_waypoints_io.cpp
  LINK glassnav::planning nlohmann_json::nlohmann_json)

# Smoke tests of the glassnav-plan tool on small inputs (the library behind it is tested above).
if(TARGET glassnav-plan)
  set(plan_out ${CMAKE_CURRENT_BINARY_DIR}/glassnav-plan-out)
  file(MAKE_DIRECTORY ${plan_out})
  add_test(NAME glassnav-plan.straight_10m
           COMMAND glassnav-plan ${CMAKE_CURRENT_SOURCE_DIR}/data/straight_10m.json --out ${plan_out}/straight.json
                   --samples ${plan_out}/straight.csv)
  set_tests_properties(glassnav-plan.straight_10m PROPERTIES LABELS planning
                       PASS_REGULAR_EXPRESSION "10 segments, [0-9.]+ s, 10 m")
  add_test(NAME glassnav-plan.fixed_durations
           COMMAND glassnav-plan ${CMAKE_CURRENT_SOURCE_DIR}/data/fixed_durations.json --out ${plan_out}/fixed.json)
  set_tests_properties(glassnav-plan.fixed_durations PROPERTIES LABELS planning
                       PASS_REGULAR_EXPRESSION "2 segments, 2 s, .*EXCEEDS the limits")
  add_test(NAME glassnav-plan.bad_input
           COMMAND glassnav-plan ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_type.json --out ${plan_out}/bad.json)
  set_tests_properties(glassnav-plan.bad_input PROPERTIES LABELS planning
                       PASS_REGULAR_EXPRESSION "bad_type.json: /waypoints/1/2: expected a number")
endif()
