#pragma once
// Cholesky factorisation of a symmetric positive definite banded matrix, O(n·b²) time and O(n·b)
// memory: the solver behind MinSnapTrajectory::solve, whose cost must grow linearly with segments.

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <vector>

namespace glassnav::detail {

class BandedCholesky {
 public:
  /// n×n matrix with entries only where |i − j| ≤ half_bandwidth.
  BandedCholesky(int n, int half_bandwidth)
      : n_(n), b_(half_bandwidth), band_(static_cast<size_t>(n) * (half_bandwidth + 1), 0.0) {}

  /// Adds `value` to entry (i, j) of the lower triangle (j ≤ i, i − j ≤ b).
  void addLower(int i, int j, double value) { at(i, j) += value; }

  /// Factors in place into L Lᵀ; false when a pivot is not positive (not positive definite).
  bool factor() {
    for (int i = 0; i < n_; ++i) {
      const int j0 = std::max(0, i - b_);
      for (int j = j0; j <= i; ++j) {
        double sum = at(i, j);
        for (int k = std::max(j0, j - b_); k < j; ++k) sum -= at(i, k) * at(j, k);
        if (i == j) {
          if (!(sum > 0.0)) return false;
          at(i, i) = std::sqrt(sum);
        } else {
          at(i, j) = sum / at(j, j);
        }
      }
    }
    return true;
  }

  /// Solves L Lᵀ X = B in place for every column of B (n rows).
  template <typename Derived>
  void solve(Eigen::MatrixBase<Derived>& rhs) const {
    for (int i = 0; i < n_; ++i) {
      for (int k = std::max(0, i - b_); k < i; ++k) rhs.row(i) -= at(i, k) * rhs.row(k);
      rhs.row(i) /= at(i, i);
    }
    for (int i = n_ - 1; i >= 0; --i) {
      for (int k = i + 1; k <= std::min(n_ - 1, i + b_); ++k) rhs.row(i) -= at(k, i) * rhs.row(k);
      rhs.row(i) /= at(i, i);
    }
  }

 private:
  int n_, b_;
  std::vector<double> band_;
  double& at(int i, int j) { return band_[static_cast<size_t>(i) * (b_ + 1) + (i - j)]; }
  double at(int i, int j) const { return band_[static_cast<size_t>(i) * (b_ + 1) + (i - j)]; }
};

}  // namespace glassnav::detail
