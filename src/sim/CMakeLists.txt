# glassnav::sim — the synthetic RGB-D camera (camera_paths, raycast, rgbd_camera, rgbd_trace,
# scene_truth), and the closed-loop simulator with its baselines, scene generators and benchmark, which
# may use every part (no part may include sim/).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
glassnav_add_library(sim
  SOURCES camera_paths.cpp raycast.cpp rgbd_camera.cpp rgbd_trace.cpp rgbd_trace_bins.cpp scene_truth.cpp
          simulator.cpp simulator_config.cpp sim_loop.cpp contact_based.cpp flex_sensor_sim.cpp
          segmenter_noise.cpp random_scene.cpp scene_families.cpp scene_reachability.cpp
          goal_sampler.cpp
          benchmark.cpp benchmark_stats.cpp
  PARTS core io navigation
  PUBLIC opencv_core
  PRIVATE opencv_imgproc
  FIND "OpenCV REQUIRED COMPONENTS core imgproc")
