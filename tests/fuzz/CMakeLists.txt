# libFuzzer targets for every parser of outside input (clang only). Each is also a ctest test that
# fuzzes for GLASSNAV_FUZZ_SECONDS from its committed seed corpus (corpus/<name>/); new inputs go to the
# build tree. Only glassnav::Error may escape a parser (fuzz_harness.hpp).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "GLASSNAV_FUZZ needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
endif()
set(GLASSNAV_FUZZ_SECONDS 20 CACHE STRING "Fuzzing time per target in ctest [s]")

function(glassnav_add_fuzzer name)
  cmake_parse_arguments(A "" "" "LINK" ${ARGN})
  set(tgt fuzz_${name})
  add_executable(${tgt} fuzz_${name}.cpp)
  target_link_libraries(${tgt} PRIVATE ${A_LINK})
  glassnav_target_defaults(${tgt})
  target_compile_options(${tgt} PRIVATE -fsanitize=fuzzer)
  target_link_options(${tgt} PRIVATE -fsanitize=fuzzer)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${work})
  add_test(NAME fuzz.${name}
           COMMAND ${tgt} -max_total_time=${GLASSNAV_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                   -print_final_stats=1 ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

glassnav_add_fuzzer(line_protocol LINK glassnav::contact)
glassnav_add_fuzzer(waypoints_json LINK glassnav::planning)
if(TARGET glassnav_io)
  glassnav_add_fuzzer(scene_json LINK glassnav::io)
  glassnav_add_fuzzer(tum_lists LINK glassnav::io)
  glassnav_add_fuzzer(mask_confidence LINK glassnav::io)
  glassnav_add_fuzzer(camera_json LINK glassnav::io)
endif()
