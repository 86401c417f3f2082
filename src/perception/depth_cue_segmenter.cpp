// DepthCueSegmenter: regions enclosed by a planar frame of nearer, valid depth.
#include "glassnav/perception/depth_cue_segmenter.hpp"

#include "boundary.hpp"
#include "depth_pieces.hpp"
#include "glassnav/error.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

namespace glassnav {

using namespace perception_detail;

void DepthCueConfig::validate() const {
  require(std::isfinite(min_depth) && min_depth >= 0, "DepthCueConfig.min_depth", min_depth,
          "must be >= 0 m");
  require(std::isfinite(max_depth) && max_depth > min_depth, "DepthCueConfig.max_depth", max_depth,
          "must be > min_depth m");
  require(std::isfinite(range_margin) && range_margin >= 0 && range_margin < max_depth,
          "DepthCueConfig.range_margin", range_margin, "must be in [0, max_depth) m");
  require(std::isfinite(jump_threshold) && jump_threshold > 0, "DepthCueConfig.jump_threshold",
          jump_threshold, "must be > 0 m");
  require(std::isfinite(jump_threshold_rel) && jump_threshold_rel >= 0, "DepthCueConfig.jump_threshold_rel",
          jump_threshold_rel, "must be >= 0");
  require(min_region_pixels >= 1, "DepthCueConfig.min_region_pixels", min_region_pixels, "must be >= 1 px");
  require(min_enclosure > 0 && min_enclosure <= 1, "DepthCueConfig.min_enclosure", min_enclosure,
          "must be in (0, 1]");
  require(min_frame_evidence > 0 && min_frame_evidence <= 1, "DepthCueConfig.min_frame_evidence",
          min_frame_evidence, "must be in (0, 1]");
  require(ring_width >= 1 && ring_width <= 64, "DepthCueConfig.ring_width", ring_width,
          "must be in [1, 64] px");
  require(min_ring_valid > 0 && min_ring_valid <= 1, "DepthCueConfig.min_ring_valid", min_ring_valid,
          "must be in (0, 1]");
  require(min_inlier_ratio > 0 && min_inlier_ratio <= 1, "DepthCueConfig.min_inlier_ratio", min_inlier_ratio,
          "must be in (0, 1]");
  ransac.validate();
  require(std::isfinite(inlier_threshold_quadratic) && inlier_threshold_quadratic >= 0,
          "DepthCueConfig.inlier_threshold_quadratic", inlier_threshold_quadratic, "must be >= 0 1/m");
  require(std::isfinite(behind_margin) && behind_margin >= 0, "DepthCueConfig.behind_margin", behind_margin,
          "must be >= 0 m");
  require(min_behind_share > 0 && min_behind_share <= 1, "DepthCueConfig.min_behind_share", min_behind_share,
          "must be in (0, 1]");
}

DepthCueSegmenter::DepthCueSegmenter(PinholeIntrinsics intrinsics, DepthCueConfig config)
    : intrinsics_(intrinsics), config_(std::move(config)) {
  intrinsics_.validate();
  config_.validate();
}

namespace {

struct UnionFindSmall {
  std::vector<int> parent;
  explicit UnionFindSmall(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[static_cast<size_t>(x)] != x)
      x = parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
    return x;
  }
};

// Share of the region's pixels behind the ring plane (camera frame, normal toward the camera).
double behindShare(const cv::Mat& mask, const cv::Rect& box, const cv::Mat& depth, const Plane& plane,
                   const PinholeIntrinsics& k, double margin) {
  long total = 0, behind = 0;
  // A stride keeps large regions cheap; the share is a ratio.
  const int stride = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(box.area()) / 4000.0)));
  for (int v = box.y; v < box.y + box.height; v += stride) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(v);
    const float* z = depth.ptr<float>(v);
    for (int u = box.x; u < box.x + box.width; u += stride) {
      if (!m[u]) continue;
      ++total;
      if (z[u] <= 0) {
        ++behind;
        continue;
      }
      const double denom = plane.normal.dot(pixelRay(k, u, v));
      if (!(denom < 0)) continue;  // the ray never meets the plane in front of the camera
      const double z_plane = -plane.offset / denom;
      if (z[u] > z_plane + margin) ++behind;
    }
  }
  return total > 0 ? static_cast<double>(behind) / static_cast<double>(total) : 0.0;
}

