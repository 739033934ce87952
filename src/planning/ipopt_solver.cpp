// The one place that includes Ipopt: a TNLP that forwards to an NlpProblem, adding no behaviour,
// and the registration of our dense KKT solver behind Ipopt's MA27 hook.
#include <HSLLoader.h>

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <cstring>
#include <mutex>
#include <type_traits>

#include "dense_kkt_solver.h"
#include "point_push/planning/nlp.h"

namespace point_push {
namespace {

using Ipopt::Index;
using Ipopt::Number;

class TnlpAdapter : public Ipopt::TNLP {
 public:
  TnlpAdapter(const NlpProblem& p, const Eigen::VectorXd& x0, const IpoptSettings& s,
              NlpSolution& out)
      : p_(p), x0_(x0), deadline_(s.deadline), cancel_(s.cancel), out_(out) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& style) override {
    n = p_.numVariables();
    m = p_.numConstraints();
    nnz_jac_g = n * m;  // dense
    nnz_h_lag = 0;      // limited-memory Hessian
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    Eigen::VectorXd xl, xu, gl, gu;
    p_.bounds(xl, xu, gl, gu);
    Eigen::Map<Eigen::VectorXd>(x_l, n) = xl;
    Eigen::Map<Eigen::VectorXd>(x_u, n) = xu;
    Eigen::Map<Eigen::VectorXd>(g_l, m) = gl;
    Eigen::Map<Eigen::VectorXd>(g_u, m) = gu;
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (init_z || init_lambda || !init_x) return false;
    Eigen::Map<Eigen::VectorXd>(x, n) = x0_;
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& obj) override {
    if (expired()) return false;
    obj = p_.objective(Eigen::Map<const Eigen::VectorXd>(x, n));
    return std::isfinite(obj);
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    if (expired()) return false;
    Eigen::Map<Eigen::VectorXd>(grad, n) =
        p_.objectiveGradient(Eigen::Map<const Eigen::VectorXd>(x, n));
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    if (expired()) return false;
    if (m == 0) return true;
    const Eigen::VectorXd v = p_.constraints(Eigen::Map<const Eigen::VectorXd>(x, n));
    Eigen::Map<Eigen::VectorXd>(g, m) = v;
    return v.allFinite();
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* rows, Index* cols,
                  Number* values) override {
    if (values == nullptr) {
      for (Index i = 0, k = 0; i < m; ++i)
        for (Index j = 0; j < n; ++j, ++k) rows[k] = i, cols[k] = j;
      return true;
    }
    if (m == 0) return true;
    if (expired()) return false;
    const Eigen::MatrixXd J = p_.constraintJacobian(Eigen::Map<const Eigen::VectorXd>(x, n));
    for (Index i = 0, k = 0; i < m; ++i)
      for (Index j = 0; j < n; ++j, ++k) values[k] = J(i, j);
    return true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number,
                             Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    out_.iterations = iter;
    return !expired();  // false: Ipopt stops with User_Requested_Stop
  }

  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number obj,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    out_.x = Eigen::Map<const Eigen::VectorXd>(x, n);
    out_.objective = obj;
    out_.converged = status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT;
  }

 private:
  // The deadline or the cancel flag has come: checked after every iteration and, since one
  // iteration's line search or restoration phase may evaluate many trial points, before every
  // evaluation too (a failed evaluation makes Ipopt back off, and then stop at the callback).
  bool expired() {
    out_.stopped = out_.stopped ||
                   (cancel_ != nullptr && cancel_->load(std::memory_order_relaxed)) ||
                   std::chrono::steady_clock::now() >= deadline_;
    return out_.stopped;
  }

  const NlpProblem& p_;
  Eigen::VectorXd x0_;
  std::chrono::steady_clock::time_point deadline_;
  const std::atomic<bool>* cancel_;
  NlpSolution& out_;
};

const char* statusText(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return "solve succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "solved to acceptable level";
    case Ipopt::Infeasible_Problem_Detected:
      return "infeasible problem detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "search direction became too small";
    case Ipopt::Diverging_Iterates:
      return "diverging iterates";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "maximum iterations exceeded";
    case Ipopt::Restoration_Failed:
      return "restoration failed";
    case Ipopt::Error_In_Step_Computation:
      return "error in step computation";
    case Ipopt::Invalid_Number_Detected:
      return "invalid number detected";
    case Ipopt::User_Requested_Stop:
      return "stopped (deadline or cancel)";
    default:
      return "solver error";
  }
}

