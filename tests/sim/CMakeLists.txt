find_package(OpenCV REQUIRED COMPONENTS core imgproc)
glassnav_add_test(sim
  SOURCES test_rgbd_camera.cpp test_raycast.cpp test_goal_sampler.cpp test_benchmark_stats.cpp
  LINK glassnav::sim glassnav::io opencv_core opencv_imgproc)
target_sources(test_sim PRIVATE test_render_tool.cpp)
if(TARGET glassnav-render)
  # The end-to-end test runs the built tool.
  target_compile_definitions(test_sim PRIVATE GLASSNAV_RENDER_TOOL="$<TARGET_FILE:glassnav-render>")
  add_dependencies(test_sim glassnav-render)
endif()
