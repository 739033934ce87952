// The dense KKT solver (src/planning/dense_kkt_solver.h) through its MA27 interface, called the way
// Ipopt 3.11's Ma27TSolverInterface calls it (MA27ID, MA27AD, then MA27BD into arrays of the
// sizes MA27AD asked for, then MA27CD per right-hand side), and end to end inside Ipopt against
// Ipopt's own MUMPS.
#include "dense_kkt_solver.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "point_push/planning/nlp.h"
#include "point_push/planning/push_planner.h"

using namespace point_push;

namespace {

struct Triplets {
  std::vector<int> irn, icn;  // 1-based
  std::vector<double> values;
  void add(int i, int j, double v) {
    irn.push_back(i + 1), icn.push_back(j + 1), values.push_back(v);
  }
};

// The lower triangle of a symmetric matrix, row by row.
Triplets lowerTriplets(const Eigen::MatrixXd& A) {
  Triplets t;
  for (int i = 0; i < A.rows(); ++i)
    for (int j = 0; j <= i; ++j) t.add(i, j, A(i, j));
  return t;
}

// One MA27 session, sized as Ipopt sizes it (IpMa27TSolverInterface.cpp: IKEEP 3N, IW1 2N, LIW
// for MA27AD 2 (2 NZ + 3 N + 1); then LA and LIW as MA27AD's INFO(5), INFO(6) ask, times `factor`).
struct Ma27 {
  int n, nz;
  Triplets t;
  int icntl[dense_kkt::kIcntlLength];
  double cntl[dense_kkt::kCntlLength];
  int info[dense_kkt::kInfoLength];
  std::vector<int> ikeep, iw;
  std::vector<double> a;
  int nsteps = 0, maxfrt = 0, la = 0, liw = 0;

  Ma27(int order, const Triplets& triplets)
      : n(order), nz(static_cast<int>(triplets.values.size())), t(triplets) {
    dense_kkt::ma27id(icntl, cntl);
    ikeep.resize(3 * n);
    liw = 2 * (2 * nz + 3 * n + 1);
    iw.resize(liw);
    std::vector<int> iw1(2 * n);
    int iflag = 0;
    double ops = 0.0;
    dense_kkt::ma27ad(&n, &nz, t.irn.data(), t.icn.data(), iw.data(), &liw, ikeep.data(),
                      iw1.data(), &nsteps, &iflag, icntl, cntl, info, &ops);
  }
  int analysisFlag() const { return info[0]; }

  // MA27BD with LA = INFO(5) + la_extra, LIW = INFO(6) + liw_extra; returns INFO(1).
  int factorise(int la_extra = 0, int liw_extra = 0) {
    la = info[4] + la_extra, liw = info[5] + liw_extra;
    a.assign(la, 0.0);
    std::copy(t.values.begin(), t.values.end(), a.begin());
    iw.assign(liw, 0);
    std::vector<int> iw1(2 * n);
    dense_kkt::ma27bd(&n, &nz, t.irn.data(), t.icn.data(), a.data(), &la, iw.data(), &liw,
                      ikeep.data(), &nsteps, &maxfrt, iw1.data(), icntl, cntl, info);
    return info[0];
  }
  int negativeEigenvalues() const { return info[14]; }

  Eigen::VectorXd solve(const Eigen::VectorXd& b) {
    Eigen::VectorXd x = b;
    std::vector<double> w(std::max(maxfrt, 1));
    std::vector<int> iw1(std::max(nsteps, 1));
    dense_kkt::ma27cd(&n, a.data(), &la, iw.data(), &liw, w.data(), &maxfrt, x.data(), iw1.data(),
                      &nsteps, icntl, cntl);
    return x;
  }
};

int negativeEigenvaluesByEigen(const Eigen::MatrixXd& A) {
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A).eigenvalues();
  return static_cast<int>((ev.array() < 0).count());
}

