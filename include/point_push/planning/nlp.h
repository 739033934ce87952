// A small nonlinear-programming interface between our problems and the solver (the ifopt habit:
// problems know nothing of Ipopt; the adapter adds no behaviour). Dense: our problems have a few
// tens of variables.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <chrono>
#include <string>

namespace point_push {

///   min f(x)  s.t.  g_lo <= g(x) <= g_hi,  x_lo <= x <= x_hi, with exact first derivatives.
class NlpProblem {
 public:
  virtual ~NlpProblem() = default;
  virtual int numVariables() const = 0;
  virtual int numConstraints() const = 0;
  virtual void bounds(Eigen::VectorXd& x_lo, Eigen::VectorXd& x_hi, Eigen::VectorXd& g_lo,
                      Eigen::VectorXd& g_hi) const = 0;
  virtual double objective(const Eigen::VectorXd& x) const = 0;
  virtual Eigen::VectorXd objectiveGradient(const Eigen::VectorXd& x) const = 0;
  virtual Eigen::VectorXd constraints(const Eigen::VectorXd& x) const = 0;
  /// Dense numConstraints() x numVariables() Jacobian of constraints().
  virtual Eigen::MatrixXd constraintJacobian(const Eigen::VectorXd& x) const = 0;
};

/// Ipopt settings used by the planner, with their defaults in this one place.
struct IpoptSettings {
  double tol = 1e-8;              ///< Ipopt `tol`: overall optimality tolerance
  double constr_viol_tol = 1e-8;  ///< Ipopt `constr_viol_tol` [m, rad]: far below 1 mm / 1 mrad
  int max_iter = 300;             ///< Ipopt `max_iter`
  int print_level = 0;            ///< Ipopt `print_level` (0: silent; 5: Ipopt's usual output)
  /// Ipopt `hessian_approximation`: our problems give first derivatives only, so L-BFGS.
  std::string hessian_approximation = "limited-memory";
  /// Ipopt `mu_strategy`. "monotone" (Fiacco-McCormick) needs one linear solve per iteration where
  /// the adaptive quality-function oracle needs several; for these tiny dense problems each MUMPS
  /// call costs more than the arithmetic, so monotone is about twice as fast here (measured with
  /// MUMPS, before the dense solver).
  std::string mu_strategy = "monotone";
  /// The linear solver for Ipopt's KKT systems: "dense" or "mumps".
  /// "dense": our dense Bunch-Kaufman LDL^T (LAPACK dsytf2/dsytrs,
  /// src/planning/dense_kkt_solver.h), which the adapter hands to Ipopt through Ipopt's MA27 hook
  /// (LSL_setMA27, Ipopt option linear_solver = ma27) — it is not HSL's MA27, and ignores Ipopt's
  /// ma27_* options. For these systems (order 10-60) MUMPS's fixed cost per call exceeds the
  /// arithmetic: perf put 32 % of a plan (N = 6) in MUMPS's set-up for a system of order 14; the
  /// same iterates take 4.4 ms instead of 6.2 ms (planner_bench, README). A problem whose KKT
  /// system could exceed dense_kkt::kMaxOrder = 400 is given to MUMPS instead. "mumps": Debian's
  /// Ipopt's own sparse solver (MUMPS 5.5, sequential).
  std::string linear_solver = "dense";
  /// Ipopt `mumps_mem_percent` (linear_solver "mumps" only): MUMPS's extra workspace [%]. Ipopt's
  /// 1000 % makes MUMPS allocate and clear far more memory than these tiny dense systems need,
  /// which costs more than factorising them: 10 % halves the solve time here.
  int mumps_mem_percent = 10;
  /// Ipopt `limited_memory_max_history` (Ipopt: 6): each stored L-BFGS pair adds linear solves per
  /// iteration; with 2 the thesis cases converge in as many iterations, 25 % faster.
  int limited_memory_max_history = 2;
  /// Ipopt `limited_memory_aug_solver`. Ipopt's "sherman-morrison" adds the L-BFGS low-rank
  /// update by extra back-solves per iteration, and every MUMPS 5.5 solve call spends most of its
  /// time in dmumps_compute_memory_save (callgrind: 35 % of a whole plan); "extended" puts the
  /// update into the augmented system instead: one factorisation, one solve. Same iterates here,
  /// 28 % faster (planner_bench, N = 6: 8.9 -> 6.5 ms).
  std::string limited_memory_aug_solver = "extended";
  /// Ipopt `min_refinement_steps` (iterative refinement of every linear solve; 0 lets Ipopt skip it
  /// when the residual is already small).
  int min_refinement_steps = 0;
  /// Ipopt `mu_init`, `bound_push`, `bound_frac`: Ipopt's defaults (0.1, 0.01, 0.01) move the start
  /// well inside the bounds and far from the central path's end; a warm start from a nearby
  /// solution should not be moved: warmStart() lowers them.
  double mu_init = 0.1;
  double bound_push = 0.01;
  double bound_frac = 0.01;
  /// Wall-clock time after which the solve stops (checked after every Ipopt iteration, in
  /// intermediate_callback), and a flag another thread may set to stop it (checked there too);
  /// either ends the solve with NlpSolution::stopped. Not Ipopt's max_cpu_time: Ipopt 3.11
  /// measures the process's CPU time (getrusage), which concurrent solves in other threads use up.
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  const std::atomic<bool>* cancel = nullptr;
  /// The same settings for starting at (or next to) a solution.
  IpoptSettings warmStart() const {
    IpoptSettings w = *this;
    w.mu_init = 1e-6;
    w.bound_push = w.bound_frac = 1e-8;
    return w;
  }
};

struct NlpSolution {
  bool converged = false;  ///< Ipopt returned Solve_Succeeded or Solved_To_Acceptable_Level
  bool stopped = false;    ///< stopped by IpoptSettings::deadline or cancel
  std::string status;      ///< Ipopt's return status, in words
  Eigen::VectorXd x;       ///< the final iterate (also when not converged)
  double objective = 0.0;
  int iterations = 0;
};

/// Solves with Ipopt from x0 (clipped into the bounds by Ipopt).
NlpSolution solveWithIpopt(const NlpProblem& problem, const Eigen::VectorXd& x0,
                           const IpoptSettings& settings);

}  // namespace point_push