// Ipopt 3.11's MA27 interface (Ma27TSolverInterface) calls ma27id_ ... ma27cd_, which Debian's
// libipopt (built without HSL) forwards to the function pointers that LSL_setMA27 sets; once they
// are set, AlgorithmBuilder's LSL_isMA27available() holds and it never tries to load libhsl.so.
// The pointers are process-wide, so set once.
static_assert(std::is_same<ipfint, int>::value,
              "dense_kkt's MA27 routines take int for Fortran INTEGER");
void registerDenseKktSolver() {
  static std::once_flag once;
  std::call_once(once, [] {
    LSL_setMA27(&dense_kkt::ma27ad, &dense_kkt::ma27bd, &dense_kkt::ma27cd, &dense_kkt::ma27id);
  });
}

// Ipopt 3.11's MUMPS interface counts its instances in a static (instancecount_mpi) and calls
// MPI_Init / MPI_Finalize (Debian's sequential MUMPS: its MPI stand-in) when it is built and
// destroyed, unguarded: solves that build or may destroy one take turns. The dense solver works
// only on its arguments, so dense solves run concurrently.
std::mutex& mumpsMutex() {
  static std::mutex m;
  return m;
}

// An upper bound on the order of Ipopt's augmented system: x, a slack per inequality, a
// multiplier per constraint, and for L-BFGS with limited_memory_aug_solver "extended" the low-rank
// update's 2 x history columns (LowRankSSAugSystemSolver, BFGS).
int kktOrderBound(const NlpProblem& p, const IpoptSettings& s) {
  return p.numVariables() + 2 * p.numConstraints() + 2 * s.limited_memory_max_history;
}

}  // namespace

NlpSolution solveWithIpopt(const NlpProblem& problem, const Eigen::VectorXd& x0,
                           const IpoptSettings& s) {
  NlpSolution out;
  out.x = x0;
  // One application per thread, reused: creating one registers Ipopt's several hundred options,
  // which costs about as much as a whole small solve. Every option we use is set again below.
  thread_local Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  if (s.linear_solver != "dense" && s.linear_solver != "mumps") {
    out.status = "unknown linear_solver \"" + s.linear_solver + "\" (dense or mumps)";
    return out;
  }
  const bool dense =
      s.linear_solver == "dense" && kktOrderBound(problem, s) <= dense_kkt::kMaxOrder;
  if (dense) registerDenseKktSolver();
  app->Options()->SetStringValue("linear_solver", dense ? "ma27" : "mumps");
  // No scaling of the KKT system, MUMPS's default. With ma27 Ipopt uses the registered default,
  // which is HSL's MC19 in an Ipopt built with HSL (then loaded from libhsl.so, absent here);
  // Debian's is "none" already, set anyway so that the dense solver never depends on it.
  app->Options()->SetStringValue("linear_system_scaling", "none");
  app->Options()->SetNumericValue("tol", s.tol);
  app->Options()->SetNumericValue("constr_viol_tol", s.constr_viol_tol);
  app->Options()->SetIntegerValue("max_iter", s.max_iter);
  app->Options()->SetIntegerValue("print_level", s.print_level);
  app->Options()->SetStringValue("hessian_approximation", s.hessian_approximation);
  app->Options()->SetStringValue("mu_strategy", s.mu_strategy);
  app->Options()->SetIntegerValue("mumps_mem_percent", s.mumps_mem_percent);
  app->Options()->SetIntegerValue("limited_memory_max_history", s.limited_memory_max_history);
  app->Options()->SetIntegerValue("min_refinement_steps", s.min_refinement_steps);
  app->Options()->SetStringValue("limited_memory_aug_solver", s.limited_memory_aug_solver);
  app->Options()->SetNumericValue("mu_init", s.mu_init);
  app->Options()->SetNumericValue("bound_push", s.bound_push);
  app->Options()->SetNumericValue("bound_frac", s.bound_frac);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    out.status = "Ipopt failed to initialise";
    return out;
  }
  Ipopt::SmartPtr<Ipopt::TNLP> nlp = new TnlpAdapter(problem, x0, s, out);
  // The application keeps its last algorithm (with its linear solver) until the next solve
  // replaces it: a dense solve after a MUMPS one in this thread destroys a MUMPS interface.
  thread_local bool holds_mumps = false;
  std::unique_lock<std::mutex> mumps_turn(mumpsMutex(), std::defer_lock);
  if (!dense || holds_mumps) mumps_turn.lock();
  holds_mumps = !dense;
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  out.status = statusText(status);
  out.converged = out.converged &&
                  (status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level);
  return out;
}

}  // namespace point_push
