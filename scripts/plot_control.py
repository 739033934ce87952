#!/usr/bin/python3
"""Draws the closed-loop figures (thesis Figs. 4.1-4.15) from the CSV files that
`point_push reproduce control --out DIR` writes (fig4_1_4.csv, fig4_5_7.csv, fig4_8_11.csv,
fig4_12_15.csv), and writes DIR/control_errors.md, the final errors side by side.
Usage: plot_control.py DIR"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import grouped, read, run, save  # noqa: E402


def trajectories(d):
    rows = read(os.path.join(d, "fig4_1_4.csv"))
    for i, (start, rs) in enumerate(grouped(rows, "start").items()):
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
        for mode, ms in grouped(rs, "mode").items():
            ax.plot([float(r["x"]) for r in ms], [float(r["y"]) for r in ms], label=mode)
            bx.step([float(r["t"]) for r in ms], [float(r["phi"]) for r in ms], where="post", label=mode)
        ax.plot([0], [0], "k+", ms=12)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title("object path (goal +)", fontsize=9)
        bx.set_xlabel("time [s]")
        bx.set_ylabel("pushing angle φ [rad]")
        bx.set_title("input", fontsize=9)
        for a in (ax, bx):
            a.grid(True, alpha=0.3)
            a.legend(fontsize=8)
        fig.suptitle("Figs. 4.%d/4.%d: optimizer and feedback law from %s" % (i + 1, i + 3, start), fontsize=10)
        save(fig, d, "fig4_%d" % (i + 1))


def distances(rows, key):
    """{start: {mode: [(level, distance, reached)]}} averaged over draws at one level."""
    out = {}
    for start, rs in grouped(rows, "start").items():
        for mode, ms in grouped(rs, "mode").items():
            acc = {}
            for r in ms:
                acc.setdefault(float(r[key]), []).append((float(r["distance"]), r["reached"] == "1"))
            out.setdefault(start, {})[mode] = [
                (lvl, sum(x for x, _ in v) / len(v), sum(1 for _, ok in v if ok), len(v))
                for lvl, v in sorted(acc.items())]
    return out


# The laws a study may hold, in the order of the error table's columns.
COLUMNS = [("feedback", "table law"),
           ("open-loop", "open loop"),
           ("adaptive", "adaptive law (estimate + replan, loops)"),
           ("replanned", "replanned every 0.25 s (no loops)"),
           ("informed-plan", "open loop knowing the disturbance (no loops)")]


def sweep(d, name, key, xlabel, title, md):
    path = os.path.join(d, name + ".csv")
    if not os.path.exists(path):
        return
    data = distances(read(path), key)
    fig, axes = plt.subplots(1, len(data), figsize=(5.5 * len(data), 4.0), squeeze=False)
    present = [(m, label) for m, label in COLUMNS if any(m in modes for modes in data.values())]
    md.append("\n## %s\n\nMean distance [m] (runs that reached the goal / runs)\n\n| start | %s | %s |\n|---|---|%s\n"
              % (title, xlabel, " | ".join(label for _, label in present), "---|" * len(present)))
    for ax, (start, modes) in zip(axes[0], data.items()):
        for mode, label in present:
            pts = modes.get(mode, [])
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=label)
        ax.axhline(0.02, color="k", lw=0.6, ls="--", label="2 cm tolerance")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("final distance to the goal [m]")
        ax.set_title(start, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        levels = [p[0] for p in modes.get("feedback", [])]
        for i, lvl in enumerate(levels):
            cells = []
            for mode, _ in present:
                pts = modes.get(mode, [])
                cells.append("%.3f (%d/%d)" % (pts[i][1], pts[i][2], pts[i][3]) if i < len(pts) else "")
            md.append("| %s | %g | %s |\n" % (start, lvl, " | ".join(cells)))
    fig.suptitle(title, fontsize=10)
    save(fig, d, name)


def adaptive_paths(d, name, title):
    """The adaptive law's object paths at every disturbance level, one panel per start."""
    path = os.path.join(d, name + "_adaptive.csv")
    if not os.path.exists(path):
        return
    starts = grouped(read(path), "start")
    fig, axes = plt.subplots(1, len(starts), figsize=(6 * len(starts), 5), squeeze=False)
    for ax, (start, rs) in zip(axes[0], starts.items()):
        for level, ls in grouped(rs, "level").items():
            t = [float(r["t"]) for r in ls]
            ax.plot([float(r["x"]) for r in ls], [float(r["y"]) for r in ls],
                    label="+%g %% (%.0f s)" % (100 * float(level), t[-1]))
        ax.plot([0], [0], "k+", ms=14)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(start, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    save(fig, d, name + "_adaptive")


def draw(d):
    if os.path.exists(os.path.join(d, "fig4_1_4.csv")):
        trajectories(d)
    md = ["# Closed-loop studies (thesis Sec. 4.3) recomputed\n\n"
          "Final distance of the box centre from the goal (the closest approach when it was not reached);\n"
          "reached = within 2 cm and 0.05 rad. Model: the fixed-contact dynamic model of the default box.\n"]
    sweep(d, "fig4_5_7", "sigma", "σ of the support friction", "Figs. 4.5-4.7: Gaussian support friction (20 draws)", md)
    sweep(d, "fig4_8_11", "level", "extra friction on one side (2-6 s)", "Figs. 4.8-4.11: temporary disturbance", md)
    sweep(d, "fig4_12_15", "level", "extra friction on one side (sustained)", "Figs. 4.12-4.15: sustained disturbance", md)
    adaptive_paths(d, "fig4_8_11", "Beyond the thesis: the adaptive law's object paths under the temporary disturbance "
                   "(+y side, 2-6 s; goal +)")
    adaptive_paths(d, "fig4_12_15", "Beyond the thesis: the adaptive law's object paths under the sustained disturbance "
                   "(+y side; goal +)")
    with open(os.path.join(d, "control_errors.md"), "w") as f:
        f.write("".join(md))


def main():
    return run(__doc__, draw)


if __name__ == "__main__":
    sys.exit(main())
