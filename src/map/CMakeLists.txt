# The maps, as two parts so that a user of the glass surface map alone pulls neither OctoMap nor NLopt:
# - glassnav::surface_map — GlassSurfaceMap (association, fusion, polygon union): core + polygon only.
# - glassnav::map — the OctoMap volumetric map with its confirmed-glass layer; links surface_map so that
#   glassnav::map still offers both, as before the split.
# Debian's octomap-config.cmake defines the imported targets `octomap` and `octomath` (include
# directories attached), so linking `octomap` is enough and find_dependency(octomap) recreates it for
# consumers of the installed package.
glassnav_add_library(surface_map
  SOURCES glass_surface_map.cpp
  PARTS core polygon)

find_package(octomap REQUIRED)
glassnav_add_library(map
  SOURCES volumetric_map.cpp volumetric_depth.cpp volumetric_frame.cpp
  PARTS core polygon surface_map
  PUBLIC octomap
  FIND "octomap")
