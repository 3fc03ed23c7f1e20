// Small dense symmetric positive definite systems (N <= 10) solved by Cholesky, for the per-marker fits of the
// detector (the disc fit's normal equations) and the tracker (local quadratic fits): Eigen's general dense
// machinery (pivoting, condition estimates) costs more than the arithmetic at these sizes. One division per
// column (the reciprocal of the pivot), none in the solves. Private to tactile::tracking.
#pragma once

#include <cmath>

namespace tactile::tracking::detail {

template <int N>
struct Cholesky {
  double L[N][N];   // lower triangle: H = L L^T
  double inv[N];    // 1 / L[j][j]

  // Factors H (symmetric, lower triangle read). false if H is not positive definite (a pivot below 1e-9 of its
  // diagonal entry) or not finite.
  bool factor(const double (&H)[N][N]) {
    for (int j = 0; j < N; ++j) {
      double dj = H[j][j];
      for (int q = 0; q < j; ++q) dj -= L[j][q] * L[j][q];
      if (!(dj > 1e-9 * (1.0 + std::abs(H[j][j])))) return false;
      dj = std::sqrt(dj);
      L[j][j] = dj;
      inv[j] = 1.0 / dj;
      for (int i = j + 1; i < N; ++i) {
        double v = H[i][j];
        for (int q = 0; q < j; ++q) v -= L[i][q] * L[j][q];
        L[i][j] = v * inv[j];
      }
    }
    return true;
  }

  // x <- L^-1 x (forward substitution).
  void forward(double (&x)[N]) const {
    for (int i = 0; i < N; ++i) {
      double v = x[i];
      for (int q = 0; q < i; ++q) v -= L[i][q] * x[q];
      x[i] = v * inv[i];
    }
  }

  // x <- H^-1 x.
  void solve(double (&x)[N]) const {
    forward(x);
    for (int i = N - 1; i >= 0; --i) {
      double v = x[i];
      for (int q = i + 1; q < N; ++q) v -= L[q][i] * x[q];
      x[i] = v * inv[i];
    }
  }

  // Reciprocal condition number in the 1-norm, 1 / (|H|_1 |H^-1|_1), exact: H^-1 = L^-T L^-1 from the
  // triangular inverse. H given in full (both triangles).
  double rcond_1(const double (&H)[N][N]) const {
    double M[N][N] = {};  // L^-1, lower triangle
    for (int c = 0; c < N; ++c) {
      M[c][c] = inv[c];
      for (int i = c + 1; i < N; ++i) {
        double v = 0;
        for (int k = c; k < i; ++k) v += L[i][k] * M[k][c];
        M[i][c] = -v * inv[i];
      }
    }
    double norm_h = 0, norm_inv = 0;
    for (int c = 0; c < N; ++c) {
      double col = 0, icol = 0;
      for (int r = 0; r < N; ++r) {
        col += std::abs(H[r][c]);
        double v = 0;  // (L^-T L^-1)[r][c] = sum over k >= max(r, c) of M[k][r] M[k][c]
        for (int k = r > c ? r : c; k < N; ++k) v += M[k][r] * M[k][c];
        icol += std::abs(v);
      }
      norm_h = col > norm_h ? col : norm_h;
      norm_inv = icol > norm_inv ? icol : norm_inv;
    }
    return norm_h > 0 && norm_inv > 0 && std::isfinite(norm_inv) ? 1.0 / (norm_h * norm_inv) : 0.0;
  }
};

// Solves H x = rhs (H symmetric positive definite, lower triangle read); rhs is replaced by x. false if H is not
// positive definite or x is not finite.
template <int N>
bool cholesky_solve(const double (&H)[N][N], double (&x)[N]) {
  Cholesky<N> c;
  if (!c.factor(H)) return false;
  c.solve(x);
  for (int i = 0; i < N; ++i)
    if (!std::isfinite(x[i])) return false;
  return true;
}

}  // namespace tactile::tracking::detail