// Q diag(lambda) Q^T with a random orthogonal Q (fixed seed): a symmetric matrix with known
// eigenvalues, so known inertia and condition number.
Eigen::MatrixXd withEigenvalues(const Eigen::VectorXd& lambda, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  const int n = static_cast<int>(lambda.size());
  Eigen::MatrixXd R(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) R(i, j) = g(rng);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(R).householderQ();
  const Eigen::MatrixXd A = Q * lambda.asDiagonal() * Q.transpose();
  return 0.5 * (A + A.transpose());
}

// A KKT matrix [H J^T; J 0] of the kind Ipopt factorises: H (n x n) positive definite, J (m x n) of
// full rank, so exactly m negative eigenvalues.
Eigen::MatrixXd kktMatrix(int n, int m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXd B(n, n), J(m, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) B(i, j) = g(rng);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) J(i, j) = g(rng);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
  K.topLeftCorner(n, n) = B * B.transpose() + Eigen::MatrixXd::Identity(n, n);
  K.bottomLeftCorner(m, n) = J;
  K.topRightCorner(n, m) = J.transpose();
  return K;
}

}  // namespace

// The inertia (number of negative eigenvalues, INFO(15)) of known matrices, exactly: it is an
// integer, and Ipopt's inertia correction acts on it.
TEST(DenseKktSolver, InertiaOfKnownIndefiniteMatrices) {
  {  // Diagonal: 1 x 1 pivots only.
    Ma27 s(4, lowerTriplets(Eigen::Vector4d(3, -2, 1, -5).asDiagonal().toDenseMatrix()));
    ASSERT_EQ(s.analysisFlag(), 0);
    ASSERT_EQ(s.factorise(), 0);
    EXPECT_EQ(s.negativeEigenvalues(), 2);
    EXPECT_EQ(s.info[13], 0);  // no 2 x 2 pivot
  }
  {  // [[0, 1], [1, 0]]: no 1 x 1 pivot exists; one 2 x 2 block with eigenvalues +1 and -1.
    Triplets t;
    t.add(1, 0, 1.0);
    Ma27 s(2, t);
    ASSERT_EQ(s.factorise(), 0);
    EXPECT_EQ(s.negativeEigenvalues(), 1);
    EXPECT_EQ(s.info[13], 1);
    EXPECT_EQ(s.solve(Eigen::Vector2d(2, 3)), Eigen::Vector2d(3, 2));  // the permutation, exactly
  }
  {  // [[0, B], [B^T, 0]] (zero diagonal: 2 x 2 pivots throughout): eigenvalues +-sigma(B).
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, 6);
    A.topRightCorner(3, 3) << 1, 2, 0, 0, 1, 3, 4, 0, 1;
    A.bottomLeftCorner(3, 3) = A.topRightCorner(3, 3).transpose();
    Ma27 s(6, lowerTriplets(A));
    ASSERT_EQ(s.factorise(), 0);
    EXPECT_EQ(s.negativeEigenvalues(), 3);
    EXPECT_GT(s.info[13], 0);
  }
  for (int m : {1, 3, 5}) {  // KKT matrices: m negative eigenvalues
    const Eigen::MatrixXd K = kktMatrix(8, m, 11 + m);
    Ma27 s(8 + m, lowerTriplets(K));
    ASSERT_EQ(s.factorise(), 0);
    EXPECT_EQ(s.negativeEigenvalues(), m);
    EXPECT_EQ(negativeEigenvaluesByEigen(K), m);
  }
  {  // Given eigenvalues, a random basis.
    Eigen::VectorXd lambda(7);
    lambda << 3, -1, 2, -0.5, 1e-3, -4, 0.2;
    Ma27 s(7, lowerTriplets(withEigenvalues(lambda, 3)));
    ASSERT_EQ(s.factorise(), 0);
    EXPECT_EQ(s.negativeEigenvalues(), 3);
  }
}

