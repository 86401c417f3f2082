# Perception tests: analytic views (synthetic_views.hpp), tiny YOLOv8-seg models generated at build time
# by scripts/make_tiny_yolo_seg.py, and, where the io/sim/map parts exist, sequences rendered from
# data/scenes/corridor.json.
set(perception_test_sources test_mask_segmenter.cpp test_glass_detector.cpp test_yolo_seg.cpp test_depth_cue.cpp
                            test_faults.cpp)
set(perception_test_links glassnav::perception glassnav::polygon opencv_imgproc)
# The fault-injection tests also run detections through the map where that part exists.
if(TARGET glassnav_map)
  list(APPEND perception_test_links glassnav::map)
endif()
# End-to-end accuracy on the rendered corridor needs the io, sim and map parts.
if(TARGET glassnav_io AND TARGET glassnav_sim AND TARGET glassnav_map)
  find_package(nlohmann_json 3.2 REQUIRED)
  list(APPEND perception_test_sources test_corridor.cpp test_replay_tool.cpp)
  list(APPEND perception_test_links glassnav::io glassnav::sim glassnav::map nlohmann_json::nlohmann_json)
endif()
glassnav_add_test(perception SOURCES ${perception_test_sources} LINK ${perception_test_links})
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
