# glassnav::core — Eigen only, header-only (INTERFACE, nothing compiled): glassnav/error.hpp and, under
# include/glassnav/geometry/, planes, RANSAC, 2D polygons, the glass surface type, the collision checker,
# the camera model and the pose buffer (definitions in geometry/detail/*_impl.hpp), so that an autopilot
# stack can use them from include/ without linking any glassnav library.
glassnav_add_library(core HEADER_ONLY
  PUBLIC Eigen3::Eigen
  FIND "Eigen3 3.3 NO_MODULE")

# glassnav::polygon — Boolean polygon operations (eq:union) behind polygon_ops.hpp. CGAL stays inside
# this one translation unit.
if(GLASSNAV_POLYGON_BACKEND STREQUAL "CGAL")
  find_package(CGAL REQUIRED)
  glassnav_add_library(polygon SOURCES polygon_ops_common.cpp polygon_cgal.cpp PARTS core PRIVATE CGAL::CGAL FIND "CGAL")
elseif(GLASSNAV_POLYGON_BACKEND STREQUAL "Boost")
  find_package(Boost 1.71 REQUIRED)
  glassnav_add_library(polygon SOURCES polygon_ops_common.cpp polygon_boost.cpp PARTS core PRIVATE Boost::headers FIND "Boost 1.71")
else()
  message(FATAL_ERROR "GLASSNAV_POLYGON_BACKEND must be CGAL or Boost (got '${GLASSNAV_POLYGON_BACKEND}')")
endif()
target_compile_definitions(glassnav_polygon PRIVATE GLASSNAV_POLYGON_BACKEND_NAME="${GLASSNAV_POLYGON_BACKEND}")
# The backend file keeps its own macros (BOOST_GEOMETRY_NO_ROBUSTNESS) and sanitizer options: never merged.
set_target_properties(glassnav_polygon PROPERTIES UNITY_BUILD OFF)
if(GLASSNAV_SANITIZE AND GLASSNAV_POLYGON_BACKEND STREQUAL "CGAL")
  # CGAL's arrangement iterators static_cast a DCEL base face to the derived Arrangement::Face (which adds
  # no members); UBSan's vptr check reports that downcast inside CGAL's own headers. Only this one
  # translation unit includes CGAL, so only here is that check off (docs/RELIABILITY.md).
  set_source_files_properties(polygon_cgal.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
endif()