// Depth in metres as float, with out-of-range and non-finite depth invalid (0).
cv::Mat metricDepth(const RgbdFrame& frame, const DepthCueConfig& c) {
  cv::Mat z;
  if (frame.depth.type() == CV_16UC1)
    frame.depth.convertTo(z, CV_32F, 1.0 / frame.depth_scale);
  else
    z = frame.depth.clone();
  cv::Mat bad = (z < c.min_depth) | (z > c.max_depth) | (z != z);
  z.setTo(0, bad);
  return z;
}

// Per piece: whether enough of its boundary is nearer than it (a frame around it).
std::vector<char> enclosedPieces(const DepthPieces& pieces, const DepthCueConfig& c) {
  const size_t n = pieces.pieces.size();
  std::vector<char> enclosed(n, 0);
  for (size_t i = 0; i < n; ++i) {
    const DepthPiece& p = pieces.pieces[i];
    enclosed[i] = p.boundary > 0 && p.nearer >= c.min_enclosure * p.boundary;
  }
  // Invalid depth seen through glass (sky, out of range) also borders the far background behind the same
  // glass, which is not nearer: judged without its enclosed neighbours, it is enclosed by the frame.
  std::vector<long> open_boundary(n, 0), open_nearer(n, 0);
  for (const auto& l : pieces.links) {
    if (!enclosed[static_cast<size_t>(l.b)]) open_boundary[static_cast<size_t>(l.a)] += l.boundary_a;
    if (!enclosed[static_cast<size_t>(l.b)]) open_nearer[static_cast<size_t>(l.a)] += l.nearer_a;
    if (!enclosed[static_cast<size_t>(l.a)]) open_boundary[static_cast<size_t>(l.b)] += l.boundary_b;
    if (!enclosed[static_cast<size_t>(l.a)]) open_nearer[static_cast<size_t>(l.b)] += l.nearer_b;
  }
  std::vector<char> joined = enclosed;
  for (size_t i = 0; i < n; ++i) {
    const DepthPiece& p = pieces.pieces[i];
    if (enclosed[i] || !p.invalid || open_boundary[i] == 0) continue;
    joined[i] = open_nearer[i] >= c.min_enclosure * open_boundary[i] &&
                open_nearer[i] >= c.min_frame_evidence * p.boundary;
  }
  return joined;
}

struct Region {
  int pixels = 0;
  long boundary = 0, nearer = 0;
  cv::Rect box;
};

// Linked enclosed pieces form one region; region_of maps each piece to its region (-1 none).
std::vector<Region> groupRegions(const DepthPieces& pieces, const std::vector<char>& enclosed,
                                 std::vector<int>& region_of) {
  const size_t n = pieces.pieces.size();
  UnionFindSmall groups(n);
  for (const auto& l : pieces.links)
    if (enclosed[static_cast<size_t>(l.a)] && enclosed[static_cast<size_t>(l.b)]) {
      const int ra = groups.find(l.a), rb = groups.find(l.b);
      if (ra != rb) groups.parent[static_cast<size_t>(std::max(ra, rb))] = std::min(ra, rb);
    }
  region_of.assign(n, -1);
  std::vector<Region> regions;
  for (size_t i = 0; i < n; ++i) {
    if (!enclosed[i]) continue;
    const int root = groups.find(static_cast<int>(i));
    int& r = region_of[static_cast<size_t>(root)];
    if (r < 0) {
      r = static_cast<int>(regions.size());
      regions.push_back({0, 0, 0, pieces.pieces[i].box});
    }
    region_of[i] = r;
    Region& reg = regions[static_cast<size_t>(r)];
    reg.pixels += pieces.pieces[i].pixels;
    reg.boundary += pieces.pieces[i].boundary;
    reg.nearer += pieces.pieces[i].nearer;
    reg.box |= pieces.pieces[i].box;
  }
  return regions;
}

