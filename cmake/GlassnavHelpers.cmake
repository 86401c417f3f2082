# Target helpers shared by every part, tool, test and example of glassnav.
include_guard(GLOBAL)
include(CMakePackageConfigHelpers)

# Warnings and sanitizers are set here once, for every target of the project.
function(glassnav_target_defaults tgt)
  target_compile_options(${tgt} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
  if(GLASSNAV_SANITIZE)
    target_compile_options(${tgt} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${tgt} PRIVATE -fsanitize=address,undefined)
  endif()
  if(GLASSNAV_FUZZ)
    # Coverage feedback for libFuzzer in every target; only fuzz executables link the fuzzer main.
    target_compile_options(${tgt} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

# Most sources parse the same headers (Eigen, OpenCV core, glassnav's header-only parts: ~180k preprocessed
# lines, seconds per file): compiled four to a unit, a target builds in far less time. Sources must not
# clash in their unnamed namespaces (the build fails if they do). GLASSNAV_UNITY=OFF compiles file by file
# (an edit then rebuilds one file, not four).
function(glassnav_unity tgt)
  if(GLASSNAV_UNITY)
    set_target_properties(${tgt} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
  endif()
endfunction()

# glassnav_add_library(<part> SOURCES <files> [PARTS <other parts>] [PUBLIC <libs>] [PRIVATE <libs>]
#                      [FIND "<Pkg args>" ...])
# Creates the static library glassnav_<part> (HEADER_ONLY: an INTERFACE target, nothing compiled) with
# alias glassnav::<part>, exported on its own so that a consumer only needs the dependencies of the parts
# it links. FIND entries become find_dependency() calls in the installed package config; list every
# package whose targets appear in PUBLIC or PRIVATE.
function(glassnav_add_library part)
  cmake_parse_arguments(A "HEADER_ONLY" "" "SOURCES;PARTS;PUBLIC;PRIVATE;FIND" ${ARGN})
  set(tgt glassnav_${part})
  if(A_HEADER_ONLY)
    add_library(${tgt} INTERFACE)
    set(scope INTERFACE)
  else()
    add_library(${tgt} STATIC ${A_SOURCES})
    set_target_properties(${tgt} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    set(scope PUBLIC)
  endif()
  add_library(glassnav::${part} ALIAS ${tgt})
  set_target_properties(${tgt} PROPERTIES EXPORT_NAME ${part})
  target_compile_features(${tgt} ${scope} cxx_std_17)
  target_include_directories(${tgt} ${scope} $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  foreach(p IN LISTS A_PARTS)
    target_link_libraries(${tgt} ${scope} glassnav::${p})
  endforeach()
  if(A_HEADER_ONLY)
    target_link_libraries(${tgt} INTERFACE ${A_PUBLIC})
  else()
    target_link_libraries(${tgt} PUBLIC ${A_PUBLIC} PRIVATE ${A_PRIVATE})
    glassnav_target_defaults(${tgt})
    glassnav_unity(${tgt})
  endif()
  install(TARGETS ${tgt} EXPORT glassnav-${part}-targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT glassnav-${part}-targets NAMESPACE glassnav:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/glassnav)
  set_property(GLOBAL APPEND PROPERTY GLASSNAV_PARTS ${part})
  set_property(GLOBAL PROPERTY GLASSNAV_PART_${part}_PARTS "${A_PARTS}")
  set_property(GLOBAL PROPERTY GLASSNAV_PART_${part}_FIND "${A_FIND}")
endfunction()

# glassnav_add_tool(<name> SOURCES <files> LINK <libs>)
function(glassnav_add_tool name)
  cmake_parse_arguments(A "" "" "SOURCES;LINK" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_LINK})
  glassnav_target_defaults(${name})
  glassnav_unity(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# Writes glassnavConfig.cmake: find_package(glassnav [COMPONENTS part...]) loads the requested parts
# (default: all) with the parts and packages they depend on.
function(glassnav_install_package)
  get_property(parts GLOBAL PROPERTY GLASSNAV_PARTS)
  set(body "set(_glassnav_parts ${parts})\n")
  foreach(p IN LISTS parts)
    get_property(deps GLOBAL PROPERTY GLASSNAV_PART_${p}_PARTS)
    get_property(finds GLOBAL PROPERTY GLASSNAV_PART_${p}_FIND)
    string(APPEND body "set(_glassnav_deps_${p} ${deps})\n")
    string(APPEND body "macro(_glassnav_find_${p})\n")
    foreach(f IN LISTS finds)
      string(APPEND body "  find_dependency(${f})\n")
    endforeach()
    string(APPEND body "endmacro()\n")
  endforeach()
  set(GLASSNAV_CONFIG_BODY "${body}")
  configure_file(${PROJECT_SOURCE_DIR}/cmake/glassnavConfig.cmake.in
                 ${PROJECT_BINARY_DIR}/glassnavConfig.cmake @ONLY)
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/glassnavConfigVersion.cmake
                                   VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/glassnavConfig.cmake ${PROJECT_BINARY_DIR}/glassnavConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/glassnav)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/glassnav DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