// Solutions against Eigen's (LU with full pivoting). Both are backward stable, so they differ by
// about cond(A) n eps times the pivot growth: cond = 1e3 here (eigenvalues 1e-3..1 in magnitude),
// n = 12: 1e3 * 12 * 2.2e-16 = 3e-12, times a growth of at most a few tens for these matrices, so
// 1e-10 relative. And the residual |A x - b| <= 1e-13 |A| |x| (n eps = 3e-15 times growth).
TEST(DenseKktSolver, SolvesLikeEigen) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  Eigen::VectorXd lambda(12);
  lambda << 1, -1, 0.5, -0.5, 0.1, -0.1, 0.01, -0.01, 1e-3, -1e-3, 0.3, -0.7;
  const std::vector<Eigen::MatrixXd> matrices = {withEigenvalues(lambda, 1),
                                                 withEigenvalues(lambda, 2), kktMatrix(9, 3, 4)};
  for (size_t c = 0; c < matrices.size(); ++c) {
    SCOPED_TRACE(c);
    const Eigen::MatrixXd& A = matrices[c];
    const int n = static_cast<int>(A.rows());
    Ma27 s(n, lowerTriplets(A));
    ASSERT_EQ(s.factorise(), 0);
    EXPECT_EQ(s.negativeEigenvalues(), negativeEigenvaluesByEigen(A));
    const double cond =
        c < 2 ? 1e3 : (A.jacobiSvd().singularValues()(0) / A.jacobiSvd().singularValues()(n - 1));
    for (int k = 0; k < 3; ++k) {  // the same factor, several right-hand sides (Ipopt's pattern)
      Eigen::VectorXd b(n);
      for (int i = 0; i < n; ++i) b(i) = g(rng);
      const Eigen::VectorXd x = s.solve(b);
      const Eigen::VectorXd expected = A.fullPivLu().solve(b);
      EXPECT_LT((x - expected).norm(), std::max(1e3, cond) * 1e-13 * expected.norm());
      EXPECT_LT((A * x - b).norm(), 1e-13 * A.norm() * x.norm());
    }
  }
}

// Rank deficiency: INFO(1) = 3 and INFO(2) = the rank, so that Ipopt perturbs the matrix.
// The threshold is N eps ||A||_1 (dense_kkt::zeroPivotThreshold): an eigenvalue 1e-10 of a matrix
// of norm 1 is kept, one of 1e-17 (below 2 * 2.2e-16) is a zero.
TEST(DenseKktSolver, ReportsRankDeficiency) {
  {  // v v^T - w w^T, order 5: rank 2, one positive and one negative eigenvalue.
    Eigen::VectorXd v(5), w(5);
    v << 1, 2, 0, -1, 3;
    w << 0, 1, 1, 2, -1;
    Ma27 s(5, lowerTriplets(v * v.transpose() - w * w.transpose()));
    ASSERT_EQ(s.factorise(), 3);
    EXPECT_EQ(s.info[1], 2);
  }
  {  // [[1, 1], [1, 1]]: the second pivot is exactly zero.
    Ma27 s(2, lowerTriplets(Eigen::Matrix2d::Ones()));
    ASSERT_EQ(s.factorise(), 3);
    EXPECT_EQ(s.info[1], 1);
    EXPECT_EQ(s.negativeEigenvalues(), 0);
    // Solvable after all (MA27's convention when Ipopt's ma27_ignore_singularity is on): the zero
    // pivot's component is set to zero, so b in the range gives a solution, finite.
    const Eigen::VectorXd x = s.solve(Eigen::Vector2d(2, 2));
    EXPECT_TRUE(x.allFinite());
    EXPECT_LT((Eigen::Matrix2d::Ones() * x - Eigen::Vector2d(2, 2)).norm(), 1e-15);
  }
  {  // The zero matrix (NZ = 0): rank 0.
    Triplets none;
    Ma27 s(3, none);
    ASSERT_EQ(s.analysisFlag(), 0);
    ASSERT_EQ(s.factorise(), 3);
    EXPECT_EQ(s.info[1], 0);
  }
  {  // Small eigenvalues, above and below the threshold.
    Ma27 kept(2, lowerTriplets(Eigen::Vector2d(1, -1e-10).asDiagonal().toDenseMatrix()));
    EXPECT_EQ(kept.factorise(), 0);
    EXPECT_EQ(kept.negativeEigenvalues(), 1);
    Ma27 dropped(2, lowerTriplets(Eigen::Vector2d(1, -1e-17).asDiagonal().toDenseMatrix()));
    EXPECT_EQ(dropped.factorise(), 3);
    EXPECT_EQ(dropped.info[1], 1);
    EXPECT_DOUBLE_EQ(dense_kkt::zeroPivotThreshold(2, 1.0), 2 * 2.220446049250313e-16);
  }
}

