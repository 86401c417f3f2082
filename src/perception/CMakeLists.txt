# glassnav::perception — glass segmentation (precomputed masks, YOLOv8-seg through OpenCV DNN, depth cues)
# and the per-frame GlassDetector (paper subsec:glass_detection). Never includes map/ or planning/; uses
# io/rgbd_frame.hpp (header only) as its frame type.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc dnn)
glassnav_add_library(perception
  SOURCES mask_segmenter.cpp boundary.cpp glass_detector.cpp yolo_decode.cpp yolo_seg_segmenter.cpp
          depth_pieces.cpp depth_cue_segmenter.cpp
  PARTS core
  PUBLIC opencv_core
  PRIVATE opencv_imgproc opencv_dnn
  FIND "OpenCV REQUIRED COMPONENTS core imgproc dnn")
