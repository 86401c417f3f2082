#include "boundary.hpp"

#include "glassnav/error.hpp"
#include "glassnav/geometry/polygon.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace glassnav::perception_detail {

void checkDepthImage(const cv::Mat& depth, const PinholeIntrinsics& intrinsics, const char* who) {
  if (depth.empty()) fail(who, ": depth image is empty");
  if (depth.type() != CV_16UC1 && depth.type() != CV_32FC1)
    fail(who, ": depth must be CV_16UC1 or CV_32FC1 (got OpenCV type ", depth.type(), ")");
  if (depth.cols != intrinsics.width || depth.rows != intrinsics.height)
    fail(who, ": depth image is ", depth.cols, "x", depth.rows, " but the camera is ", intrinsics.width, "x",
         intrinsics.height);
}

Ring maskRing(const cv::Mat& mask, const cv::Rect& box, int width, const DepthView& depth,
              const PinholeIntrinsics& intrinsics, const std::vector<const GlassInstance*>& exclude,
              int max_points) {
  Ring ring;
  const cv::Rect image(0, 0, mask.cols, mask.rows);
  const cv::Rect roi =
      cv::Rect(box.x - width, box.y - width, box.width + 2 * width, box.height + 2 * width) & image;
  if (roi.area() == 0) return ring;
  cv::Mat dilated;
  // A square kernel is separable (fast); the ring width is therefore a Chebyshev distance.
  cv::dilate(mask(roi), dilated,
             cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * width + 1, 2 * width + 1)));
  std::vector<const GlassInstance*> near;
  for (const auto* other : exclude)
    if ((other->box & roi).area() > 0) near.push_back(other);
  struct Pixel {
    int u, v;
    double z;
  };
  std::vector<Pixel> valid;
  valid.reserve(static_cast<size_t>(2 * width * (roi.width + roi.height)));
  for (int r = 0; r < roi.height; ++r) {
    const int v = roi.y + r;
    const std::uint8_t* d = dilated.ptr<std::uint8_t>(r);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(v) + roi.x;
    for (int c = 0; c < roi.width; ++c) {
      if (!d[c] || m[c]) continue;
      const int u = roi.x + c;
      bool excluded = false;
      for (const auto* other : near)
        if (other->box.contains(cv::Point(u, v)) && other->mask.at<std::uint8_t>(v, u)) excluded = true;
      if (excluded) continue;
      ++ring.ring_pixels;
      const double z = depth.at(u, v);
      if (z > 0) valid.push_back({u, v, z});
    }
  }
  ring.valid_pixels = static_cast<int>(valid.size());
  const size_t n = valid.size();
  const size_t keep = max_points > 0 ? std::min(n, static_cast<size_t>(max_points)) : n;
  ring.points.reserve(keep);
  for (size_t i = 0; i < keep; ++i) {
    // Even subsampling over the scan order keeps every side of the ring represented.
    const Pixel& p = valid[keep == n ? i : i * n / keep];
    ring.points.push_back(intrinsics.backProject(p.u, p.v, p.z));
  }
  return ring;
}

std::vector<Eigen::Vector2d> maskOutlineHull(const cv::Mat& mask, const cv::Rect& box) {
  std::vector<Eigen::Vector2d> corners;
  for (int v = box.y; v < box.y + box.height; ++v) {
    const std::uint8_t* row = mask.ptr<std::uint8_t>(v);
    int first = -1, last = -1;
    for (int u = box.x; u < box.x + box.width; ++u)
      if (row[u]) {
        first = u;
        break;
      }
    if (first < 0) continue;
    for (int u = box.x + box.width - 1; u >= first; --u)
      if (row[u]) {
        last = u;
        break;
      }
    corners.emplace_back(first - 0.5, v - 0.5);
    corners.emplace_back(first - 0.5, v + 0.5);
    corners.emplace_back(last + 0.5, v - 0.5);
    corners.emplace_back(last + 0.5, v + 0.5);
  }
  return convexHull(std::move(corners));
}

InteriorDepth interiorOnPlane(const cv::Mat& mask, const cv::Rect& box, const DepthView& depth,
                              const PinholeIntrinsics& intrinsics, const Plane& plane, double base,
                              double quadratic, int max_points) {
  // A pixel grid step that keeps about max_points samples of the box (the mask fills most of it).
  const double cells = static_cast<double>(box.area()) / std::max(max_points, 1);
  const int step = std::max(1, static_cast<int>(std::ceil(std::sqrt(cells))));
  InteriorDepth out;
  for (int v = box.y + step / 2; v < box.y + box.height; v += step)
    for (int u = box.x + step / 2; u < box.x + box.width; u += step) {
      if (!mask.at<std::uint8_t>(v, u)) continue;
      const double z = depth.at(u, v);
      if (z <= 0) continue;
      ++out.valid;
      const Eigen::Vector3d p = pixelRay(intrinsics, u, v) * z;
      if (std::abs(plane.signedDistance(p)) <= base + quadratic * z * z) ++out.on_plane;
    }
  return out;
}

double medianDepth(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return 0.0;
  std::vector<double> z;
  z.reserve(points.size());
  for (const auto& p : points) z.push_back(p.z());
  auto mid = z.begin() + static_cast<long>(z.size() / 2);
  std::nth_element(z.begin(), mid, z.end());
  return *mid;
}

PlaneFit fitRingPlane(const std::vector<Eigen::Vector3d>& points, RansacConfig ransac, double quadratic) {
  const double z = medianDepth(points);
  ransac.inlier_threshold += quadratic * z * z;
  return fitPlaneRansac(points, ransac);
}

}  // namespace glassnav::perception_detail
