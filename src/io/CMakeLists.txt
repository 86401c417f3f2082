# glassnav::io — scene files, truth.json, TUM-layout RGB-D sequences (OpenCV image codecs, nlohmann_json).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json 3.2 REQUIRED)
# glassnav::frame — RgbdFrame (include/glassnav/io/rgbd_frame.hpp), header-only over OpenCV core: the
# type perception consumes and io reads and writes, so that perception needs no io.
glassnav_add_library(frame HEADER_ONLY
  PARTS core
  PUBLIC opencv_core
  FIND "OpenCV REQUIRED COMPONENTS core")

glassnav_add_library(io
  SOURCES json_util.cpp pane_geometry.cpp scene.cpp truth.cpp trajectory.cpp tum_files.cpp tum_reader.cpp
          tum_writer.cpp
  PARTS core frame
  PUBLIC opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json
  FIND "OpenCV REQUIRED COMPONENTS core imgproc imgcodecs" "nlohmann_json 3.2")