// Triplets: the lower or the upper triangle or a mix, and duplicates summed, give the same matrix
// and so bit for bit the same solution (halves of a double add up exactly); indices out of range
// are reported by MA27AD (INFO(1) = 1, INFO(2) = their number) and ignored.
TEST(DenseKktSolver, TripletsInEitherTriangleWithDuplicatesSummed) {
  const Eigen::MatrixXd A = kktMatrix(5, 2, 9);
  const int n = 7;
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  Ma27 lower(n, lowerTriplets(A));
  ASSERT_EQ(lower.factorise(), 0);
  const Eigen::VectorXd expected = lower.solve(b);

  Triplets upper, mixed, duplicated;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) {
      upper.add(j, i, A(i, j));
      if ((i + j) % 2)
        mixed.add(j, i, A(i, j));
      else
        mixed.add(i, j, A(i, j));
      if (i == j) {
        duplicated.add(i, i, 0.5 * A(i, i));
        duplicated.add(i, i, 0.5 * A(i, i));
      } else {
        duplicated.add(i, j, 0.5 * A(i, j));  // one half in each triangle
        duplicated.add(j, i, 0.5 * A(i, j));
      }
    }
  for (const Triplets* t : {&upper, &mixed, &duplicated}) {
    Ma27 s(n, *t);
    ASSERT_EQ(s.analysisFlag(), 0);
    ASSERT_EQ(s.factorise(), 0);
    EXPECT_EQ(s.negativeEigenvalues(), 2);
    EXPECT_EQ(s.solve(b), expected);
  }

  Triplets stray = lowerTriplets(A);
  stray.add(n, 0, 100.0);   // row n + 1
  stray.add(2, -1, 100.0);  // column 0
  Ma27 s(n, stray);
  EXPECT_EQ(s.analysisFlag(), 1);
  EXPECT_EQ(s.info[1], 2);
  ASSERT_EQ(s.factorise(), 0);
  EXPECT_EQ(s.solve(b), expected);
}

// The refusals Ipopt's interface acts on: -3 / -4 with the LIW / LA needed in INFO(2) (Ipopt
// enlarges and calls again), -1 for N out of range (N > kMaxOrder), -2 for NZ < 0, and a
// non-finite entry; MA27CD without a factor returns NaNs.
TEST(DenseKktSolver, RefusesWhatItCannotDo) {
  const Eigen::MatrixXd A = kktMatrix(4, 1, 2);
  {
    Ma27 s(5, lowerTriplets(A));
    EXPECT_EQ(s.info[4], 15 + 25);  // NZ + N^2 reals
    EXPECT_EQ(s.info[5], 5 + 4);    // N + 4 integers
    const int la_needed = s.info[4], liw_needed = s.info[5];
    EXPECT_EQ(s.factorise(-1, 0), -4);
    EXPECT_EQ(s.info[1], la_needed);
    s.info[4] = la_needed, s.info[5] = liw_needed;
    EXPECT_EQ(s.factorise(0, -1), -3);
    EXPECT_EQ(s.info[1], liw_needed);
    s.info[4] = la_needed, s.info[5] = liw_needed;
    EXPECT_EQ(s.factorise(100, 100), 0);  // larger arrays are fine (Ipopt allocates 5x)
    EXPECT_EQ(s.negativeEigenvalues(), 1);
  }
  {
    Triplets t;
    t.add(0, 0, 1.0);
    Ma27 s(dense_kkt::kMaxOrder + 1, t);
    EXPECT_EQ(s.analysisFlag(), -1);
    EXPECT_EQ(s.info[1], dense_kkt::kMaxOrder + 1);
  }
  {
    Triplets t = lowerTriplets(A);
    t.values[3] = std::nan("");
    Ma27 s(5, t);
    EXPECT_EQ(s.factorise(), dense_kkt::kNonFiniteEntry);
    EXPECT_EQ(s.info[1], 4);  // the 1-based entry
  }
  {
    Ma27 s(5, lowerTriplets(A));
    s.la = s.info[4], s.liw = s.info[5];
    s.a.assign(s.la, 0.0);
    s.iw.assign(s.liw, 0);  // never factorised
    EXPECT_TRUE(s.solve(Eigen::VectorXd::Ones(5)).array().isNaN().all());
  }
}

