#pragma once
/// @file
/// FitPlaneRANSAC of alg:window_detection: a robust plane through noisy boundary points.

#include "glassnav/geometry/plane.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace glassnav {

/// RANSAC plane fit parameters.
struct RansacConfig {
  double inlier_threshold = 0.03;  ///< max point-to-plane distance of an inlier [m]
  int max_iterations = 200;        ///< hypotheses tried at most [-]
  double confidence = 0.999;       ///< stop once an outlier-free sample was drawn with this probability [-]
  std::uint64_t seed = 1;          ///< RNG seed, so fits are reproducible [-]
  double degenerate_extent =
      1e-3;  ///< minimal spread across the best line; below it the points are collinear [m]

  /// Throws glassnav::Error naming the field and value that is out of range.
  void validate() const;
};

/// Why a plane fit failed, or Ok.
enum class PlaneFitStatus { Ok, TooFewPoints, Collinear, NonFinite };

const char* toString(PlaneFitStatus status);

/// Result of a plane fit. `plane` is meaningful only when ok().
struct PlaneFit {
  PlaneFitStatus status = PlaneFitStatus::TooFewPoints;
  Plane plane;               ///< refined plane [m]
  std::vector<int> inliers;  ///< indices into the input of the inliers of `plane`
  double inlier_ratio = 0;   ///< inliers / points [-]
  double rms = 0;            ///< RMS distance of inliers from `plane` [m]
  int iterations = 0;        ///< hypotheses evaluated [-]

  bool ok() const { return status == PlaneFitStatus::Ok; }
};

/// Least-squares plane through all points (smallest eigenvector of the covariance).
PlaneFit fitPlaneLeastSquares(const std::vector<Eigen::Vector3d>& points, double degenerate_extent = 1e-3);

/// RANSAC with adaptive early exit, then a least-squares refinement on the inliers. Fewer than 3
/// points, collinear points or non-finite coordinates give a failed fit, never a garbage plane.
PlaneFit fitPlaneRansac(const std::vector<Eigen::Vector3d>& points, const RansacConfig& config = {});

}  // namespace glassnav

#include "glassnav/geometry/detail/ransac_impl.hpp"
