# Perception tests: analytic views (synthetic_views.hpp), tiny YOLOv8-seg models generated at build time
# by scripts/make_tiny_yolo_seg.py, and, where the io/sim/map parts exist, sequences rendered from
# data/scenes/corridor.json.
find_package(nlohmann_json 3.2 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
set(perception_test_sources test_mask_segmenter.cpp test_glass_detector.cpp test_yolo_seg.cpp test_depth_cue.cpp
                            test_faults.cpp test_yolo_replica.cpp)
set(perception_test_links glassnav::perception glassnav::polygon opencv_imgproc opencv_imgcodecs
                          nlohmann_json::nlohmann_json)
# The fault-injection tests also run detections through the map where that part exists.
if(TARGET glassnav_map)
  list(APPEND perception_test_links glassnav::map)
endif()
# End-to-end accuracy on the rendered corridor needs the io, sim and map parts.
if(TARGET glassnav_io AND TARGET glassnav_sim AND TARGET glassnav_map)
  list(APPEND perception_test_sources test_corridor.cpp test_corridor_degraded.cpp test_replay_tool.cpp
                                       test_detector_scenes.cpp)
  list(APPEND perception_test_links glassnav::io glassnav::sim glassnav::map)
endif()
# Tests tagged [heavy] get the label perception_heavy instead of perception, so that the sanitized stage
# of scripts/test (labels ^perception$ ...) leaves them out; the Release suite runs them.
glassnav_add_test(perception SOURCES ${perception_test_sources} LINK ${perception_test_links} HEAVY_TAG heavy)
if(TARGET glassnav_map)
  target_compile_definitions(test_perception PRIVATE GLASSNAV_TEST_WITH_MAP=1)
endif()
if(TARGET glassnav-replay)
  # The replay test runs the built tool.
  target_compile_definitions(test_perception PRIVATE GLASSNAV_REPLAY_TOOL="$<TARGET_FILE:glassnav-replay>")
  add_dependencies(test_perception glassnav-replay)
endif()

# The tiny ONNX models need /usr/bin/python3 with onnx (Debian python3-onnx); without it the cv::dnn
# end-to-end tests are left out and the decode tests still run.
find_program(GLASSNAV_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(GLASSNAV_PYTHON3)
  execute_process(COMMAND ${GLASSNAV_PYTHON3} -c "import onnx, numpy" RESULT_VARIABLE onnx_missing
                  OUTPUT_QUIET ERROR_QUIET)
endif()
if(GLASSNAV_PYTHON3 AND NOT onnx_missing)
  set(script ${PROJECT_SOURCE_DIR}/scripts/make_tiny_yolo_seg.py)
  set(models)
  foreach(variant IN ITEMS ok transposed one-output)
    set(name tiny_yolov8_seg)
    if(NOT variant STREQUAL "ok")
      string(REPLACE "-" "_" suffix ${variant})
      set(name ${name}_${suffix})
    endif()
    set(out ${CMAKE_CURRENT_BINARY_DIR}/models/${name}.onnx)
    add_custom_command(OUTPUT ${out}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/models
      COMMAND ${GLASSNAV_PYTHON3} ${script} ${out} --imgsz 160 --variant ${variant}
      DEPENDS ${script} COMMENT "Generating tiny YOLOv8-seg model ${name}.onnx" VERBATIM)
    list(APPEND models ${out})
  endforeach()
  add_custom_target(perception_tiny_models DEPENDS ${models})
  add_dependencies(test_perception perception_tiny_models)
  target_compile_definitions(test_perception PRIVATE GLASSNAV_TINY_YOLO_DIR="${CMAKE_CURRENT_BINARY_DIR}/models")
else()
  message(STATUS "perception tests: /usr/bin/python3 with onnx not found; tiny YOLOv8-seg model tests skipped")
endif()

# YOLOv8n-seg replicas (scripts/make_yolov8_seg_replica.py): the Ultralytics export op for op at 640x640
# with seeded weights, at opsets 12, 17, 18 and 19, and its numpy forward pass's outputs (~25 s and ~26 MB per
# class count, generated at build time, never committed). GLASSNAV_YOLO_REPLICAS lists the class counts;
# scripts/test's sanitized build asks for 1 only. Two broken variants test the loader's errors, a third its
# rewrite of an uneven Split-18.
set(GLASSNAV_YOLO_REPLICAS "1;80" CACHE STRING "Class counts of the YOLOv8n-seg replicas for the perception tests")
if(GLASSNAV_PYTHON3 AND NOT onnx_missing AND GLASSNAV_YOLO_REPLICAS)
  set(script ${PROJECT_SOURCE_DIR}/scripts/make_yolov8_seg_replica.py)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/replicas)
  set(replicas)
  foreach(nc IN LISTS GLASSNAV_YOLO_REPLICAS)
    set(name yolov8n_seg_nc${nc})
    set(outs ${dir}/${name}_op12.onnx ${dir}/${name}_op17.onnx ${dir}/${name}_op18.onnx ${dir}/${name}_op19.onnx
             ${dir}/${name}.json)
    add_custom_command(OUTPUT ${outs}
      COMMAND ${GLASSNAV_PYTHON3} ${script} ${dir} ${name} --opsets 12,17,18,19 --nc ${nc}
      DEPENDS ${script} ${PROJECT_SOURCE_DIR}/scripts/yolo_replica_numpy.py
      COMMENT "Generating YOLOv8n-seg replica ${name} (opsets 12, 17, 18, 19) and its numpy outputs" VERBATIM)
    list(APPEND replicas ${outs})
  endforeach()
  foreach(variant IN ITEMS no-sigmoid computed-broadcast)
    string(REPLACE "-" "_" name yolov8n_seg_${variant})
    add_custom_command(OUTPUT ${dir}/${name}_op17.onnx
      COMMAND ${GLASSNAV_PYTHON3} ${script} ${dir} ${name} --opsets 17 --nc 1 --variant ${variant}
      DEPENDS ${script} ${PROJECT_SOURCE_DIR}/scripts/yolo_replica_numpy.py
      COMMENT "Generating broken YOLOv8n-seg replica ${name}" VERBATIM)
    list(APPEND replicas ${dir}/${name}_op17.onnx)
  endforeach()
  # An identity through Split-18's num_outputs into unequal parts, which OpenCV 4.6 refuses as written.
  add_custom_command(OUTPUT ${dir}/yolov8n_seg_uneven_split_op18.onnx
    COMMAND ${GLASSNAV_PYTHON3} ${script} ${dir} yolov8n_seg_uneven_split --opsets 18 --nc 1
            --variant uneven-split
    DEPENDS ${script} ${PROJECT_SOURCE_DIR}/scripts/yolo_replica_numpy.py
    COMMENT "Generating YOLOv8n-seg replica yolov8n_seg_uneven_split" VERBATIM)
  list(APPEND replicas ${dir}/yolov8n_seg_uneven_split_op18.onnx)
  add_custom_target(perception_yolo_replicas DEPENDS ${replicas})
  add_dependencies(test_perception perception_yolo_replicas)
  string(REPLACE ";" "," list "${GLASSNAV_YOLO_REPLICAS}")
  target_compile_definitions(test_perception PRIVATE GLASSNAV_YOLO_REPLICA_DIR="${dir}"
                                                     GLASSNAV_YOLO_REPLICAS="${list}")
endif()
