#pragma once
// Cholesky factorisation of the minimum-snap system: symmetric positive definite, half-bandwidth 5,
// O(n) time and memory, whose cost must grow linearly with segments. Three right-hand sides (axes).
//
// Rows 1 … n−2 come in blocks of three (velocity, acceleration, jerk of one interior waypoint) that
// couple only with the neighbouring blocks, so in each such row of A, and of L, the band left of the
// previous block is exactly zero. The block code leaves those products out and keeps every other
// term of every sum in the order of the plain band loop (`factorRow`, used for the rows around it),
// and divides where the plain loop divides: the result is bit-identical to the plain loop. That is
// deliberate: the time allocation's optimiser steps on differences of costs computed from these
// solutions, and a change in the last bit can move where it stops.

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace glassnav::detail {

class BandedCholesky {
 public:
  static constexpr int kBand = 5;           // half-bandwidth
  static constexpr int kWidth = kBand + 1;  // stored per row: (i, i), (i, i−1), …, (i, i−5)
  using Rhs = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

  /// n×n matrix (n = 3·(segments − 1) + 2) with the min-snap layout, all zero.
  explicit BandedCholesky(int n) : n_(n), band_(static_cast<size_t>(n) * kWidth, 0.0) {}
  /// The same, in `storage`'s memory (moved in, zeroed; release() hands it back for the next solve).
  BandedCholesky(int n, std::vector<double>&& storage) : n_(n), band_(std::move(storage)) {
    band_.assign(static_cast<size_t>(n) * kWidth, 0.0);
  }
  std::vector<double> release() && { return std::move(band_); }

  /// Entry (i, j) of the lower triangle (j ≤ i, i − j ≤ 5).
  double& at(int i, int j) { return band_[static_cast<size_t>(i) * kWidth + (i - j)]; }
  double at(int i, int j) const { return band_[static_cast<size_t>(i) * kWidth + (i - j)]; }

  /// Factors in place into L Lᵀ; false when a pivot is not positive (not positive definite).
  bool factor() {
    int i = 0;
    for (; i < std::min(n_, 4); ++i)
      if (!factorRow(i)) return false;
    for (; i + 3 < n_; i += 3)  // blocks whose previous block has three rows, before the last row
      if (!factorBlock(i)) return false;
    for (; i < n_; ++i)
      if (!factorRow(i)) return false;
    return true;
  }

  /// Solves L Lᵀ X = R in place for the three columns of R.
  void solve(Rhs& rhs) const {
    double* x = rhs.data();
    int i = 0;
    for (; i < std::min(n_, 4); ++i) forwardRow(i, x);
    for (; i + 3 < n_; i += 3) forwardBlock(i, x);
    for (; i < n_; ++i) forwardRow(i, x);
    // Backward: blocks 1, 4, 7, … whose next block has three rows (i0 + 5 ≤ n − 2); the rows below
    // them and row 0 plain.
    i = n_ - 1;
    if (n_ < 8) {
      for (; i >= 0; --i) backwardRow(i, x);
      return;
    }
    const int top = 1 + 3 * ((n_ - 8) / 3);
    for (; i > top + 2; --i) backwardRow(i, x);
    for (; i >= 1; i -= 3) backwardBlock(i - 2, x);
    backwardRow(0, x);
  }

 private:
  int n_;
  std::vector<double> band_;

  double* row(int i) { return &band_[static_cast<size_t>(i) * kWidth]; }
  const double* row(int i) const { return &band_[static_cast<size_t>(i) * kWidth]; }

  // Row i of L: L(i, j) = (A(i, j) − Σ_{k<j} L(i, k) L(j, k)) / L(j, j), k ascending over the band.
  bool factorRow(int i) {
    const int j0 = std::max(0, i - kBand);
    for (int j = j0; j <= i; ++j) {
      double sum = at(i, j);
      for (int k = j0; k < j; ++k) sum -= at(i, k) * at(j, k);
      if (i == j) {
        if (!(sum > 0.0)) return false;
        at(i, i) = std::sqrt(sum);
      } else {
        at(i, j) = sum / at(j, j);
      }
    }
    return true;
  }

  // Rows i0 … i0+2 against the previous block p = i0−3 … i0−1: C = L(i0+r, p+c), D = L(i0+r, i0+c).
  bool factorBlock(int i0) {
    double* a[3] = {row(i0), row(i0 + 1), row(i0 + 2)};
    const double* p[3] = {row(i0 - 3), row(i0 - 2), row(i0 - 1)};
    double c[3][3];
    for (int r = 0; r < 3; ++r) {  // entry (i0+r, i0−3+c) is a[r][r + 3 − c]; L_p(r, c) is p[r][r − c]
      c[r][0] = a[r][r + 3] / p[0][0];
      c[r][1] = (a[r][r + 2] - c[r][0] * p[1][1]) / p[1][0];
      c[r][2] = (a[r][r + 1] - c[r][0] * p[2][2] - c[r][1] * p[2][1]) / p[2][0];
      for (int k = 0; k < 3; ++k) a[r][r + 3 - k] = c[r][k];
    }
    double d00 = a[0][0] - c[0][0] * c[0][0] - c[0][1] * c[0][1] - c[0][2] * c[0][2];
    if (!(d00 > 0.0)) return false;
    d00 = std::sqrt(d00);
    const double d10 = (a[1][1] - c[1][0] * c[0][0] - c[1][1] * c[0][1] - c[1][2] * c[0][2]) / d00;
    const double d20 = (a[2][2] - c[2][0] * c[0][0] - c[2][1] * c[0][1] - c[2][2] * c[0][2]) / d00;
    double d11 = a[1][0] - c[1][0] * c[1][0] - c[1][1] * c[1][1] - c[1][2] * c[1][2] - d10 * d10;
    if (!(d11 > 0.0)) return false;
    d11 = std::sqrt(d11);
    const double d21 =
        (a[2][1] - c[2][0] * c[1][0] - c[2][1] * c[1][1] - c[2][2] * c[1][2] - d20 * d10) / d11;
    double d22 = a[2][0] - c[2][0] * c[2][0] - c[2][1] * c[2][1] - c[2][2] * c[2][2] - d20 * d20 - d21 * d21;
    if (!(d22 > 0.0)) return false;
    a[0][0] = d00;
    a[1][1] = d10;
    a[1][0] = d11;
    a[2][2] = d20;
    a[2][1] = d21;
    a[2][0] = std::sqrt(d22);
    return true;
  }

  static void subtractRow(double* xi, double l, const double* xk) {
    for (int c = 0; c < 3; ++c) xi[c] -= l * xk[c];
  }
  static void divideRow(double* xi, double d) {
    for (int c = 0; c < 3; ++c) xi[c] /= d;
  }

  // Row i of L Y = R (rows of x row-major, three columns), rows < i done; k ascending.
  void forwardRow(int i, double* x) const {
    double* xi = x + 3 * i;
    for (int k = std::max(0, i - kBand); k < i; ++k) subtractRow(xi, at(i, k), x + 3 * k);
    divideRow(xi, at(i, i));
  }

  // Rows i0 … i0+2 of L Y = R: the previous block's three rows, then the block's own.
  void forwardBlock(int i0, double* x) const {
    double* xi = x + 3 * i0;
    for (int r = 0; r < 3; ++r) {
      const double* l = row(i0 + r);  // L(i0+r, i0+r−q) = l[q]
      for (int q = r + 3; q >= 1; --q) subtractRow(xi + 3 * r, l[q], xi + 3 * (r - q));
      divideRow(xi + 3 * r, l[0]);
    }
  }

  // Row i of Lᵀ X = Y, rows > i done; k ascending.
  void backwardRow(int i, double* x) const {
    double* xi = x + 3 * i;
    for (int k = i + 1; k <= std::min(n_ - 1, i + kBand); ++k) subtractRow(xi, at(k, i), x + 3 * k);
    divideRow(xi, at(i, i));
  }

  // Rows i0+2, i0+1, i0 of Lᵀ X = Y: the block's own rows below, then the next block's three.
  void backwardBlock(int i0, double* x) const {
    double* xi = x + 3 * i0;
    for (int r = 2; r >= 0; --r) {
      for (int k = r + 1; k < 6; ++k) subtractRow(xi + 3 * r, row(i0 + k)[k - r], xi + 3 * k);
      divideRow(xi + 3 * r, row(i0 + r)[0]);
    }
  }
};

}  // namespace glassnav::detail
