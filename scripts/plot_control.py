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


def sweep(d, name, key, xlabel, title, md):
    path = os.path.join(d, name + ".csv")
    if not os.path.exists(path):
        return
    data = distances(read(path), key)
    fig, axes = plt.subplots(1, len(data), figsize=(5.5 * len(data), 4.0), squeeze=False)
    # A "replanned" column (Ipopt re-solved from every measured pose) where the study has one.
    replanned = any("replanned" in modes for modes in data.values())
    informed = any("informed-plan" in modes for modes in data.values())
    md.append("\n## %s\n\n| start | %s | feedback: mean distance [m] (reached) | open loop: mean distance [m] (reached) |%s\n"
              "|---|---|---|---|%s\n" % (title, xlabel,
              (" replanned every 0.25 s: mean distance [m] (reached) |" if replanned else "")
              + (" open loop knowing the disturbance: distance [m] (reached) |" if informed else ""),
              ("---|" if replanned else "") + ("---|" if informed else "")))
    for ax, (start, modes) in zip(axes[0], data.items()):
        for mode, pts in modes.items():
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=mode)
        ax.axhline(0.02, color="k", lw=0.6, ls="--", label="2 cm tolerance")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("final distance to the goal [m]")
        ax.set_title(start, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        fb, ol, rp = modes.get("feedback", []), modes.get("open-loop", []), modes.get("replanned", [])
        inf = modes.get("informed-plan", [])
        for i, (a, b) in enumerate(zip(fb, ol)):
            row = "| %s | %g | %.3f (%d/%d) | %.3f (%d/%d) |" % (start, a[0], a[1], a[2], a[3], b[1], b[2], b[3])
            if replanned:
                row += " %.3f (%d/%d) |" % (rp[i][1], rp[i][2], rp[i][3]) if i < len(rp) else " |"
            if informed:
                row += " %.3f (%d/%d) |" % (inf[i][1], inf[i][2], inf[i][3]) if i < len(inf) else " |"
            md.append(row + "\n")
    fig.suptitle(title, fontsize=10)
    save(fig, d, name)


def draw(d):
    if os.path.exists(os.path.join(d, "fig4_1_4.csv")):
        trajectories(d)
    md = ["# Closed-loop studies (thesis Sec. 4.3) recomputed\n\n"
          "Final distance of the box centre from the goal (the closest approach when it was not reached);\n"
          "reached = within 2 cm and 0.05 rad. Model: the fixed-contact dynamic model of the default box.\n"]
    sweep(d, "fig4_5_7", "sigma", "σ of the support friction", "Figs. 4.5-4.7: Gaussian support friction (20 draws)", md)
    sweep(d, "fig4_8_11", "level", "extra friction on one side (2-6 s)", "Figs. 4.8-4.11: temporary disturbance", md)
    sweep(d, "fig4_12_15", "level", "extra friction on one side (sustained)", "Figs. 4.12-4.15: sustained disturbance", md)
    with open(os.path.join(d, "control_errors.md"), "w") as f:
        f.write("".join(md))


def main():
    return run(__doc__, draw)


if __name__ == "__main__":
    sys.exit(main())
