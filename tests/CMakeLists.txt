# Tests mirror include/glassnav/<module>/: one Catch2 executable per module, each test case registered.
find_package(Catch2 2.13 REQUIRED)
include(Catch)

add_library(glassnav_test_main OBJECT support/catch_main.cpp)
target_link_libraries(glassnav_test_main PUBLIC Catch2::Catch2)
glassnav_target_defaults(glassnav_test_main)

# glassnav_add_test(<module> SOURCES <files> LINK <libs> [HEAVY_TAG <tag>]) -> executable test_<module>;
# with HEAVY_TAG, test cases tagged [<tag>] are labelled <module>_heavy instead of <module>.
function(glassnav_add_test module)
  cmake_parse_arguments(A "" "HEAVY_TAG" "SOURCES;LINK" ${ARGN})
  add_executable(test_${module} ${A_SOURCES} $<TARGET_OBJECTS:glassnav_test_main>)
  target_link_libraries(test_${module} PRIVATE Catch2::Catch2 ${A_LINK})
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support)
  target_compile_definitions(test_${module} PRIVATE GLASSNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  glassnav_target_defaults(test_${module})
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
