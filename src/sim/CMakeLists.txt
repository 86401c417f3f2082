# glassnav::sim — the synthetic RGB-D camera, and the closed-loop simulator with its baselines, which
# may use every part (no part may include sim/). Sources are globbed so both halves can grow.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
file(GLOB sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(sim_parts core io)
if(EXISTS ${PROJECT_SOURCE_DIR}/src/navigation/CMakeLists.txt)
  list(APPEND sim_parts navigation)
endif()
glassnav_add_library(sim
  SOURCES ${sim_sources}
  PARTS ${sim_parts}
  PUBLIC opencv_core
  PRIVATE opencv_imgproc
  FIND "OpenCV REQUIRED COMPONENTS core imgproc")
