# A tiny downstream project: builds against an installed glassnav through find_package.
cmake_minimum_required(VERSION 3.16)
project(glassnav_consumer LANGUAGES CXX)
# Only the parts this consumer uses are loaded, with only their dependencies.
find_package(glassnav 0.1 REQUIRED COMPONENTS core polygon)
add_executable(glassnav_consumer main.cpp)
target_link_libraries(glassnav_consumer PRIVATE glassnav::polygon)
if(TARGET glassnav::perception)
  message(FATAL_ERROR "COMPONENTS core polygon must not load glassnav::perception")
endif()
