# glassnav::planning — Eigen + NLopt only: minimum-snap trajectories, time allocation, yaw, A* over an
# abstract CollisionChecker, the replanner and the motion planner over it (bounds-margin retries, moving
# starts), the glass safety check and the touch action planner.
# nlohmann_json is header-only and used inside waypoints_io.cpp alone, so it is a build-time
# dependency only: consumers of the installed package never need it.
find_package(NLopt REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)
glassnav_add_library(planning
  SOURCES planning_config.cpp min_snap.cpp time_allocation.cpp yaw.cpp path_search.cpp
          replanner.cpp motion_planner.cpp safety_check.cpp touch_action.cpp waypoints_io.cpp
  PARTS core
  PRIVATE NLopt::nlopt $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
  FIND "NLopt")
