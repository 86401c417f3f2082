#pragma once
// Definitions of ransac.hpp, included at its end (header-only: glassnav::core).

#include "glassnav/geometry/ransac.hpp"

#include "glassnav/error.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>

namespace glassnav {

inline void RansacConfig::validate() const {
  require(std::isfinite(inlier_threshold) && inlier_threshold > 0, "RansacConfig.inlier_threshold",
          inlier_threshold, "must be > 0 m");
  require(max_iterations >= 1, "RansacConfig.max_iterations", max_iterations, "must be >= 1");
  require(confidence > 0 && confidence < 1, "RansacConfig.confidence", confidence, "must be in (0, 1)");
  require(std::isfinite(degenerate_extent) && degenerate_extent >= 0, "RansacConfig.degenerate_extent",
          degenerate_extent, "must be >= 0 m");
}

inline const char* toString(PlaneFitStatus status) {
  switch (status) {
    case PlaneFitStatus::Ok:
      return "ok";
    case PlaneFitStatus::TooFewPoints:
      return "too_few_points";
    case PlaneFitStatus::Collinear:
      return "collinear";
    case PlaneFitStatus::NonFinite:
      return "non_finite";
  }
  return "unknown";
}

namespace detail {

inline bool allFinite(const std::vector<Eigen::Vector3d>& points) {
  for (const auto& p : points)
    if (!p.allFinite()) return false;
  return true;
}

// Least squares on a subset; the eigenvalues of the covariance tell a plane from a line.
inline PlaneFit fitSubset(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& idx,
                          double extent) {
  PlaneFit fit;
  if (idx.size() < 3) return fit;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : idx) mean += points[i];
  mean /= static_cast<double>(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3d d = points[i] - mean;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(idx.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  // Ascending eigenvalues: [0] is the normal's, [1] the spread across the dominant line.
  if (std::sqrt(std::max(es.eigenvalues()(1), 0.0)) <= extent) {
    fit.status = PlaneFitStatus::Collinear;
    return fit;
  }
  fit.status = PlaneFitStatus::Ok;
  fit.plane = Plane::fromPointNormal(mean, es.eigenvectors().col(0));
  fit.inliers = idx;
  double sq = 0;
  for (int i : idx) sq += std::pow(fit.plane.signedDistance(points[i]), 2);
  fit.rms = std::sqrt(sq / static_cast<double>(idx.size()));
  return fit;
}

}  // namespace detail

inline PlaneFit fitPlaneLeastSquares(const std::vector<Eigen::Vector3d>& points, double degenerate_extent) {
  PlaneFit fit;
  if (points.size() < 3) return fit;
  if (!detail::allFinite(points)) {
    fit.status = PlaneFitStatus::NonFinite;
    return fit;
  }
  std::vector<int> idx(points.size());
  for (size_t i = 0; i < points.size(); ++i) idx[i] = static_cast<int>(i);
  fit = detail::fitSubset(points, idx, degenerate_extent);
  if (fit.ok()) fit.inlier_ratio = 1.0;
  return fit;
}

namespace detail {

/// The best hypothesis of the sampling loop and how many iterations it ran.
struct RansacHypothesis {
  Plane plane;
  int count = 0;
  int iterations = 0;
};

/// Samples triples until the adaptive iteration bound (or max_iterations) is reached.
inline RansacHypothesis sampleBestPlane(const std::vector<Eigen::Vector3d>& points,
                                        const RansacConfig& config) {
  const int n = static_cast<int>(points.size());
  std::mt19937_64 rng(config.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  RansacHypothesis best;
  int needed = config.max_iterations;
  int it = 0;
  for (; it < needed && it < config.max_iterations; ++it) {
    const int a = pick(rng), b = pick(rng), c = pick(rng);
    const Eigen::Vector3d nrm = (points[b] - points[a]).cross(points[c] - points[a]);
    // Reject near-collinear samples relative to their own size, so scale does not matter.
    const double scale = (points[b] - points[a]).norm() * (points[c] - points[a]).norm();
    if (!(nrm.norm() > 1e-9 * scale) || scale <= 0) continue;
    const Plane h = Plane::fromPointNormal(points[a], nrm);
    int count = 0;
    for (const auto& p : points) count += std::abs(h.signedDistance(p)) <= config.inlier_threshold;
    if (count > best.count) {
      best.count = count;
      best.plane = h;
      // Adaptive exit: iterations for `confidence` of one all-inlier triple at this inlier ratio.
      const double w = static_cast<double>(count) / n;
      const double p_bad = 1.0 - w * w * w;
      if (p_bad <= 1e-12) {
        needed = it + 1;
      } else {
        const double k = std::log(1.0 - config.confidence) / std::log(p_bad);
        needed = static_cast<int>(std::min<double>(config.max_iterations, std::ceil(k)));
      }
    }
  }
  best.iterations = it;
  return best;
}

/// Indices of the points within `threshold` of `plane`, ascending.
inline std::vector<int> planeInliers(const std::vector<Eigen::Vector3d>& points, const Plane& plane,
                                     double threshold) {
  std::vector<int> inliers;
  const int n = static_cast<int>(points.size());
  for (int i = 0; i < n; ++i)
    if (std::abs(plane.signedDistance(points[i])) <= threshold) inliers.push_back(i);
  return inliers;
}

}  // namespace detail

inline PlaneFit fitPlaneRansac(const std::vector<Eigen::Vector3d>& points, const RansacConfig& config) {
  config.validate();
  PlaneFit fit;
  const int n = static_cast<int>(points.size());
  if (n < 3) return fit;
  if (!detail::allFinite(points)) {
    fit.status = PlaneFitStatus::NonFinite;
    return fit;
  }
  const detail::RansacHypothesis best = detail::sampleBestPlane(points, config);
  const int it = best.iterations;
  fit.iterations = it;
  if (best.count < 3) {
    // No valid triple: every sample was collinear.
    fit.status = PlaneFitStatus::Collinear;
    return fit;
  }
  const std::vector<int> inliers = detail::planeInliers(points, best.plane, config.inlier_threshold);
  PlaneFit refined = detail::fitSubset(points, inliers, config.degenerate_extent);
  if (!refined.ok()) {
    refined.iterations = it;
    return refined;
  }
  // Re-collect inliers against the refined plane; refine once more if the set changed.
  const std::vector<int> again = detail::planeInliers(points, refined.plane, config.inlier_threshold);
  if (again != inliers && again.size() >= 3) {
    PlaneFit second = detail::fitSubset(points, again, config.degenerate_extent);
    if (second.ok()) refined = second;
  }
  refined.iterations = it;
  refined.inlier_ratio = static_cast<double>(refined.inliers.size()) / n;
  return refined;
}

}  // namespace glassnav
