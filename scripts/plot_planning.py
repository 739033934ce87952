#!/usr/bin/python3
"""Draws the planning figures (thesis Figs. 3.3-3.6, 3.8, 3.12) from the CSV files that
`point_push reproduce planning --out DIR` writes: for each figure NAME, NAME_path.csv (series,
t, x, y, theta) and NAME_input.csv (series, t_start, t_end, phi; or omega for the curved fence, Figs. 3.9-3.11). Usage: plot_planning.py DIR"""
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import grouped, read, run, save  # noqa: E402

TITLES = {
    "fig3_3": "Fig. 3.3: goal [1, 0.3, 0], N = 6, 0.1 m/s, |φ| ≤ 0.45",
    "fig3_4": "Fig. 3.4: number of segments",
    "fig3_5": "Fig. 3.5: goal [1, 0.1, -0.75] (|φ| ≤ 0.6)",
    "fig3_6": "Fig. 3.6: pushing speed",
    "fig3_8": "Fig. 3.8: perfectly rough contact (|φ| ≤ 1.5)",
    "fig3_9": "Fig. 3.9: curved fence, 50 mm robot, goal [1, 0.3, 0], N = 6, 0.1 m/s",
    "fig3_10_11": "Figs. 3.10-3.11: curved fence, robot radii 50-500 mm",
    "fig3_12": "Fig. 3.12: the 0.1 m/s plan executed at other speeds",
}


def box(ax, x, y, th, colour, half=0.15):
    c, s = math.cos(th), math.sin(th)
    pts = [(half, half), (-half, half), (-half, -half), (half, -half), (half, half)]
    ax.plot([x + c * px - s * py for px, py in pts], [y + s * px + c * py for px, py in pts],
            "-", color=colour, lw=0.5, alpha=0.5)


def figure(directory, name):
    path_csv = os.path.join(directory, name + "_path.csv")
    if not os.path.exists(path_csv):
        return
    paths = grouped(read(path_csv))
    inputs = grouped(read(os.path.join(directory, name + "_input.csv")))
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    for i, (label, rows) in enumerate(paths.items()):
        colour = "C%d" % i
        xs = [float(r["x"]) for r in rows]
        ys = [float(r["y"]) for r in rows]
        ax.plot(xs, ys, "-", color=colour, label=label)
        for r in rows[:: max(1, len(rows) // 6)] + [rows[-1]]:
            box(ax, float(r["x"]), float(r["y"]), float(r["theta"]), colour)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("(a) object path", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    column = "phi"
    for i, (label, rows) in enumerate(inputs.items()):
        ts, ps = [], []
        column = "omega" if "omega" in rows[0] else "phi"
        for r in rows:
            ts += [float(r["t_start"]), float(r["t_end"])]
            ps += [float(r[column])] * 2
        bx.plot(ts, ps, "-", color="C%d" % i, label=label)
    bx.axhline(0.0, color="k", lw=0.5)
    bx.set_xlabel("time [s]")
    bx.set_ylabel("robot angular velocity ω [rad/s]" if column == "omega" else "pushing angle φ [rad]")
    bx.set_title("(b) input", fontsize=9)
    bx.grid(True, alpha=0.3)
    bx.legend(fontsize=7)
    fig.suptitle(TITLES.get(name, name), fontsize=10)
    save(fig, directory, name)


def draw(directory):
    for name in TITLES:
        figure(directory, name)


def main():
    return run(__doc__, draw)


if __name__ == "__main__":
    sys.exit(main())