namespace {

// Hock-Schittkowski problem 71 (Ipopt's own example): min x1 x4 (x1 + x2 + x3) + x3 s.t.
// x1 x2 x3 x4 >= 25, |x|^2 = 40, 1 <= x <= 5; an inequality, an equality and active bounds.
class Hs071 : public NlpProblem {
 public:
  int numVariables() const override { return 4; }
  int numConstraints() const override { return 2; }
  void bounds(Eigen::VectorXd& xl, Eigen::VectorXd& xu, Eigen::VectorXd& gl,
              Eigen::VectorXd& gu) const override {
    xl = Eigen::Vector4d::Constant(1.0), xu = Eigen::Vector4d::Constant(5.0);
    gl = Eigen::Vector2d(25.0, 40.0), gu = Eigen::Vector2d(2e19, 40.0);
  }
  double objective(const Eigen::VectorXd& x) const override {
    return x(0) * x(3) * (x(0) + x(1) + x(2)) + x(2);
  }
  Eigen::VectorXd objectiveGradient(const Eigen::VectorXd& x) const override {
    return Eigen::Vector4d(x(3) * (2 * x(0) + x(1) + x(2)), x(0) * x(3), x(0) * x(3) + 1,
                           x(0) * (x(0) + x(1) + x(2)));
  }
  Eigen::VectorXd constraints(const Eigen::VectorXd& x) const override {
    return Eigen::Vector2d(x.prod(), x.squaredNorm());
  }
  Eigen::MatrixXd constraintJacobian(const Eigen::VectorXd& x) const override {
    Eigen::MatrixXd J(2, 4);
    J << x(1) * x(2) * x(3), x(0) * x(2) * x(3), x(0) * x(1) * x(3), x(0) * x(1) * x(2),
        2 * x.transpose();
    return J;
  }
};

}  // namespace

