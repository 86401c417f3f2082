# glassnav::map — the OctoMap volumetric map with its confirmed-glass layer (volumetric_*.cpp) and the
# glass surface map (glass_surface_map*.cpp). Every .cpp in this folder belongs to the target.
# Debian's octomap-config.cmake defines the imported targets `octomap` and `octomath` (include
# directories attached), so linking `octomap` is enough and find_dependency(octomap) recreates it for
# consumers of the installed package.
find_package(octomap REQUIRED)
file(GLOB map_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
glassnav_add_library(map
  SOURCES ${map_sources}
  PARTS core polygon planning
  PUBLIC octomap
  FIND "octomap")
