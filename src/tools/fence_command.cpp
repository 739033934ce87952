// point_push fence: equilibria and stable regions of pushing with a curved fence (thesis Sec. 2.3),
// and the CSV files behind Figs. 2.6-2.14 (drawn by scripts/plot_fence.py).
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "point_push/mechanics/fence_stability.h"

namespace point_push {
namespace cli {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxFenceTravel = 1e3;  // [m] |d_pc| of a flat fence's range
constexpr double kMaxFenceTurns = 100;   // turns of the round object along a flat fence's range

const char* kFenceHelp =
    "usage: point_push fence --pusher-radius R --object-radius RS --fc-radius RF --fc-angle BETA\n"
    "                        [--contact-friction MU] --range A,B [--curve FILE.csv]\n"
    "       point_push fence --flat-fence --object-radius RS --fc-radius RF --fc-angle BETA\n"
    "                        --range A,B [--curve FILE.csv]\n"
    "       point_push fence --flat-face --pusher-radius R --fc-normal N --fc-tangent T\n"
    "                        [--contact-friction MU] --range A,B [--curve FILE.csv]\n"
    "\n"
    "Quasi-static stability of pushing with a curved fence (thesis Sec. 2.3). The pusher "
    "translates\n"
    "in +x and the object rolls on it without slip. The support friction's moment about the "
    "contact\n"
    "has the sign of alpha, the angle from the pushing direction to the vector contact -> "
    "friction\n"
    "centre; the equilibria are its zeros (alpha = 0), stable where a disturbance makes a "
    "restoring\n"
    "moment. Every equilibrium in the range is found (a derivative bound rules out the rest).\n"
    "First form: a round object on a round pusher (Figs. 2.6-2.8, 2.14), range in rho [rad], the\n"
    "angle of the contact on the pusher from the pushing direction. Second: a round object along "
    "a\n"
    "flat fence (Fig. 2.9), range in d_pc [m], the contact's travel along the fence. Third: the "
    "flat\n"
    "face of an object on a round pusher (Figs. 2.11-2.13), range in rho [rad].\n"
    "\n"
    "  --pusher-radius R       radius r_pc of the pusher (robot bumper) [m] > 0\n"
    "  --object-radius RS      radius r_sc of the round object [m] > 0\n"
    "  --fc-radius RF          distance r_fc from the object centre to its friction centre [m],\n"
    "                          0 < RF < RS (the friction centre lies inside the object)\n"
    "  --fc-angle BETA         direction beta of the friction centre in the object frame [rad],\n"
    "                          measured from the direction contact -> object centre at the start\n"
    "                          (pi: the friction centre lies between the centre and the contact)\n"
    "  --flat-fence            the pusher is a flat fence (r_pc infinite)\n"
    "  --flat-face             the pushed face of the object is flat\n"
    "  --fc-normal N           distance n_fc from the face to the friction centre [m] > 0\n"
    "  --fc-tangent T          offset t_fc of the friction centre along the face from the initial\n"
    "                          contact [m] (positive towards +y)\n"
    "  --contact-friction MU   pusher-object friction coefficient >= 0 or 'inf' (default inf, a\n"
    "                          perfectly rough contact); the contact rolls only for |rho| <= "
    "atan(MU)\n"
    "  --range A,B             search range A <= B: rho [rad] inside (-pi/2, pi/2) for the round\n"
    "                          pushers, d_pc [m] for the flat fence (within +-1000 m and at most\n"
    "                          100 turns of the object: B - A <= 200 pi RS)\n"
    "  --curve FILE.csv        also write the curve, columns rho,alpha,d_x,d_y [rad, rad, m, m]\n"
    "                          (d_pc [m] instead of rho for the flat fence), sampled finely\n"
    "\n"
    "Prints one JSON object, equilibria in increasing order of \"at\" [rad, or m on the flat "
    "fence]:\n"
    "  {\"equilibria\": [{\"at\": .., \"stable\": true, \"marginal\": false, \"rolling\": true,\n"
    "                   \"region\": [lo, hi], \"tolerance\": ..}, ...]}\n"
    "\"marginal\": the slope of alpha vanishes there; \"rolling\": inside the rolling range. "
    "Stable\n"
    "rolling equilibria also give \"region\", the disturbances that return to them (up to the\n"
    "neighbouring unstable or marginal equilibria, the range ends and the rolling range), and\n"
    "\"tolerance\", the smallest disturbance that escapes it.\n";

// One geometry and its search range, as given on the command line or by a thesis figure.
struct FenceCase {
  FenceGeometry geometry;
  double a, b;
};

void rejectOptions(const Options& o, std::initializer_list<const char*> names,
                   const std::string& form) {
  for (const char* n : names)
    if (o.has(n)) throw UsageError(std::string("--") + n + " does not go with " + form);
}

FenceCase parseCase(const Options& o) {
  if (!o.positional().empty())
    throw UsageError("unexpected argument '" + o.positional().front() + "'");
  const bool flat_fence = o.has("flat-fence"), flat_face = o.has("flat-face");
  if (flat_fence && flat_face) throw UsageError("--flat-fence and --flat-face exclude each other");
  if (flat_face) rejectOptions(o, {"object-radius", "fc-radius", "fc-angle"}, "--flat-face");
  if (!flat_face)
    rejectOptions(o, {"fc-normal", "fc-tangent"}, flat_fence ? "--flat-fence" : "a round object");
  if (flat_fence) {
    rejectOptions(o, {"pusher-radius"}, "--flat-fence (the fence is straight)");
    rejectOptions(o, {"contact-friction"},
                  "--flat-fence (its contact normal never tilts: it always rolls)");
  }
  const auto range = o.optionalList("range", 2);
  if (!range) throw UsageError("missing required option --range (see --help)");
  const double a = (*range)(0), b = (*range)(1);
  if (a > b) throw UsageError("--range: needs A <= B (got " + o.text("range") + ")");
  if (!flat_fence && !(a > -kPi / 2 && b < kPi / 2))
    throw UsageError(
        "--range: rho must lie inside (-pi/2, pi/2) rad, beyond the push is tangential to the "
        "contact (got " +
        o.text("range") + ")");
  const auto mu = o.optionalNumber("contact-friction", true);
  if (mu) requireNonNegative("contact-friction", *mu);
  const double mu_c = mu.value_or(FenceGeometry::kPerfectlyRough);

  auto roundObject = [&](double& r_sc, double& r_fc, double& beta) {
    r_sc = o.number("object-radius");
    requirePositive("object-radius", r_sc);
    r_fc = o.number("fc-radius");
    requirePositive("fc-radius", r_fc);
    if (!(r_fc < r_sc))
      throw UsageError(
          "--fc-radius: must be < --object-radius, the friction centre lies inside the object");
    beta = o.number("fc-angle");
  };
  try {
    if (flat_face) {
      const double r_pc = o.number("pusher-radius");
      requirePositive("pusher-radius", r_pc);
      const double n_fc = o.number("fc-normal");
      requirePositive("fc-normal", n_fc);
      return {FenceGeometry::flatFace(r_pc, n_fc, o.number("fc-tangent"), mu_c), a, b};
    }
    double r_sc, r_fc, beta;
    if (flat_fence) {
      roundObject(r_sc, r_fc, beta);
      // The search cost grows with the object's turns over the range (d_pc / r_sc rad): a hundred
      // turns is far more than any fence, and keeps the search to seconds (1e300 never ended).
      if (std::abs(a) > kMaxFenceTravel || std::abs(b) > kMaxFenceTravel)
        throw UsageError("--range: d_pc must be within +-" + csvNumber(kMaxFenceTravel) +
                         " m (got " + o.text("range") + ")");
      if ((b - a) / r_sc > kMaxFenceTurns * 2 * kPi)
        throw UsageError("--range: at most " + csvNumber(kMaxFenceTurns) +
                         " turns of the object (B - A <= " + csvNumber(kMaxFenceTurns) +
                         " * 2 pi * RS; got " + o.text("range") + ")");
      return {FenceGeometry::flatFence(r_sc, r_fc, beta), a, b};
    }
    const double r_pc = o.number("pusher-radius");
    requirePositive("pusher-radius", r_pc);
    roundObject(r_sc, r_fc, beta);
    return {FenceGeometry::roundObject(r_pc, r_sc, r_fc, beta, mu_c), a, b};
  } catch (const BodyError& e) {  // the core's own checks (fence_stability.h), should any remain
    throw UsageError(e.what());
  }
}

// Fine enough for the fastest oscillation: d_y'' / d_y' ~ its angular rate (1 + r_pc / r_sc on a
// round pusher), 32 samples per radian of it, at least 2000 intervals.
std::vector<double> curveSamples(const FenceCase& c) {
  if (c.b == c.a) return {c.a};
  const auto bd = c.geometry.bounds(c.a, c.b);
  const double rate = bd.curvature / bd.slope;
  const long n = std::max(2000L, static_cast<long>(std::ceil(32.0 * (c.b - c.a) * rate)));
  std::vector<double> s(n + 1);
  for (long k = 0; k <= n; ++k)
    s[k] = c.a + (c.b - c.a) * static_cast<double>(k) / static_cast<double>(n);
  return s;
}

const char* variableName(const FenceGeometry& g) {
  return g.kind() == FenceKind::kFlatFence ? "d_pc" : "rho";
}

void writeCurve(const std::string& path, const FenceCase& c, bool with_contact) {
  const FenceGeometry& g = c.geometry;
  AtomicFile f(path);
  f.stream() << variableName(g) << ",alpha,d_x,d_y" << (with_contact ? ",contact" : "") << '\n';
  for (double s : curveSamples(c)) {
    const Eigen::Vector2d d = g.d(s);
    f.stream() << s << ',' << g.alpha(s) << ',' << d.x() << ',' << d.y();
    if (with_contact) f.stream() << ',' << (g.isRolling(s) ? "rolling" : "sliding");
    f.stream() << '\n';
  }
  f.commit();
}

const char* jsonBool(bool v) { return v ? "true" : "false"; }

}  // namespace

int runFence(const std::vector<std::string>& args) {
  const Options o(args, {{"pusher-radius", true},
                         {"object-radius", true},
                         {"fc-radius", true},
                         {"fc-angle", true},
                         {"contact-friction", true},
                         {"range", true},
                         {"flat-fence", false},
                         {"flat-face", false},
                         {"fc-normal", true},
                         {"fc-tangent", true},
                         {"curve", true},
                         {"help", false}});
  if (o.has("help")) {
    std::cout << kFenceHelp;
    return 0;
  }
  const FenceCase c = parseCase(o);
  const std::vector<FenceEquilibrium> eq = findFenceEquilibria(c.geometry, c.a, c.b);
  if (const auto path = o.optionalText("curve")) writeCurve(*path, c, false);
  std::ostringstream out;
  out << "{\"equilibria\": [";
  for (size_t i = 0; i < eq.size(); ++i) {
    const FenceEquilibrium& e = eq[i];
    out << (i ? ", " : "") << "{\"at\": " << jsonNumber(e.at)
        << ", \"stable\": " << jsonBool(e.stable) << ", \"marginal\": " << jsonBool(e.marginal)
        << ", \"rolling\": " << jsonBool(e.rolling);
    if (e.region)
      out << ", \"region\": [" << jsonNumber(e.region->lo) << ", " << jsonNumber(e.region->hi)
          << "], \"tolerance\": " << jsonNumber(e.region->tolerance);
    out << "}";
  }
  out << "]}\n";
  std::cout << out.str();
  return 0;
}

namespace {

// "0.5" rather than "0.500000"; pi by name (matplotlib mathtext, for the plot titles).
std::string num(double v) {
  if (std::abs(v - kPi) < 1e-12) return "$\\pi$";
  std::ostringstream s;
  s << v;
  return s.str();
}

struct FenceFigure {
  const char* name;
  FenceCase c;
  std::string title;
};

std::vector<FenceFigure> thesisFigures() {
  auto round = [](const char* fig, double r_pc, double r_sc, double r_fc, double beta,
                  double mu_c) {
    std::string t = std::string("Fig. ") + fig + ": round object, $r_{pc}$ = " + num(r_pc) +
                    " m, $r_{sc}$ = " + num(r_sc) + " m, $r_{fc}$ = " + num(r_fc) +
                    " m, $\\beta$ = " + num(beta) + " rad";
    if (std::isfinite(mu_c)) t += ", $\\mu_c$ = " + num(mu_c);
    return t;
  };
  auto face = [](const char* fig, double r_pc, double n_fc, double t_fc) {
    return std::string("Fig. ") + fig + ": flat face, $r_{pc}$ = " + num(r_pc) +
           " m, $n_{fc}$ = " + num(n_fc) + " m, $t_{fc}$ = " + num(t_fc) + " m";
  };
  auto roundFigure = [&](const char* name, const char* fig, double r_pc, double r_sc, double r_fc,
                         double beta, double mu_c) {
    return FenceFigure{name,
                       {FenceGeometry::roundObject(r_pc, r_sc, r_fc, beta, mu_c), -1.0, 1.0},
                       round(fig, r_pc, r_sc, r_fc, beta, mu_c)};
  };
  auto faceFigure = [&](const char* name, const char* fig, double r_pc, double n_fc, double t_fc) {
    return FenceFigure{
        name, {FenceGeometry::flatFace(r_pc, n_fc, t_fc), -1.2, 1.2}, face(fig, r_pc, n_fc, t_fc)};
  };
  const double rough = FenceGeometry::kPerfectlyRough;
  // Plotted ranges about the thesis's: +-1 rad; +-1.5 m along the fence; +-1.2 rad for the flat
  // face, so that Fig. 2.11's unstable points at +-1.05 rad show.
  return {roundFigure("fig2_6", "2.6", 0.5, 0.2, 0.1, kPi, rough),
          roundFigure("fig2_7", "2.7", 2.0, 0.2, 0.15, kPi, rough),
          roundFigure("fig2_8", "2.8", 0.5, 0.2, 0.1, kPi, 0.5),
          {"fig2_9",
           {FenceGeometry::flatFence(0.2, 0.1, kPi), -1.5, 1.5},
           "Fig. 2.9: flat fence, $r_{sc}$ = 0.2 m, $r_{fc}$ = 0.1 m, $\\beta$ = $\\pi$ rad"},
          faceFigure("fig2_11", "2.11", 0.5, 0.3, 0.0),
          faceFigure("fig2_12", "2.12", 0.5, 0.5, 0.0),
          faceFigure("fig2_13", "2.13", 0.5, 0.7, 0.0),
          roundFigure("fig2_14", "2.14", 0.5, 0.2, 0.085, 2.9, rough)};
}

}  // namespace

void writeFenceFigures(const std::string& dir) {
  makeDirectory(dir);
  AtomicFile index(dir + "/fence_figures.csv");
  index.stream() << "figure,variable,unit,title\n";
  for (const FenceFigure& fig : thesisFigures()) {
    const std::string base = dir + "/" + fig.name;
    writeCurve(base + ".csv", fig.c, true);
    AtomicFile e(base + "_equilibria.csv");
    e.stream() << "at,stable,marginal,rolling,region_lo,region_hi,tolerance\n";
    for (const FenceEquilibrium& q : findFenceEquilibria(fig.c.geometry, fig.c.a, fig.c.b)) {
      e.stream() << q.at << ',' << q.stable << ',' << q.marginal << ',' << q.rolling << ',';
      if (q.region)
        e.stream() << q.region->lo << ',' << q.region->hi << ',' << q.region->tolerance;
      else
        e.stream() << ",,";
      e.stream() << '\n';
    }
    e.commit();
    const bool fence = fig.c.geometry.kind() == FenceKind::kFlatFence;
    index.stream() << fig.name << ',' << variableName(fig.c.geometry) << ','
                   << (fence ? "m" : "rad") << ",\"" << fig.title << "\"\n";
  }
  index.commit();
}

}  // namespace cli
}  // namespace point_push
