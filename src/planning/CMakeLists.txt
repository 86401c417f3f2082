# glassnav::min_snap — header-only (INTERFACE, Eigen through glassnav::core): minimum-snap trajectories and
# their evaluation (min_snap.hpp), with the yaw profile they carry (yaw.hpp) and the planning configuration
# that yaw.hpp uses (planning_config.hpp); definitions in include/glassnav/planning/detail/, including the
# banded Cholesky solver. No NLopt.
glassnav_add_library(min_snap HEADER_ONLY
  PARTS core)

# glassnav::planning — Eigen + NLopt only: time allocation of minimum-snap trajectories, A* over an
# abstract CollisionChecker, the replanner and the motion planner over it (bounds-margin retries, moving
# starts), the glass safety check and the touch action planner; links glassnav::min_snap, so that its users
# still get minimum-snap trajectories and yaw.
# nlohmann_json is header-only and used inside waypoints_io.cpp alone, so it is a build-time
# dependency only: consumers of the installed package never need it.
find_package(NLopt REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)
glassnav_add_library(planning
  SOURCES time_allocation.cpp path_search.cpp replanner.cpp motion_planner.cpp safety_check.cpp
          touch_action.cpp waypoints_io.cpp
  PARTS core min_snap
  PRIVATE NLopt::nlopt $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
  FIND "NLopt")
