// Example 1: the geometric core of alg:window_detection on a bundled point set.
// Each partial view's boundary points → FitPlaneRANSAC → ProjectToPlane → ConvexHull → area centroid;
// then the views are fused with the union of eq:union, as GlassSurfaceMap does across frames.
//
//   01_fit_glass_boundary data/points/window_views.xyz
#include <glassnav/error.hpp>
#include <glassnav/geometry/polygon_ops.hpp>
#include <glassnav/geometry/ransac.hpp>

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

using namespace glassnav;

// "view x y z" lines; '#' starts a comment. Bad lines are invalid input named by file and line.
std::map<int, std::vector<Eigen::Vector3d>> readViews(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path, ": cannot open");
  std::map<int, std::vector<Eigen::Vector3d>> views;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    int view;
    Eigen::Vector3d p;
    if (!(ls >> view >> p.x() >> p.y() >> p.z()) || !p.allFinite())
      fail(path, ":", n, ": expected 'view x y z', got '", line, "'");
    views[view].push_back(p);
  }
  return views;
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s POINTS.xyz\n", argv[0]);
    return 2;
  }
  try {
    const auto views = readViews(argv[1]);
    PlaneFrame frame;  // the first view's plane frame holds the fused polygon
    Polygon2 fused;
    for (const auto& [view, points] : views) {
      RansacConfig ransac;
      ransac.inlier_threshold = 0.03;
      const PlaneFit fit = fitPlaneRansac(points, ransac);
      if (!fit.ok()) {
        std::printf("view %d: plane fit failed (%s)\n", view, toString(fit.status));
        continue;
      }
      std::vector<Eigen::Vector3d> inliers;
      for (int i : fit.inliers) inliers.push_back(points[i]);
      if (fused.empty()) frame = PlaneFrame::fromPlane(fit.plane, inliers.front());
      const PlaneFrame own = PlaneFrame::fromPlane(fit.plane, inliers.front());
      const Polygon2 hull = convexHull(own.to2d(inliers));
      const Eigen::Vector3d c = own.to3d(areaCentroid(hull));
      std::printf("view %d: %zu points, %zu inliers (%.0f%%), rms %.1f mm, normal (%.3f %.3f %.3f)\n", view,
                  points.size(), fit.inliers.size(), 100 * fit.inlier_ratio, 1000 * fit.rms,
                  fit.plane.normal.x(), fit.plane.normal.y(), fit.plane.normal.z());
      std::printf("         hull %zu vertices, area %.3f m^2, centroid (%.3f %.3f %.3f)\n", hull.size(),
                  area(hull), c.x(), c.y(), c.z());
      // Re-express this view's polygon in the fused frame, then unite (eq:union).
      fused = polygonUnion(fused, frame.to2d(own.to3d(hull)));
    }
    const Eigen::Vector3d c = frame.to3d(areaCentroid(fused));
    std::printf("fused: %zu vertices, area %.3f m^2, centroid (%.3f %.3f %.3f)  [%s backend]\n", fused.size(),
                area(fused), c.x(), c.y(), c.z(), polygonBackend());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
