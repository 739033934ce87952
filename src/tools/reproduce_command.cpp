// point_push reproduce case-study-1: the thesis's Figs. 2.19-2.26 recomputed with the corrected
// dynamic model, as CSV files plus PNG plots drawn by scripts/plot_case_study.py.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <sstream>

#include "cli.h"
#include "commands.h"
#include "point_push/mechanics/integrators.h"
#include "point_push/mechanics/point_contact_model.h"
#include "point_push/mechanics/quasi_static_model.h"
#include "point_push/mechanics/steady_state.h"

#ifndef POINT_PUSH_SCRIPTS_DIR
#define POINT_PUSH_SCRIPTS_DIR "scripts"
#endif

namespace point_push {
namespace cli {
namespace {

const char* kReproduceHelp =
    "usage: point_push reproduce case-study-1 --out DIR [--no-plots]\n"
    "       point_push reproduce curved-fence --out DIR [--no-plots]\n"
    "       point_push reproduce planning --out DIR [--no-plots]\n"
    "       point_push reproduce control --out DIR [--table T.table] [--table-law-only] "
    "[--no-plots]\n"
    "\n"
    "Recomputes the thesis's case study 1 (Sec. 2.4, Figs. 2.19-2.26) with the corrected dynamic\n"
    "model: steady angular velocity against pushing speed, dynamic and quasi-static, for the "
    "default\n"
    "box (Table 2.2) and its mass, floor friction, inertia and support-pattern variations, and "
    "the\n"
    "transients. Pushing contact at (-0.15, 0) m, pushing angle 0.5 rad in the body frame (the "
    "thesis\n"
    "does not print its angle; 0.5 rad puts the pushing line outside the smallest support "
    "pattern,\n"
    "the case Sec. 2.4.5 discusses). Writes fig2_19.csv .. fig2_26.csv and, unless --no-plots, "
    "the\n"
    "PNGs next to them (python3-matplotlib; set POINT_PUSH_SCRIPTS_DIR to find the plot scripts).\n"
    "\n"
    "curved-fence recomputes Sec. 2.3, 2.5 and 2.6: the alpha(rho) stability curves of Figs. "
    "2.6-2.14,\n"
    "rolling-contact pushes at 0.5, 1.5 and 2.5 m/s (Figs. 2.15-2.17), stable-region maps for "
    "four\n"
    "robot radii (Fig. 2.28) and four friction centres (Fig. 2.29), and a Fig. 2.32-like study: a\n"
    "0.165 m robot pushing 2 m at 0.1 m/s, friction centre 50-200 mm from the contact, initial\n"
    "disturbance 0, 0.15, 0.3 rad. It takes about half a minute.\n"
    "\n"
    "planning recomputes Sec. 3.3.1 with the Ipopt planner: plans for Figs. 3.3-3.6 and 3.8, the "
    "solve\n"
    "times of Table 3.1, and the open-loop sensitivity study of Tables 3.2-3.7 and Fig. 3.12, "
    "with\n"
    "tables.md setting them beside the thesis's numbers.\n"
    "\n"
    "control runs the feedback law (a table built on the thesis's grid, or --table) against the\n"
    "open-loop optimal plan from [-0.9, 0.3, 0] and [-0.9, -0.7, 0.5]: undisturbed (Figs. "
    "4.1-4.4),\n"
    "Gaussian support friction (Figs. 4.5-4.7), a temporary (2-6 s) and a sustained disturbance "
    "of\n"
    "the two supports on one side (Figs. 4.8-4.15); final errors as CSV, PNG, control_errors.md.\n"
    "Beside them (beyond the thesis): the adaptive law (push --adaptive: one side's extra "
    "friction\n"
    "estimated online, Ipopt re-planning on it, loops when needed; its paths in\n"
    "fig4_8_11_adaptive.png and fig4_12_15_adaptive.png), and in the disturbance studies Ipopt\n"
    "re-solving from every pose 4 times a second without an estimate, and the best open-loop plan\n"
    "found knowing the disturbance. These take about 20 minutes; --table-law-only leaves them out\n"
    "(about 1 s).\n";

constexpr double kPhi = 0.5;                // [rad] pushing angle of the whole study
constexpr double kTransientSpeed = 0.5;     // [m/s] where inertia visibly shapes the transient
constexpr double kTransientDuration = 2.0;  // [s]

std::vector<double> speeds() {
  std::vector<double> v{0.01};
  for (int k = 1; k <= 40; ++k) v.push_back(0.05 * k);  // to 2 m/s
  return v;
}

Body withSupports(const Body& b, double side, double mu) {
  std::vector<SupportSpec> s = b.supportSpecs();
  for (auto& sp : s) {
    sp.position = sp.position.cwiseSign() * side / 2.0;
    sp.mu = mu;
  }
  return b.withSupports(s);
}

struct Series {
  std::string label;
  Body body;
};

// Steady omega against speed for each series; a speed without a steady state is written as nan.
void writeSweep(const std::string& file, const std::vector<Series>& series) {
  AtomicFile f(file);
  f.stream() << "series,v,omega_dynamic,omega_quasi_static\n";
  for (const auto& s : series) {
    const PointContactModel model(s.body);
    const double psi = QuasiStaticModel(s.body).psi(kPhi);
    for (double v : speeds()) {
      double w = std::numeric_limits<double>::quiet_NaN();
      try {
        w = dynamicSteadyOmega(model, v, kPhi);
      } catch (const NoSteadyStateError&) {
      }
      f.stream() << s.label << ',' << csvNumber(v) << ',' << csvNumber(w) << ','
                 << csvNumber(v * psi) << '\n';
    }
  }
  f.commit();
}

void writeTransients(const std::string& file, const std::vector<Series>& series) {
  AtomicFile f(file);
  f.stream() << "series,t,omega\n";
  for (const auto& s : series)
    for (const auto& [t, w] : omegaTransient(PointContactModel(s.body), kTransientSpeed, kPhi,
                                             kTransientDuration, 0.005))
      f.stream() << s.label << ',' << csvNumber(t) << ',' << csvNumber(w) << '\n';
  f.commit();
}

// Fig. 2.20: the object's path at constant (v, phi), one full turn of the steady circle.
void writeMotion(const std::string& file, const Body& body) {
  const double v = 0.2;
  const PointContactModel model(body);
  const double w = dynamicSteadyOmega(model, v, kPhi);
  const double duration = std::min(60.0, 2.0 * M_PI / std::abs(w));
  auto f = [&](double, const PushState& s) { return model.derivative(s, v, kPhi); };
  AdaptiveIntegrator integ;
  PushState s = PushState::Zero();
  AtomicFile out(file);
  out.stream() << "t,x,y,theta,omega,contact_x,contact_y\n";
  const double dt = 0.02;
  for (long k = 0; k * dt <= duration + 1e-9; ++k) {
    if (k > 0) integ.advance(f, (k - 1) * dt, s, k * dt);
    const Eigen::Vector2d c = model.contactInWorld(s);
    out.stream() << csvNumber(k * dt) << ',' << csvNumber(s(0)) << ',' << csvNumber(s(1)) << ','
                 << csvNumber(s(2)) << ',' << csvNumber(s(3)) << ',' << csvNumber(c.x()) << ','
                 << csvNumber(c.y()) << '\n';
  }
  out.commit();
}

// Where the plot scripts are: $POINT_PUSH_SCRIPTS_DIR; else, for an installed tool
// (<prefix>/lib/point_push/point_push), the package's share directory, which the install puts
// them in and which a relocated prefix takes along; else the source tree's (the build's tool:
// devel/share/point_push has no scripts).
std::string scriptsDirectory() {
  if (const char* env = std::getenv("POINT_PUSH_SCRIPTS_DIR")) return env;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed =
        exe.parent_path().parent_path().parent_path() / "share" / "point_push" / "scripts";
    if (std::filesystem::is_directory(installed, ec)) return installed.string();
  }
  return POINT_PUSH_SCRIPTS_DIR;
}

}  // namespace

bool runPlotScript(const std::string& script, const std::string& dir) {
  const std::string path = scriptsDirectory() + "/" + script;
  const std::string cmd = "/usr/bin/python3 '" + path + "' '" + dir + "'";
  if (std::system(cmd.c_str()) == 0) return true;
  std::cerr << "point_push: the CSV files are in " << dir << " but plotting failed (" << cmd
            << ")\n";
  return false;
}

int runReproduce(const std::vector<std::string>& args) {
  const Options o(args, {{"out", true},
                         {"no-plots", false},
                         {"table", true},
                         {"table-law-only", false},
                         {"help", false}});
  if (o.has("help")) {
    std::cout << kReproduceHelp;
    return 0;
  }
  const std::string study = o.positional().size() == 1 ? o.positional()[0] : "";
  if (study != "case-study-1" && study != "curved-fence" && study != "planning" &&
      study != "control")
    throw UsageError(
        "expected the study to reproduce: case-study-1, curved-fence, planning or control (see "
        "--help)");
  if (o.has("table") && study != "control")
    throw UsageError("--table goes with `reproduce control` only");
  if (o.has("table-law-only") && study != "control")
    throw UsageError("--table-law-only goes with `reproduce control` only");
  const std::string dir = o.text("out");
  makeDirectory(dir);
  if (study == "curved-fence") return reproduceCurvedFence(dir, !o.has("no-plots"));
  if (study == "planning") return reproducePlanning(dir, !o.has("no-plots"));
  if (study == "control")
    return reproduceControl(dir, o.optionalText("table").value_or(""), !o.has("table-law-only"),
                            !o.has("no-plots"));
  const Body base = Body::thesisBox();  // Table 2.2

  std::vector<std::pair<std::string, std::function<void()>>> steps;
  steps.emplace_back("Fig. 2.19 steady omega vs speed", [&] {
    writeSweep(dir + "/fig2_19.csv", {{"default", base}});
  });
  steps.emplace_back("Fig. 2.20 motion at constant (v, phi)",
                     [&] { writeMotion(dir + "/fig2_20.csv", base); });
  std::vector<Series> masses, frictions, inertias, patterns;
  for (double m : {0.5, 1.0, 1.5, 2.0, 2.5, 3.0})
    masses.push_back({"m=" + csvNumber(m) + " kg", base.withDensityScaled(m / base.mass())});
  for (double mu : {0.05, 0.1, 0.2, 0.3, 0.5})
    frictions.push_back({"mu=" + csvNumber(mu), withSupports(base, 0.3, mu)});
  // Fig. 2.24: inertia of 3 kg cubes of side a = 0.1 .. 0.5 m, I = m a^2 / 6; supports unchanged.
  const Body heavy = base.withDensityScaled(3.0 / base.mass());
  for (double a : {0.1, 0.2, 0.3, 0.4, 0.5})
    inertias.push_back(
        {"I=" + csvNumber(3.0 * a * a / 6.0) + " kg m^2", heavy.withInertia(3.0 * a * a / 6.0)});
  for (double side : {0.1, 0.2, 0.3, 0.4, 0.5})
    patterns.push_back({"side=" + csvNumber(side) + " m", withSupports(base, side, 0.3)});
  steps.emplace_back("Fig. 2.21 mass variation", [&] { writeSweep(dir + "/fig2_21.csv", masses); });
  steps.emplace_back("Fig. 2.22 mass transients",
                     [&] { writeTransients(dir + "/fig2_22.csv", masses); });
  steps.emplace_back("Fig. 2.23 floor friction variation",
                     [&] { writeSweep(dir + "/fig2_23.csv", frictions); });
  steps.emplace_back("Fig. 2.24 inertia variation",
                     [&] { writeSweep(dir + "/fig2_24.csv", inertias); });
  steps.emplace_back("Fig. 2.25 inertia transients",
                     [&] { writeTransients(dir + "/fig2_25.csv", inertias); });
  steps.emplace_back("Fig. 2.26 support pattern variation",
                     [&] { writeSweep(dir + "/fig2_26.csv", patterns); });
  for (size_t i = 0; i < steps.size(); ++i) {
    std::cerr << "[" << i + 1 << "/" << steps.size() << "] " << steps[i].first << "\n";
    steps[i].second();
  }
  if (o.has("no-plots")) return 0;
  if (!runPlotScript("plot_case_study.py", dir)) return 1;
  std::cerr << "figures: " << dir << "/fig2_19.png .. fig2_26.png\n";
  return 0;
}

}  // namespace cli
}  // namespace point_push