// Inside Ipopt: the dense solver is really called (its counters move; not with mumps), and both
// solvers reach HS071's known optimum (1, 4.7430, 3.8211, 1.3794), f = 17.014017: to 1e-6, as
// Ipopt's tol 1e-8 on the KKT error allows for this well-conditioned optimum.
TEST(DenseKktSolver, IpoptSolvesHs071LikeWithMumps) {
  const Eigen::Vector4d known(1.0, 4.74299963, 3.82114998, 1.37940829);
  IpoptSettings dense, mumps;
  dense.linear_solver = "dense";
  mumps.linear_solver = "mumps";
  const Eigen::Vector4d x0(1.0, 5.0, 5.0, 1.0);

  const dense_kkt::Counters before = dense_kkt::counters();
  const NlpSolution d = solveWithIpopt(Hs071(), x0, dense);
  const dense_kkt::Counters between = dense_kkt::counters();
  const NlpSolution m = solveWithIpopt(Hs071(), x0, mumps);
  const dense_kkt::Counters after = dense_kkt::counters();

  ASSERT_TRUE(d.converged) << d.status;
  ASSERT_TRUE(m.converged) << m.status;
  EXPECT_LT((d.x - known).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((m.x - known).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(d.objective, 17.0140173, 1e-6);
  EXPECT_LT((d.x - m.x).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_GE(between.factorisations - before.factorisations,
            d.iterations);  // one per iteration at least
  EXPECT_GE(between.solves - before.solves, d.iterations);
  EXPECT_EQ(after.factorisations, between.factorisations);
  EXPECT_EQ(after.solves, between.solves);

  IpoptSettings unknown;
  unknown.linear_solver = "ma57";
  const NlpSolution u = solveWithIpopt(Hs071(), x0, unknown);
  EXPECT_FALSE(u.converged);
  EXPECT_NE(u.status.find("linear_solver"), std::string::npos) << u.status;
}

namespace {

// min sum (x_i - i / n)^2 over n variables, no constraints: the minimiser is known exactly.
class Separable : public NlpProblem {
 public:
  explicit Separable(int n) : n_(n) {}
  int numVariables() const override { return n_; }
  int numConstraints() const override { return 0; }
  void bounds(Eigen::VectorXd& xl, Eigen::VectorXd& xu, Eigen::VectorXd& gl,
              Eigen::VectorXd& gu) const override {
    xl = Eigen::VectorXd::Constant(n_, -10.0), xu = Eigen::VectorXd::Constant(n_, 10.0);
    gl.resize(0), gu.resize(0);
  }
  double objective(const Eigen::VectorXd& x) const override { return (x - target()).squaredNorm(); }
  Eigen::VectorXd objectiveGradient(const Eigen::VectorXd& x) const override {
    return 2 * (x - target());
  }
  Eigen::VectorXd constraints(const Eigen::VectorXd&) const override { return Eigen::VectorXd(0); }
  Eigen::MatrixXd constraintJacobian(const Eigen::VectorXd&) const override {
    return Eigen::MatrixXd(0, n_);
  }
  Eigen::VectorXd target() const { return Eigen::VectorXd::LinSpaced(n_, 0.0, 1.0); }

 private:
  int n_;
};

}  // namespace

// A problem whose KKT system could exceed kMaxOrder goes to MUMPS even when "dense" is asked for
// (the dense solver is not called), and is solved (1e-6: Ipopt's tol 1e-8).
TEST(DenseKktSolver, LargerProblemsGoToMumps) {
  const Separable p(dense_kkt::kMaxOrder);
  const dense_kkt::Counters before = dense_kkt::counters();
  const NlpSolution s =
      solveWithIpopt(p, Eigen::VectorXd::Zero(dense_kkt::kMaxOrder), IpoptSettings());
  EXPECT_EQ(dense_kkt::counters().factorisations, before.factorisations);
  ASSERT_TRUE(s.converged) << s.status;
  EXPECT_LT((s.x - p.target()).cwiseAbs().maxCoeff(), 1e-6);
}

// The planner with either solver: Table 3.1's case (goal [1, 0.3, 0], N = 6) reaches the goal and
// the two plans agree. Their final times to 1e-6 s and angles to 1e-5 rad: both are Ipopt solutions
// to tol 1e-8 of the same problem; the solvers' rounding differs, not the iterates' path.
TEST(DenseKktSolver, PlannerAgreesWithMumps) {
  const Body box = Body::fromYamlFile(std::string(POINT_PUSH_SOURCE_DIR) + "/config/box.yaml");
  PlanRequest r;
  r.goal = Eigen::Vector3d(1.0, 0.3, 0.0);
  r.task.segments = 6;
  PlannerOptions dense_options, mumps_options;
  dense_options.linear_solver = "dense";
  mumps_options.linear_solver = "mumps";
  const PlanResult d = PushPlanner(box, dense_options).plan(r);
  const PlanResult m = PushPlanner(box, mumps_options).plan(r);
  ASSERT_TRUE(d.success) << d.message;
  ASSERT_TRUE(m.success) << m.message;
  EXPECT_NEAR(d.final_time, m.final_time, 1e-6);
  for (int k = 0; k < r.task.segments; ++k) EXPECT_NEAR(d.angles[k], m.angles[k], 1e-5) << k;
  EXPECT_LT(d.terminal_error.head<2>().norm(), 1e-3);
  EXPECT_LT(std::abs(d.terminal_error(2)), 1e-3);

  PlannerOptions bad;
  bad.linear_solver = "ma27";
  EXPECT_THROW(PushPlanner(box, bad), PlanningError);
}
