#include "dense_kkt_solver.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <limits>

// LAPACK (reference LAPACK 3.11 on Debian). The trailing size_t is gfortran's hidden length of
// the CHARACTER argument UPLO.
extern "C" {
void dsytf2_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, int* info,
             std::size_t uplo_len);
void dsytrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             const int* ipiv, double* b, const int* ldb, int* info, std::size_t uplo_len);
}

namespace point_push {
namespace dense_kkt {
namespace {

// IW after MA27BD: a tag, the order, the rank, the number of 2 x 2 pivots, then dsytf2's IPIV.
constexpr int kTag = 0x44454e53;  // "DENS": IW holds a factor of ours
constexpr int kHeader = 4;

std::atomic<long> factorisations{0}, rank_deficient{0}, solves{0};

long realsNeeded(int n, int nz) { return static_cast<long>(nz) + static_cast<long>(n) * n; }
int integersNeeded(int n) { return n + kHeader; }

void clearInfo(int* info) { std::fill(info, info + kInfoLength, 0); }

// MA27's argument checks shared by MA27AD and MA27BD: INFO(1) = -1 (N out of range, here also
// N > kMaxOrder) or -2 (NZ < 0), INFO(2) the offending value.
bool argumentsValid(int n, int nz, int* info) {
  if (n < 1 || n > kMaxOrder) {
    info[0] = -1, info[1] = n;
    return false;
  }
  if (nz < 0) {
    info[0] = -2, info[1] = nz;
    return false;
  }
  return true;
}

// +1, -1 or 0 (negligible) for an eigenvalue of D.
int sign(double lambda, double tol) { return std::abs(lambda) <= tol ? 0 : (lambda > 0 ? 1 : -1); }

}  // namespace

double zeroPivotThreshold(int n, double norm1) {
  return n * std::numeric_limits<double>::epsilon() * norm1;
}

void ma27id(int* icntl, double* cntl) {
  std::fill(icntl, icntl + kIcntlLength, 0);
  std::fill(cntl, cntl + kCntlLength, 0.0);
  icntl[0] = icntl[1] = 6;
  cntl[0] = 0.1;
  cntl[1] = 1.0;
}

void ma27ad(int* n, int* nz, const int* irn, const int* icn, int*, int*, int* ikeep, int*,
            int* nsteps, int*, int*, double*, int* info, double* ops) {
  clearInfo(info);
  if (!argumentsValid(*n, *nz, info)) return;
  int out_of_range = 0;
  for (int k = 0; k < *nz; ++k)
    if (irn[k] < 1 || irn[k] > *n || icn[k] < 1 || icn[k] > *n) ++out_of_range;
  if (out_of_range > 0) info[0] = 1, info[1] = out_of_range;
  // The pivot order MA27AD would choose: the natural one (Bunch-Kaufman's interchanges are chosen
  // numerically, in MA27BD).
  for (int i = 0; i < *n; ++i) ikeep[i] = i + 1;
  *nsteps = 1;
  const long la = realsNeeded(*n, *nz);
  info[2] = info[4] = static_cast<int>(la);  // NRLTOT, NRLNEC
  info[3] = info[5] = integersNeeded(*n);    // NIRTOT, NIRNEC
  info[6] = *n * *n;                         // NRLADU: reals in the factor
  info[7] = integersNeeded(*n);              // NIRADU
  *ops = static_cast<double>(*n) * *n * *n / 3.0;
}

void ma27bd(int* n, int* nz, const int* irn, const int* icn, double* a, int* la, int* iw, int* liw,
            int*, int*, int* maxfrt, int*, int*, double*, int* info) {
  clearInfo(info);
  const int N = *n, NZ = *nz;
  if (!argumentsValid(N, NZ, info)) return;
  if (*liw < integersNeeded(N)) {
    info[0] = -3, info[1] = integersNeeded(N);
    return;
  }
  if (*la < realsNeeded(N, NZ)) {
    info[0] = -4, info[1] = static_cast<int>(realsNeeded(N, NZ));
    return;
  }
  // The factor goes into A's last N^2 entries, which the values in A(1..NZ) do not overlap.
  double* f = a + (*la - static_cast<long>(N) * N);
  std::fill(f, f + static_cast<long>(N) * N, 0.0);
  for (int k = 0; k < NZ; ++k) {
    int i = irn[k] - 1, j = icn[k] - 1;
    if (i < 0 || i >= N || j < 0 || j >= N) continue;  // ignored, as MA27AD reported
    if (!std::isfinite(a[k])) {
      info[0] = kNonFiniteEntry, info[1] = k + 1;
      return;
    }
    if (i < j) std::swap(i, j);
    f[i + static_cast<long>(j) * N] += a[k];  // lower triangle, column-major
  }
  // ||A||_1 of the symmetric matrix: column sums over both triangles.
  double norm1 = 0.0;
  for (int j = 0; j < N; ++j) {
    double col = 0.0;
    for (int i = 0; i < j; ++i)
      col += std::abs(f[j + static_cast<long>(i) * N]);  // row j left of the diagonal
    for (int i = j; i < N; ++i) col += std::abs(f[i + static_cast<long>(j) * N]);
    norm1 = std::max(norm1, col);
  }
  int* ipiv = iw + kHeader;
  int lapack_info = 0;
  dsytf2_("L", &N, f, &N, ipiv, &lapack_info,
          1);  // lapack_info > 0: an exactly zero pivot, handled below
  // Sylvester's law of inertia: A = (P L) D (P L)^T has D's inertia. dsytf2's D: 1 x 1 blocks
  // where IPIV(k) > 0, 2 x 2 blocks D(k:k+1, k:k+1) where IPIV(k) = IPIV(k+1) < 0.
  const double tol = zeroPivotThreshold(N, norm1);
  int rank = 0, negative = 0, two_by_two = 0;
  for (int k = 0; k < N;) {
    double& d = f[k + static_cast<long>(k) * N];
    if (ipiv[k] > 0) {
      const int s = sign(d, tol);
      rank += s != 0, negative += s < 0;
      // A negligible pivot is taken as infinite, so that dsytrs sets that component of D^-1 z to
      // zero (only a caller that solves after INFO(1) = 3 sees it; Ipopt perturbs instead). A 2 x 2
      // block with a negligible eigenvalue is left as it is: dsytrs inverts it (det < 0, finite).
      if (s == 0) d = std::numeric_limits<double>::infinity();
      k += 1;
    } else {
      // The block's eigenvalues. Bunch-Kaufman takes a 2 x 2 block only when |a c| < alpha^2 b^2
      // (alpha = 0.64), so det < 0: one positive, one negative, unless one is negligible.
      const double p = d, q = f[k + 1 + static_cast<long>(k) * N],
                   r = f[k + 1 + static_cast<long>(k + 1) * N];
      const double mid = 0.5 * (p + r), rad = std::hypot(0.5 * (p - r), q);
      for (const double lambda : {mid + rad, mid - rad}) {
        const int s = sign(lambda, tol);
        rank += s != 0, negative += s < 0;
      }
      ++two_by_two;
      k += 2;
    }
  }
  iw[0] = kTag, iw[1] = N, iw[2] = rank, iw[3] = two_by_two;
  *maxfrt = N;                  // one front: the whole matrix
  info[8] = N * N;              // NRLBDU: reals holding the factor
  info[9] = integersNeeded(N);  // NIRBDU
  info[13] = two_by_two;        // NTWO
  info[14] = negative;          // NEIG
  if (rank < N) info[0] = 3, info[1] = rank;
  factorisations.fetch_add(1, std::memory_order_relaxed);
  if (rank < N) rank_deficient.fetch_add(1, std::memory_order_relaxed);
}

void ma27cd(int* n, double* a, int* la, int* iw, int* liw, double*, int*, double* rhs, int*, int*,
            int*, double*) {
  const int N = *n;
  if (N < 1 || N > kMaxOrder || *liw < integersNeeded(N) || iw[0] != kTag || iw[1] != N ||
      *la < static_cast<long>(N) * N) {
    std::fill(rhs, rhs + std::max(N, 0), std::numeric_limits<double>::quiet_NaN());
    return;
  }
  const double* f = a + (*la - static_cast<long>(N) * N);
  const int one = 1;
  int info = 0;
  dsytrs_("L", &N, &one, f, &N, iw + kHeader, rhs, &N, &info, 1);
  solves.fetch_add(1, std::memory_order_relaxed);
}

Counters counters() {
  Counters c;
  c.factorisations = factorisations.load(std::memory_order_relaxed);
  c.rank_deficient = rank_deficient.load(std::memory_order_relaxed);
  c.solves = solves.load(std::memory_order_relaxed);
  return c;
}

}  // namespace dense_kkt
}  // namespace point_push
