# Every test_*.cpp in this folder belongs to test_map.
file(GLOB map_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
glassnav_add_test(map SOURCES ${map_tests} LINK glassnav::map)