// Region r's mask (holes filled) and bounding box into inst.
void regionMask(const Region& reg, int r, const DepthPieces& pieces, const std::vector<int>& region_of,
                cv::Size size, GlassInstance& inst) {
  inst.mask = cv::Mat::zeros(size, CV_8UC1);
  for (int v = reg.box.y; v < reg.box.y + reg.box.height; ++v) {
    const int* lab = pieces.labels.ptr<int>(v);
    std::uint8_t* m = inst.mask.ptr<std::uint8_t>(v);
    for (int u = reg.box.x; u < reg.box.x + reg.box.width; ++u)
      if (region_of[static_cast<size_t>(lab[u])] == r) m[u] = 255;
  }
  // Fill holes: whatever the region surrounds is behind the same glass.
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(inst.mask(reg.box).clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE,
                   reg.box.tl());
  cv::drawContours(inst.mask, contours, -1, cv::Scalar(255), cv::FILLED);
  inst.box = cv::boundingRect(inst.mask(reg.box)) + reg.box.tl();
}

// The candidate's confidence where its ring is a valid plane with enough of the region behind it;
// nullopt where it is rejected.
std::optional<double> candidateConfidence(const GlassInstance& inst, const Region& reg, const cv::Mat& z,
                                          const DepthView& view, const PinholeIntrinsics& k,
                                          const DepthCueConfig& c) {
  const Ring ring =
      maskRing(inst.mask, inst.box, c.ring_width, view, k, {}, 3000, c.jump_threshold, c.jump_threshold_rel);
  const double valid_share =
      ring.ring_pixels > 0 ? static_cast<double>(ring.valid_pixels) / ring.ring_pixels : 0.0;
  if (valid_share < c.min_ring_valid || ring.points.size() < 3) return std::nullopt;
  const PlaneFit fit = fitRingPlane(ring.points, c.ransac, c.inlier_threshold_quadratic);
  if (!fit.ok() || fit.inlier_ratio < c.min_inlier_ratio) return std::nullopt;
  Plane plane = fit.plane;
  if (plane.offset < 0) plane = plane.flipped();
  const double behind = behindShare(inst.mask, inst.box, z, plane, k, c.behind_margin);
  if (behind < c.min_behind_share) return std::nullopt;
  const double enclosure =
      reg.boundary > 0 ? static_cast<double>(reg.nearer) / static_cast<double>(reg.boundary) : 0;
  return (enclosure + fit.inlier_ratio + behind) / 3.0;
}

}  // namespace

std::vector<GlassInstance> DepthCueSegmenter::segment(const RgbdFrame& frame) {
  checkDepthImage(frame.depth, intrinsics_, "DepthCueSegmenter");
  if (frame.depth.type() == CV_16UC1 && !(std::isfinite(frame.depth_scale) && frame.depth_scale > 0))
    fail("DepthCueSegmenter: frame depth_scale must be > 0 (got ", frame.depth_scale, ")");
  ++stats_.frames;
  const cv::Mat z = metricDepth(frame, config_);
  const DepthPieces pieces = splitDepth(z, config_.jump_threshold, config_.jump_threshold_rel,
                                        config_.max_depth - config_.range_margin);
  const std::vector<char> enclosed = enclosedPieces(pieces, config_);
  std::vector<int> region_of;
  const std::vector<Region> regions = groupRegions(pieces, enclosed, region_of);

  const DepthView view{z, 1.0, config_.min_depth, config_.max_depth};
  std::vector<GlassInstance> out;
  for (size_t r = 0; r < regions.size(); ++r) {
    const Region& reg = regions[r];
    if (reg.pixels < config_.min_region_pixels) continue;  // noise-sized pieces are not candidates
    GlassInstance inst;
    regionMask(reg, static_cast<int>(r), pieces, region_of, z.size(), inst);
    const std::optional<double> confidence = candidateConfidence(inst, reg, z, view, intrinsics_, config_);
    if (!confidence) {
      ++stats_.rejected_candidates;
      continue;
    }
    inst.confidence = *confidence;
    inst.label = static_cast<int>(out.size()) + 1;
    out.push_back(std::move(inst));
  }
  stats_.instances += out.size();
  return out;
}

}  // namespace glassnav
