// `point_push reproduce control`: the thesis's closed-loop studies (ch. 4, Sec. 4.3) on the
// fixed-contact model: the feedback law against the open-loop optimal plan from the thesis's two
// start poses, undisturbed (Figs. 4.1-4.4), with Gaussian support friction (Figs. 4.5-4.7), a
// temporary (Figs. 4.8-4.11) and a sustained (Figs. 4.12-4.15) disturbance on one side.
#include <cmath>
#include <iostream>
#include <limits>
#include <optional>
#include <random>
#include <sstream>

#include "cli.h"
#include "commands.h"
#include "point_push/control/adaptive_law.h"
#include "point_push/control/closed_loop.h"
#include "point_push/control/open_loop_law.h"
#include "point_push/control/push_controller.h"
#include "point_push/control/replanning_law.h"
#include "point_push/control/table_builder.h"
#include "point_push/control/table_law.h"
#include "point_push/planning/nelder_mead.h"
#include "point_push/planning/push_planner.h"

namespace point_push {
namespace cli {
namespace {

struct Study {
  std::string start_label;
  Eigen::Vector3d start;
  PlanResult plan;  // the open-loop optimal plan from the start (nominal model)
};

Body withFriction(const Body& b, const std::vector<double>& mu) {
  std::vector<SupportSpec> s = b.supportSpecs();
  for (size_t i = 0; i < s.size(); ++i) s[i].mu = mu[i];
  return b.withSupports(s);
}

std::string errorRow(const ClosedLoopRun& r) {
  return std::string(r.reached ? "1" : "0") + ',' + csvNumber(r.final_error(0), 6) + ',' +
         csvNumber(r.final_error(1), 6) + ',' + csvNumber(r.final_error(2), 6) + ',' +
         csvNumber(r.final_error.head<2>().norm(), 6) + ',' + std::to_string(r.left_table);
}

// A bound from the other side, beyond the thesis: the best open-loop plan found *knowing* the
// disturbance (what no feedback on the nominal model can know). Nelder-Mead (3 restarts, 3000
// evaluations each) over 12 pushing angles and the final time (<= 30 s, as the table's plans),
// minimising the weighted terminal error (heading weighted by the contact's lever arm, 0.15 m/rad)
// of the run under the disturbance, from the nominal optimal plan. A local search: a miss it
// reports is the best it found, not a proof that none exists.
ClosedLoopRun informedPlan(const Body& box, const Eigen::Vector3d& start,
                           const PushControllerParams& p,
                           const std::vector<FrictionDisturbance>& d) {
  constexpr int kSegments = 12;
  PlanRequest r;
  r.start = start;
  r.task = p.task;
  r.task.segments = kSegments;
  const PlanResult nominal = PushPlanner(box).plan(r);
  Eigen::VectorXd z(kSegments + 1);
  for (int k = 0; k < kSegments; ++k) z(k) = nominal.angles.empty() ? 0.0 : nominal.angles[k];
  z(kSegments) = nominal.success ? nominal.final_time : 15.0;
  PushControllerParams exact = p;  // no stop at the goal tolerance: the error at t_f is the cost
  exact.goal_position_tolerance = exact.goal_angle_tolerance = 1e-12;
  auto cost = [&](const Eigen::VectorXd& x) {
    const std::vector<double> a(x.data(), x.data() + kSegments);
    const ClosedLoopRun run =
        runClosedLoop(box, start, Eigen::Vector3d::Zero(), exact, d,
                      OpenLoopLaw(a, x(kSegments), exact, Eigen::Vector3d::Zero()), x(kSegments));
    if (run.trajectory.empty()) return std::numeric_limits<double>::infinity();
    const auto& q = run.trajectory.back();
    return Eigen::Vector3d(q(1), q(2), 0.15 * std::remainder(q(3), 2 * M_PI)).norm();
  };
  Eigen::VectorXd lo(kSegments + 1), hi(kSegments + 1);
  lo.head(kSegments).setConstant(-p.task.max_angle);
  hi.head(kSegments).setConstant(p.task.max_angle);
  lo(kSegments) = 1.0;
  hi(kSegments) = 30.0;
  NelderMeadOptions o;
  o.max_evaluations = 3000;
  for (int restart = 0; restart < 3; ++restart) z = nelderMead(cost, z, o, &lo, &hi).x;
  const std::vector<double> a(z.data(), z.data() + kSegments);
  return runClosedLoop(box, start, Eigen::Vector3d::Zero(), p, d,
                       OpenLoopLaw(a, z(kSegments), p, Eigen::Vector3d::Zero()),
                       z(kSegments) + 5.0);
}

}  // namespace

int reproduceControl(const std::string& dir, const std::string& table_file, bool comparisons,
                     bool plots) {
  const Body box = Body::thesisBox();
  PushControllerParams p;
  FeedbackTable table = [&] {
    if (!table_file.empty()) return FeedbackTable::load(table_file);
    std::cerr << "[0/4] building the default table (thesis grid, about 40 s)\n";
    const PushTask task;  // the thesis's: 0.1 m/s, 0.45 rad, 6 segments
    PlannerOptions po;
    po.max_final_time = 30.0;
    const TableGrid grid;
    const TableBuild b = buildTable(box, task, grid, po, 0, [](int done, int total) {
      std::cerr << "\r  " << done << "/" << total << " plans" << std::flush;
    });
    std::cerr << "\n  " << b.solved << " solved, " << b.failed.size() << " not\n";
    const TableInfo info = tableInfo(box, task, grid, b);
    FeedbackTable t(b.samples, info);
    t.save(dir + "/default.table");
    return t;
  }();
  table.checkBuiltFor(box);
  p.task = table.info().task;  // every law below runs the table's task

  std::vector<Study> studies = {{"A [-0.9, 0.3, 0]", {-0.9, 0.3, 0.0}, {}},
                                {"B [-0.9, -0.7, 0.5]", {-0.9, -0.7, 0.5}, {}}};
  const PushPlanner planner(box);
  PlannerOptions replan_options;
  replan_options.max_final_time = 30.0;  // as the table's plans: no loops around the goal
  const PushPlanner replanner(box, replan_options);
  for (auto& s : studies) {
    PlanRequest r;
    r.start = s.start;
    r.task = p.task;
    s.plan = planner.plan(r);
    if (!s.plan.success)
      throw UsageError("no open-loop plan from " + s.start_label + ": " + s.plan.message);
  }
  const double max_time = 60.0;
  // Beyond the thesis: the adaptive law (push_controller.h), which may loop around the goal; a
  // loop takes about 45 s more, so its runs get 120 s and are not cut off past the goal.
  auto adaptive = [&](const Body& truth, const Eigen::Vector3d& start,
                      const std::vector<FrictionDisturbance>& d) {
    return runClosedLoop(
        truth, start, Eigen::Vector3d::Zero(), p, d,
        AdaptiveLaw(replanner, p, Eigen::Vector3d::Zero(), p.task.segments, {}, &table), 120.0,
        0.05, std::numeric_limits<double>::infinity());
  };

  std::cerr << "[1/4] Figs. 4.1-4.4: optimizer against the feedback law\n";
  {
    AtomicFile f(dir + "/fig4_1_4.csv");
    f.stream() << "start,mode,t,x,y,theta,phi\n";
    for (const auto& s : studies) {
      const ClosedLoopRun fb = runClosedLoop(box, s.start, Eigen::Vector3d::Zero(), p, {},
                                             TableLaw(table, p, Eigen::Vector3d::Zero()), max_time);
      const ClosedLoopRun ol = runClosedLoop(
          box, s.start, Eigen::Vector3d::Zero(), p, {},
          OpenLoopLaw(s.plan.angles, s.plan.final_time, p, Eigen::Vector3d::Zero()), max_time);
      for (const auto& [mode, run] :
           {std::pair<const char*, const ClosedLoopRun*>{"feedback", &fb}, {"optimizer", &ol}})
        for (const auto& q : run->trajectory)
          f.stream() << '"' << s.start_label << "\"," << mode << ',' << csvNumber(q(0), 6) << ','
                     << csvNumber(q(1), 6) << ',' << csvNumber(q(2), 6) << ',' << csvNumber(q(3), 6)
                     << ',' << csvNumber(q(4), 6) << '\n';
    }
    f.commit();
  }

  std::cerr << "[2/4] Figs. 4.5-4.7: Gaussian support friction (20 draws per level, seed 42)\n";
  {
    AtomicFile f(dir + "/fig4_5_7.csv");
    f.stream() << "start,sigma,draw,mode,reached,dx,dy,dtheta,distance,left_table\n";
    std::mt19937 rng(42);
    for (double sigma : {0.03, 0.06, 0.09})
      for (int k = 0; k < 20; ++k) {
        std::normal_distribution<double> mu(0.3, sigma);
        std::vector<double> m;
        for (size_t i = 0; i < box.supports().size(); ++i) m.push_back(std::max(0.01, mu(rng)));
        const Body varied = withFriction(box, m);
        for (const auto& s : studies) {
          const ClosedLoopRun fb =
              runClosedLoop(varied, s.start, Eigen::Vector3d::Zero(), p, {},
                            TableLaw(table, p, Eigen::Vector3d::Zero()), max_time);
          const ClosedLoopRun ol = runClosedLoop(
              varied, s.start, Eigen::Vector3d::Zero(), p, {},
              OpenLoopLaw(s.plan.angles, s.plan.final_time, p, Eigen::Vector3d::Zero()), max_time);
          f.stream() << '"' << s.start_label << "\"," << sigma << ',' << k << ",feedback,"
                     << errorRow(fb) << '\n';
          f.stream() << '"' << s.start_label << "\"," << sigma << ',' << k << ",open-loop,"
                     << errorRow(ol) << '\n';
          if (comparisons)
            f.stream() << '"' << s.start_label << "\"," << sigma << ',' << k << ",adaptive,"
                       << errorRow(adaptive(varied, s.start, {})) << '\n';
        }
        if (comparisons)
          std::cerr << "\r  sigma " << sigma << ": " << k + 1 << "/20 draws" << std::flush;
      }
    if (comparisons) std::cerr << "\n";
    f.commit();
  }

  // One side: the two supports at +y (config/box.yaml's first two).
  auto disturbanceStudy = [&](const std::string& file, const std::vector<double>& levels, double t0,
                              double t1) {
    AtomicFile f(dir + "/" + file + ".csv");
    f.stream() << "start,level,mode,reached,dx,dy,dtheta,distance,left_table\n";
    // The adaptive law's paths, for a figure of their own (it may loop around the goal).
    std::optional<AtomicFile> paths;
    if (comparisons) {
      paths.emplace(dir + "/" + file + "_adaptive.csv");
      paths->stream() << "start,level,t,x,y,theta,phi\n";
    }
    for (double level : levels) {
      const std::vector<FrictionDisturbance> d = {{0, 1.0 + level, t0, t1},
                                                  {1, 1.0 + level, t0, t1}};
      for (const auto& s : studies) {
        const ClosedLoopRun fb =
            runClosedLoop(box, s.start, Eigen::Vector3d::Zero(), p, d,
                          TableLaw(table, p, Eigen::Vector3d::Zero()), max_time);
        const ClosedLoopRun ol = runClosedLoop(
            box, s.start, Eigen::Vector3d::Zero(), p, d,
            OpenLoopLaw(s.plan.angles, s.plan.final_time, p, Eigen::Vector3d::Zero()), max_time);
        f.stream() << '"' << s.start_label << "\"," << level << ",feedback," << errorRow(fb)
                   << '\n';
        f.stream() << '"' << s.start_label << "\"," << level << ",open-loop," << errorRow(ol)
                   << '\n';
        if (!comparisons) continue;
        const ClosedLoopRun ad = adaptive(box, s.start, d);
        f.stream() << '"' << s.start_label << "\"," << level << ",adaptive," << errorRow(ad)
                   << '\n';
        for (const auto& q : ad.trajectory)
          paths->stream() << '"' << s.start_label << "\"," << level << ',' << csvNumber(q(0), 6)
                          << ',' << csvNumber(q(1), 6) << ',' << csvNumber(q(2), 6) << ','
                          << csvNumber(q(3), 6) << ',' << csvNumber(q(4), 6) << '\n';
        // Beyond the thesis: the optimizer itself as the feedback (replanned every 0.25 s, no
        // loops, as the table), to separate what the table's interpolation loses from what no
        // pose feedback on the nominal model can recover.
        const ClosedLoopRun rp = runClosedLoop(
            box, s.start, Eigen::Vector3d::Zero(), p, d,
            ReplanningLaw(replanner, p, Eigen::Vector3d::Zero(), p.task.segments, 0.25), max_time);
        f.stream() << '"' << s.start_label << "\"," << level << ",replanned," << errorRow(rp)
                   << '\n';
        f.stream() << '"' << s.start_label << "\"," << level << ",informed-plan,"
                   << errorRow(informedPlan(box, s.start, p, d)) << '\n';
      }
    }
    f.commit();
    if (paths) paths->commit();
  };
  std::cerr << "[3/4] Figs. 4.8-4.11: temporary disturbance 0-100 % on one side, 2-6 s\n";
  disturbanceStudy("fig4_8_11", {0.0, 0.25, 0.5, 0.75, 1.0}, 2.0, 6.0);
  std::cerr << "[4/4] Figs. 4.12-4.15: sustained disturbance 0-50 % on one side\n";
  disturbanceStudy("fig4_12_15", {0.0, 0.1, 0.2, 0.3, 0.4, 0.5}, 0.0,
                   std::numeric_limits<double>::infinity());
  if (!plots) return 0;
  if (!runPlotScript("plot_control.py", dir)) return 1;
  std::cerr << "figures: " << dir << "/fig4_*.png, errors: " << dir << "/control_errors.md\n";
  return 0;
}

}  // namespace cli
}  // namespace point_push
