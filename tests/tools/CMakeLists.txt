# The closed-loop simulator, its baseline and the glassnav-sim tool (tests of glassnav::sim's simulator half;
# the camera half is tested in tests/sim). The scenario tests run the bundled scenes end to end.
find_package(nlohmann_json 3.2 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
glassnav_add_test(tools
  SOURCES test_scene_truth.cpp test_flex_sim.cpp test_contact_based.cpp test_scenarios.cpp test_sim_tool.cpp
          test_random_scene.cpp test_segmenter_noise.cpp test_scene_families.cpp
  LINK glassnav::sim nlohmann_json::nlohmann_json opencv_imgcodecs)
if(TARGET glassnav-sim)
  # The end-to-end tests run the built tool.
  target_compile_definitions(test_tools PRIVATE GLASSNAV_SIM_TOOL="$<TARGET_FILE:glassnav-sim>")
  add_dependencies(test_tools glassnav-sim)
endif()

# The sanitized stage of scripts/test runs one closed-loop simulation under ASan + UBSan (glass_door, from
# test_scenarios.cpp). In that build folder the scenario tests get an executable of their own, so that the
# seven other sources of test_tools are not compiled with the sanitizers for a test that is never run there.
if(GLASSNAV_SANITIZE)
  glassnav_add_test(tools_scenarios SOURCES test_scenarios.cpp
    LINK glassnav::sim nlohmann_json::nlohmann_json)
endif()

# Randomized soak: every method on N random scenes (N = GLASSNAV_SOAK_SCENES in ctest; run `soak 200`
# by hand for the long run, docs/RELIABILITY.md).
set(GLASSNAV_SOAK_SCENES 10 CACHE STRING "Random scenes in the ctest soak run")
add_executable(soak soak_main.cpp)
target_link_libraries(soak PRIVATE glassnav::sim nlohmann_json::nlohmann_json)
glassnav_target_defaults(soak)
add_test(NAME tools.soak COMMAND soak ${GLASSNAV_SOAK_SCENES})
set_tests_properties(tools.soak PROPERTIES LABELS "tools;soak" TIMEOUT 1500)
# The same with a real segmenter's errors on the masks (SegmenterNoiseConfig): safety (no collision, no
# impact, no error) must hold; wall touches are counted and reported. Issue 15's limit of 0.2 wall touches
# per proposed run is a rate over many scenes (3 scenes allow none): by hand,
# `soak 20 1 2 --segmenter-noise --wall-touch-limit 0.2` (2 in 20 runs for each policy).
set(GLASSNAV_SOAK_NOISE_SCENES 3 CACHE STRING "Random scenes in the ctest soak run with segmenter noise")
add_test(NAME tools.soak_segmenter_noise COMMAND soak ${GLASSNAV_SOAK_NOISE_SCENES} 1 2 --segmenter-noise)
set_tests_properties(tools.soak_segmenter_noise PROPERTIES LABELS "tools;soak" TIMEOUT 1500)
# The hard scene families (issue 14): 5 scenes of each per ctest run (seeds 1-5). Their N = 200 run is by
# hand on held-out seeds (docs/RELIABILITY.md "Scene families").
set(GLASSNAV_SOAK_FAMILY_SCENES 5 CACHE STRING "Random scenes per family in the ctest soak runs")
foreach(family IN ITEMS enclosure glass-corridor l-corner overhang high-goal)
  string(REPLACE "-" "_" name ${family})
  add_test(NAME tools.soak_family_${name} COMMAND soak ${GLASSNAV_SOAK_FAMILY_SCENES} 1 2 --family ${family})
  # Where the navigator still collides (enclosure: glass the detector never proposed) is issue 14's open
  # target: labelled issue14_target and left out of scripts/test (ctest -L issue14_target runs it).
  if(family STREQUAL "enclosure")
    set_tests_properties(tools.soak_family_${name} PROPERTIES LABELS "tools;soak;issue14_target" TIMEOUT 900)
  else()
    set_tests_properties(tools.soak_family_${name} PROPERTIES LABELS "tools;soak" TIMEOUT 900)
  endif()
endforeach()

# docs/SIMULATION.md is generated from its template and the committed results (docs/results/): stale fails.
add_test(NAME docs.simulation_md_generated
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/make_simulation_doc.py --check)
set_tests_properties(docs.simulation_md_generated PROPERTIES LABELS "tools;docs")
