#pragma once
// Private to DepthCueSegmenter: smooth depth pieces (union-find over 4-neighbours), their adjacency and
// how much of each piece's boundary is nearer than it.

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace glassnav::perception_detail {

/// One smooth piece of the depth image.
struct DepthPiece {
  int pixels = 0;        ///< [px]
  bool invalid = false;  ///< a piece of invalid depth
  cv::Rect box;          ///< bounding box [px]
  int boundary = 0;      ///< neighbour pairs with other pieces, invalid neighbours excluded [-]
  int nearer = 0;        ///< of which the neighbour is nearer by more than the jump threshold [-]
};

/// Two adjacent pieces a < b and the neighbour pairs between them, counted from each side.
struct PieceLink {
  int a = 0, b = 0;
  int boundary_a = 0, nearer_a = 0;  ///< pairs where b's pixel is valid; of which b is nearer than a
  int boundary_b = 0, nearer_b = 0;  ///< the same from b's side
};

/// Pieces of a metric depth image (CV_32FC1, 0 invalid) and the piece of every pixel.
struct DepthPieces {
  cv::Mat labels;  ///< CV_32SC1 piece index per pixel
  std::vector<DepthPiece> pieces;
  std::vector<PieceLink> links;  ///< one per adjacent pair, sorted by (a, b)
};

/// `depth` in metres with 0 for invalid (already range-filtered). Two valid neighbours join when
/// |z1 − z2| < jump + jump_rel·min(z1, z2); two invalid neighbours always join. A valid neighbour of an
/// invalid pixel is nearer only when its depth is below `far_limit`: where valid depth ends at the
/// sensor's range, the invalid side is merely out of range, not behind a frame.
DepthPieces splitDepth(const cv::Mat& depth, double jump, double jump_rel, double far_limit);

}  // namespace glassnav::perception_detail
