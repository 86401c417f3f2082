#pragma once
/// @file
/// CollisionChecker, AxisAlignedBox and BoxWorld live in the core part now
/// (glassnav/geometry/collision_checker.hpp), so that the volumetric map needs no planner; this header
/// keeps the old include path working.
#include "glassnav/geometry/collision_checker.hpp"
