# Parts in dependency order (nothing points upward).
foreach(part IN ITEMS geometry contact planning io perception map navigation sim)
  add_subdirectory(${part})
endforeach()
