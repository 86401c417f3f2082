# Tests mirror include/glassnav/<module>/: one Catch2 executable per module, each test case registered.
find_package(Catch2 2.13 REQUIRED)
include(Catch)

# Catch2's runner is one large file compiled once per build folder: at -O1 and without the sanitizer and
# fuzzer instrumentation it builds in a fraction of the time (it is the framework, not code under test; the
# test sources and the library stay instrumented, and ASan intercepts the runner's allocations anyway).
add_library(glassnav_test_main OBJECT support/catch_main.cpp)
target_link_libraries(glassnav_test_main PUBLIC Catch2::Catch2)
target_compile_options(glassnav_test_main PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-O1 -g0>)

# glassnav_add_test(<module> SOURCES <files> LINK <libs> [HEAVY_TAG <tag>]) -> executable test_<module>;
# with HEAVY_TAG, test cases tagged [<tag>] are labelled <module>_heavy instead of <module>.
function(glassnav_add_test module)
  cmake_parse_arguments(A "" "HEAVY_TAG" "SOURCES;LINK" ${ARGN})
  add_executable(test_${module} ${A_SOURCES} $<TARGET_OBJECTS:glassnav_test_main>)
  target_link_libraries(test_${module} PRIVATE Catch2::Catch2 ${A_LINK})
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support)
  target_compile_definitions(test_${module} PRIVATE GLASSNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  glassnav_target_defaults(test_${module})
  glassnav_unity(test_${module})
  if(A_HEAVY_TAG)
    catch_discover_tests(test_${module} TEST_SPEC "~[${A_HEAVY_TAG}]" TEST_PREFIX "${module}: "
                         PROPERTIES LABELS ${module})
    catch_discover_tests(test_${module} TEST_SPEC "[${A_HEAVY_TAG}]" TEST_PREFIX "${module}: "
                         PROPERTIES LABELS ${module}_heavy)
  else()
    catch_discover_tests(test_${module} TEST_PREFIX "${module}: " PROPERTIES LABELS ${module})
  endif()
endfunction()

foreach(module IN ITEMS geometry contact planning perception io map sim navigation tools)
  add_subdirectory(${module})
endforeach()

if(GLASSNAV_FUZZ)
  add_subdirectory(fuzz)
endif()
