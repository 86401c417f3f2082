# A tiny downstream project: builds against an installed glassnav through find_package.
cmake_minimum_required(VERSION 3.16)
project(glassnav_consumer LANGUAGES CXX)
# Only the parts this consumer uses are loaded, with only their dependencies: the glass surface map
# (and the core and polygon parts it links), never OctoMap, NLopt or OpenCV.
find_package(glassnav 0.1 REQUIRED COMPONENTS surface_map)
add_executable(glassnav_consumer main.cpp)
target_link_libraries(glassnav_consumer PRIVATE glassnav::surface_map)
foreach(forbidden IN ITEMS glassnav::perception glassnav::map glassnav::planning octomap)
  if(TARGET ${forbidden})
    message(FATAL_ERROR "COMPONENTS surface_map must not load ${forbidden}")
  endif()
endforeach()

# The header-only parts: glassnav::core (plane, RANSAC, polygons, glass surface, collision checker, pose
# buffer), glassnav::min_snap and glassnav::contact_core (flex detector, line protocol, contact geometry)
# load as INTERFACE targets with Eigen alone: no NLopt, no compiled planning or contact part.
find_package(glassnav 0.1 REQUIRED COMPONENTS min_snap contact_core)
foreach(part IN ITEMS core min_snap contact_core)
  get_target_property(type glassnav::${part} TYPE)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    message(FATAL_ERROR "glassnav::${part} must be header-only (INTERFACE), not ${type}")
  endif()
endforeach()
foreach(forbidden IN ITEMS glassnav::planning glassnav::contact NLopt::nlopt)
  if(TARGET ${forbidden})
    message(FATAL_ERROR "COMPONENTS min_snap contact_core must not load ${forbidden}")
  endif()
endforeach()

# Used from include/ alone: no glassnav target or library linked, only the include directory and Eigen.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
get_target_property(glassnav_include glassnav::core INTERFACE_INCLUDE_DIRECTORIES)
add_executable(glassnav_header_only header_only.cpp)
target_include_directories(glassnav_header_only PRIVATE ${glassnav_include})
target_link_libraries(glassnav_header_only PRIVATE Eigen3::Eigen)
target_compile_features(glassnav_header_only PRIVATE cxx_std_17)

# The same program through the INTERFACE targets, which must carry every include path and package that the
# headers need (nothing is linked from glassnav either: the targets have no library).
add_executable(glassnav_header_only_targets header_only.cpp)
target_link_libraries(glassnav_header_only_targets PRIVATE glassnav::core glassnav::min_snap
                                                             glassnav::contact_core)
