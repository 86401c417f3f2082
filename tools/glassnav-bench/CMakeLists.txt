# Stages live in bench_<part>.cpp files next to main.cpp; each links what it times.
file(GLOB stage_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
glassnav_add_tool(glassnav-bench SOURCES main.cpp ${stage_sources}
                  LINK glassnav::polygon CLI11::CLI11 nlohmann_json::nlohmann_json)
# Each stage file keeps its helpers in its own unnamed namespace and registers stages by line number.
set_target_properties(glassnav-bench PROPERTIES UNITY_BUILD OFF)
foreach(part IN ITEMS core contact planning perception io map sim navigation)
  if(TARGET glassnav_${part})
    target_link_libraries(glassnav-bench PRIVATE glassnav::${part})
  endif()
endforeach()
# The YOLO stage's default model: the replica the perception tests generate (tests/perception).
target_compile_definitions(glassnav-bench PRIVATE
  GLASSNAV_BENCH_YOLO_MODEL="${PROJECT_BINARY_DIR}/tests/perception/replicas/yolov8n_seg_nc1_op17.onnx")
