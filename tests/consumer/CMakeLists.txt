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

# A header-only part used from include/ alone: no glassnav library linked, only Eigen.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
get_target_property(glassnav_include glassnav::core INTERFACE_INCLUDE_DIRECTORIES)
add_executable(glassnav_header_only header_only.cpp)
target_include_directories(glassnav_header_only PRIVATE ${glassnav_include})
target_link_libraries(glassnav_header_only PRIVATE Eigen3::Eigen)
target_compile_features(glassnav_header_only PRIVATE cxx_std_17)
