find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
glassnav_add_test(io
  SOURCES test_scene.cpp test_trajectory.cpp test_tum_sequence.cpp test_tum_errors.cpp test_parse_strings.cpp
  LINK glassnav::io opencv_core opencv_imgcodecs)
