# glassnav::navigation — the navigator of fig:system / fig:p2p composed from its parts (no middleware):
# surface obstacles and the obstacle planner, stopping and hovering, the committed-safe rule, the touch
# policies, the touch executor, the flight state (header-only), and the Navigator that joins them.
glassnav_add_library(navigation
  SOURCES surface_obstacles.cpp obstacle_planner.cpp stop.cpp committed_safety.cpp
          committed_safety_unresolved.cpp glass_depth_bounds.cpp trajectory_edit.cpp touch_policy.cpp touch_executor.cpp
          navigator_config.cpp navigator.cpp navigator_surfaces.cpp navigator_decide.cpp navigator_choice.cpp
          navigator_plan.cpp navigator_look.cpp navigator_touch.cpp
  PARTS core planning map perception contact)
