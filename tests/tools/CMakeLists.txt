# The closed-loop simulator, its baseline and the glassnav-sim tool (tests of glassnav::sim's simulator half;
# the camera half is tested in tests/sim). The scenario tests run the bundled scenes end to end.
find_package(nlohmann_json 3.2 REQUIRED)
glassnav_add_test(tools
  SOURCES test_scene_truth.cpp test_flex_sim.cpp test_contact_based.cpp test_scenarios.cpp test_sim_tool.cpp
  LINK glassnav::sim nlohmann_json::nlohmann_json)
if(TARGET glassnav-sim)
  # The end-to-end tests run the built tool.
  target_compile_definitions(test_tools PRIVATE GLASSNAV_SIM_TOOL="$<TARGET_FILE:glassnav-sim>")
  add_dependencies(test_tools glassnav-sim)
endif()

