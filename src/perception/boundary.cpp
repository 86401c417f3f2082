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

namespace {

// A pixel within `width` of an image side with the mask beside it toward the image's inside, along the
// normal to that side, and depth continuing smoothly from it into the mask (|Δz| < jump + jump_rel·z):
// the strip between a mask and the border that shows what the mask shows. A frame bar there is nearer
// than the glass beside it and stays; invalid depth decides nothing.
bool stripBesideMask(const cv::Mat& mask, const DepthView& depth, int u, int v, int width, double jump,
                     double jump_rel) {
  auto in = [&](int x, int y) { return mask.at<std::uint8_t>(y, x) != 0; };
  auto continuous = [&](int x, int y) {
    const double a = depth.at(u, v), b = depth.at(x, y);
    return a > 0 && b > 0 && std::abs(a - b) < jump + jump_rel * std::min(a, b);
  };
  for (int k = 1; k <= width; ++k) {
    if (v < width && v + k < mask.rows && in(u, v + k)) return continuous(u, v + k);
    if (v >= mask.rows - width && v - k >= 0 && in(u, v - k)) return continuous(u, v - k);
    if (u < width && u + k < mask.cols && in(u + k, v)) return continuous(u + k, v);
    if (u >= mask.cols - width && u - k >= 0 && in(u - k, v)) return continuous(u - k, v);
  }
  return false;
}

}  // namespace

Ring maskRing(const cv::Mat& mask, const cv::Rect& box, int width, const DepthView& depth,
              const PinholeIntrinsics& intrinsics, const std::vector<const GlassInstance*>& exclude,
              int max_points, double strip_jump, double strip_jump_rel) {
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
      if (stripBesideMask(mask, depth, u, v, width, strip_jump, strip_jump_rel)) continue;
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
      const double d = plane.signedDistance(p), threshold = base + quadratic * z * z;
      if (std::abs(d) <= threshold)
        ++out.on_plane;
      else if (d > threshold)
        ++out.in_front;
    }
  return out;
}

int trimSolidRim(const cv::Mat& mask, const cv::Rect& box, const DepthView& depth,
                 const PinholeIntrinsics& intrinsics, const Plane& plane, double behind, double base,
                 double quadratic, int max_width, cv::Mat& out) {
  if (max_width <= 0 || box.area() == 0) return 0;
  // Per box pixel: 0 not yet looked at, 1 solid mask pixel, 2 anything else, 3 peeled.
  cv::Mat state(box.size(), CV_8UC1, cv::Scalar(0));
  auto inMask = [&](int u, int v) {
    return u >= 0 && v >= 0 && u < mask.cols && v < mask.rows && mask.at<std::uint8_t>(v, u) != 0;
  };
  auto solid = [&](int r, int c) {
    std::uint8_t& s = state.at<std::uint8_t>(r, c);
    if (s == 0) {
      const int u = box.x + c, v = box.y + r;
      const double z = inMask(u, v) ? depth.at(u, v) : 0.0;
      s = 2;
      if (z > 0) {
        const double d = plane.signedDistance(pixelRay(intrinsics, u, v) * z);
        if (d >= -behind && d <= base + quadratic * z * z) s = 1;
      }
    }
    return s == 1;
  };
  struct Item {
    int r, c, d;
  };
  std::vector<Item> queue;
  for (int r = 0; r < box.height; ++r)
    for (int c = 0; c < box.width; ++c) {
      const int u = box.x + c, v = box.y + r;
      if (!inMask(u, v)) continue;
      bool rim = false;
      for (int dv = -1; dv <= 1 && !rim; ++dv)
        for (int du = -1; du <= 1 && !rim; ++du) rim = !inMask(u + du, v + dv);
      if (rim && solid(r, c)) {
        state.at<std::uint8_t>(r, c) = 3;
        queue.push_back({r, c, 1});
      }
    }
  // Breadth first, so each pixel is peeled at its smallest depth into the mask.
  for (size_t head = 0; head < queue.size(); ++head) {
    const Item it = queue[head];
    if (it.d >= max_width) continue;
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        const int r = it.r + dr, c = it.c + dc;
        if (r < 0 || c < 0 || r >= box.height || c >= box.width) continue;
        if (!solid(r, c)) continue;
        state.at<std::uint8_t>(r, c) = 3;
        queue.push_back({r, c, it.d + 1});
      }
  }
  if (queue.empty()) return 0;
  out = mask.clone();
  for (const Item& it : queue) out.at<std::uint8_t>(box.y + it.r, box.x + it.c) = 0;
  // Depth noise leaves rim pixels just off the plane unpeeled, single pixels and one-pixel chains
  // that would still span the outline's hull: a 3×3 opening removes them and keeps the glass, which is
  // wider (a mask it would empty stays as peeled).
  const cv::Rect roi = cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) &
                       cv::Rect(0, 0, mask.cols, mask.rows);
  cv::Mat opened;
  cv::morphologyEx(out(roi), opened, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  if (cv::countNonZero(opened) > 0) opened.copyTo(out(roi));
  return cv::countNonZero(mask(box)) - cv::countNonZero(out(box));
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

double ringThreshold(const std::vector<Eigen::Vector3d>& points, double base, double quadratic) {
  const double z = medianDepth(points);
  return base + quadratic * z * z;
}

PlaneFit fitRingPlane(const std::vector<Eigen::Vector3d>& points, RansacConfig ransac, double quadratic) {
  ransac.inlier_threshold = ringThreshold(points, ransac.inlier_threshold, quadratic);
  return fitPlaneRansac(points, ransac);
}

SideShares sideShares(const std::vector<Eigen::Vector3d>& points, const Plane& plane, double threshold) {
  SideShares out;
  if (points.empty()) return out;
  const double side = plane.offset >= 0 ? 1.0 : -1.0;  // the camera (origin) is at distance `offset`
  int front = 0, behind = 0;
  for (const auto& p : points) {
    const double d = side * plane.signedDistance(p);
    front += d > threshold;
    behind += d < -threshold;
  }
  out.front = static_cast<double>(front) / static_cast<double>(points.size());
  out.behind = static_cast<double>(behind) / static_cast<double>(points.size());
  return out;
}

}  // namespace glassnav::perception_detail
