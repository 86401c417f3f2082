find_package(OpenCV REQUIRED COMPONENTS core imgproc)
glassnav_add_test(sim
  SOURCES test_rgbd_camera.cpp test_raycast.cpp
  LINK glassnav::sim glassnav::io opencv_core opencv_imgproc)
