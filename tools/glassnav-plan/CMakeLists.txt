# glassnav-plan: minimum-snap trajectory through waypoints, optionally searched and made collision-free
# in an OctoMap .bt map.
glassnav_add_tool(glassnav-plan SOURCES main.cpp LINK glassnav::planning glassnav::map CLI11::CLI11)
