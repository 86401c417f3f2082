# glassnav::navigation — the navigator of fig:system / fig:p2p composed from the parts (no middleware):
# surface obstacles, stopping and hovering, and the state machine with its touch policies.
glassnav_add_library(navigation
  SOURCES navigator_config.cpp navigator.cpp navigator_decide.cpp navigator_plan.cpp navigator_touch.cpp
          surface_obstacles.cpp
          stop.cpp committed_safety.cpp
  PARTS core planning map perception contact)
