cmake_minimum_required(VERSION 3.16)
project(glassnav VERSION 0.1.0 DESCRIPTION "Active contact engagement for aerial navigation among glass" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GLASSNAV_BUILD_TESTS "Build the Catch2 test suite" ON)
option(GLASSNAV_BUILD_TOOLS "Build the command-line tools" ON)
option(GLASSNAV_BUILD_EXAMPLES "Build the integration examples" ON)
option(GLASSNAV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GLASSNAV_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang; implies coverage instrumentation)" OFF)
option(GLASSNAV_UNITY "Compile each library, tool and test four sources to a unit (faster full builds; OFF for quicker rebuilds of one edited file)" ON)
set(GLASSNAV_POLYGON_BACKEND "CGAL" CACHE STRING "Polygon Boolean backend: CGAL (GPL-3) or Boost (BSL-1.0)")
set_property(CACHE GLASSNAV_POLYGON_BACKEND PROPERTY STRINGS CGAL Boost)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(GlassnavHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
if(GLASSNAV_BUILD_TESTS)
  enable_testing()
endif()

# Parts in dependency order; each folder that exists adds its own target(s).
add_subdirectory(src)

if(GLASSNAV_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(GLASSNAV_BUILD_EXAMPLES AND EXISTS ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(examples)
endif()
if(GLASSNAV_BUILD_TESTS)
  add_subdirectory(tests)
endif()

glassnav_install_package()
