// A dense symmetric-indefinite solver for Ipopt's small KKT systems, behind the argument lists of
// HSL MA27's four routines (MA27ID/AD/BD/CD as Ipopt 3.11 declares them in HSLLoader.h), so that
// Ipopt's own Ma27TSolverInterface can drive it once the Ipopt adapter has registered it with
// LSL_setMA27 (ipopt_solver.cpp). It is NOT HSL's MA27: no multifrontal ordering, no threshold
// pivoting, no use of MA27's controls. The whole matrix is assembled densely and factorised by
// LAPACK's Bunch-Kaufman LDL^T (dsytf2, the unblocked kernel of dsytrf), solved by dsytrs.
//
// Why: our NLPs have 7-25 variables and a few constraints, so Ipopt's augmented systems are of
// order 10-60. MUMPS 5.5's fixed cost per call (dmumps_compute_memory_save, gfortran string
// compares) was a third of a whole plan (perf, N = 6); a dense factorisation of a 14 x 14
// system is a few microseconds.
//
// What MA27's callers see, as Ipopt 3.11's Ma27TSolverInterface uses it:
//  - triplets (IRN, ICN) 1-based, one triangle or both mixed ((i, j) and (j, i) are the same
//    entry), duplicates summed, entries with an index outside 1..N ignored (MA27AD: INFO(1) = 1,
//    INFO(2) = their number, a warning; Ipopt treats it as fatal);
//  - MA27AD: INFO(5), INFO(6) = the LA and LIW that MA27BD needs (NZ + N^2 reals, N + 4
//    integers), NSTEPS = 1 (one dense front);
//  - MA27BD: the values in A(1..NZ) in, the factor out in A's last N^2 entries and IW; MAXFRT = N;
//    INFO(1) = -3 / -4 with the LIW / LA needed in INFO(2) when too small; INFO(1) = 3 with the
//    rank in INFO(2) when a pivot is negligible (below); INFO(15) = the number of negative
//    eigenvalues (Ipopt's inertia correction relies on it), INFO(14) = the number of 2 x 2 pivots;
//  - MA27CD: one right-hand side solved in place (W and IW1 are not used).
// Sizes: N > kMaxOrder is refused (INFO(1) = -1, INFO(2) = N, as MA27 does for N out of range);
// the adapter gives such problems to MUMPS instead. ICNTL and CNTL (Ipopt's ma27_pivtol,
// ma27_pivtolmax) are ignored: Bunch-Kaufman's pivoting does not depend on them, so Ipopt's
// "increase quality" refactorises to the same factor.
//
// Every call works only on its arguments (no state besides counters()), so it is thread-safe,
// unlike Debian's sequential MUMPS.
#pragma once

namespace point_push {
namespace dense_kkt {

/// Largest order factorised: the dense factor needs N^2 reals and N^3 / 3 flops, fine up to here
/// (400: 1.3 MB, about 2e7 flops), wasteful against a sparse solver beyond.
constexpr int kMaxOrder = 400;

/// INFO(1) for a non-finite matrix entry (our code; MA27 has none): Ipopt treats it as fatal.
constexpr int kNonFiniteEntry = -8;

/// Lengths of Ipopt's MA27 control and information arrays (IpMa27TSolverInterface.hpp).
constexpr int kIcntlLength = 30;
constexpr int kCntlLength = 5;
constexpr int kInfoLength = 20;

/// MA27ID: fills the controls like MA27's defaults (ICNTL(1..2) = 6, the output streams; CNTL(1)
/// = 0.1, the pivot threshold; the rest 0 here), which the routines below ignore.
void ma27id(int* icntl, double* cntl);
/// MA27AD (analysis): checks the indices and reports the workspace MA27BD needs.
void ma27ad(int* n, int* nz, const int* irn, const int* icn, int* iw, int* liw, int* ikeep,
            int* iw1, int* nsteps, int* iflag, int* icntl, double* cntl, int* info, double* ops);
/// MA27BD (factorisation): assembles A(1..NZ) at (IRN, ICN) and factorises it, see above.
void ma27bd(int* n, int* nz, const int* irn, const int* icn, double* a, int* la, int* iw, int* liw,
            int* ikeep, int* nsteps, int* maxfrt, int* iw1, int* icntl, double* cntl, int* info);
/// MA27CD (solve): rhs := A^-1 rhs with the factor from ma27bd. Without a factor of order N in
/// (A, IW) it has no way to report an error (MA27CD has no INFO) and returns NaNs.
void ma27cd(int* n, double* a, int* la, int* iw, int* liw, double* w, int* maxfrt, double* rhs,
            int* iw1, int* nsteps, int* icntl, double* cntl);

/// Pivots of magnitude <= N * eps * ||A||_1 (eps = 2.2e-16, ||A||_1 the largest column sum of
/// |A|) count as zero: the matrix is then singular to working precision, and MA27BD reports
/// INFO(1) = 3 so that Ipopt perturbs it instead of stepping along a meaningless direction.
/// For a 2 x 2 pivot block the test applies to each of its two eigenvalues. HSL's MA27 flags
/// only exact zeros by default (CNTL(3) = 0), as MUMPS in effect does; measured on 42 planner
/// cases (Table 3.1's goals, harder and unreachable ones, N = 2..18, both curved-fence plans):
/// the same solutions as with MUMPS for every solved case, 2490 Ipopt iterations in all against
/// MUMPS's 2541, where flagging exact zeros only took 2812 (one unreachable case 445 against 219).
double zeroPivotThreshold(int n, double norm1);

/// How often the routines ran in this process (to check that Ipopt really called them).
struct Counters {
  long factorisations = 0;  ///< successful or rank-deficient MA27BD calls
  long rank_deficient = 0;  ///< of which INFO(1) = 3
  long solves = 0;          ///< MA27CD calls
};
Counters counters();

}  // namespace dense_kkt
}  // namespace point_push
