// glassnav-plan's WAYPOINTS.json.
#include "fuzz_harness.hpp"
#include "glassnav/planning/waypoints_io.hpp"

GLASSNAV_FUZZ_TARGET({ glassnav::parseWaypointsRequest(input, "fuzz.json"); })
