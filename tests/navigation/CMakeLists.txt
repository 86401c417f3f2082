glassnav_add_test(navigation
  SOURCES nav_fixtures.cpp test_navigator_flow.cpp test_navigator_touch.cpp test_navigator_policies.cpp test_navigation_parts.cpp test_navigator_sweep.cpp test_committed_safety.cpp test_rule_glass.cpp test_glass_depth_bounds.cpp
          test_touch_policy.cpp test_flight_state.cpp test_touch_executor.cpp test_obstacle_planner.cpp
          test_navigator_parts_given.cpp
  LINK glassnav::navigation)
