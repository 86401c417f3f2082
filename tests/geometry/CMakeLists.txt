glassnav_add_test(geometry
  SOURCES test_plane.cpp test_ransac.cpp test_polygon.cpp test_polygon_ops.cpp test_glass_surface.cpp
          test_pose_buffer.cpp
          test_degenerate.cpp
  LINK glassnav::polygon)
