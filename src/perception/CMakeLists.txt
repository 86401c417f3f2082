# glassnav::perception — glass segmentation (precomputed masks, YOLOv8-seg through OpenCV DNN, depth cues)
# and the per-frame GlassDetector (paper subsec:glass_detection). Never includes map/ or planning/; uses
# io/rgbd_frame.hpp (header only) as its frame type. The ONNX library (Debian libonnx-dev, with protobuf)
# rewrites YOLOv8-seg exports for OpenCV 4.5–4.6 and stays private (onnx_rewrite.cpp).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc dnn)
# ONNX's package config does not look for protobuf, whose target its onnx_proto links.
find_package(Protobuf REQUIRED)
find_package(ONNX REQUIRED)
glassnav_add_library(perception
  SOURCES mask_segmenter.cpp boundary.cpp glass_detector.cpp yolo_decode.cpp yolo_seg_segmenter.cpp
          onnx_rewrite.cpp depth_pieces.cpp depth_cue_segmenter.cpp
  PARTS core frame
  PUBLIC opencv_core
  PRIVATE opencv_imgproc opencv_dnn onnx onnx_proto
  FIND "OpenCV REQUIRED COMPONENTS core imgproc dnn" "Protobuf REQUIRED" "ONNX REQUIRED")
