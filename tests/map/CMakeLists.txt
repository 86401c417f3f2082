# The glass surface map alone (glassnav::surface_map: no OctoMap, no NLopt) and the volumetric map (planning
# for the replanner over it).
glassnav_add_test(map
  SOURCES test_glass_surface_map.cpp test_surface_map_faults.cpp test_volumetric_insertion.cpp
          test_volumetric_map.cpp
  LINK glassnav::map glassnav::planning)
