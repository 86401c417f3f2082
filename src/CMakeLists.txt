# Parts in dependency order (nothing points upward): a folder that exists adds its targets.
foreach(part IN ITEMS geometry contact planning io perception map navigation sim)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
