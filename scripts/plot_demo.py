#!/usr/bin/python3
"""Draws the paths of a simulated push (`make demo`, or sim.launch out_dir:=DIR) from the files
the push_goal node writes: DIR/paths.csv (t, robot, true box and tracked box poses every 0.1 s)
and DIR/goal.csv; writes DIR/demo.png (the box's footprint every 2 s, true in blue, tracked in
orange; the robot's path in grey; the goal in green).
Usage: plot_demo.py DIR"""
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import read, run, save  # noqa: E402

HALF = 0.15  # config/box.yaml: 0.3 m x 0.3 m


def outline(x, y, theta):
    c, s = math.cos(theta), math.sin(theta)
    corners = [(-HALF, -HALF), (HALF, -HALF), (HALF, HALF), (-HALF, HALF), (-HALF, -HALF)]
    return ([x + c * u - s * v for u, v in corners], [y + s * u + c * v for u, v in corners])


def values(rows, prefix):
    out = []
    for r in rows:
        try:
            out.append((float(r["t"]), float(r[prefix + "_x"]), float(r[prefix + "_y"]), float(r[prefix + "_theta"])))
        except ValueError:  # empty: not available at that sample
            pass
    return out


def draw(d):
    rows = read(os.path.join(d, "paths.csv"))
    goal = read(os.path.join(d, "goal.csv"))[0]
    fig, ax = plt.subplots(figsize=(7, 6))
    robot, box, tracked = values(rows, "robot"), values(rows, "box"), values(rows, "tracked")
    if robot:
        ax.plot([p[1] for p in robot], [p[2] for p in robot], color="0.5", label="robot centre")
    for series, colour, label in ((box, "tab:blue", "box (true)"), (tracked, "tab:orange", "box (laser tracker)")):
        if not series:
            continue
        ax.plot([p[1] for p in series], [p[2] for p in series], color=colour, label=label)
        last = -1e9
        for t, x, y, th in series:
            if t - last >= 2.0:
                ax.plot(*outline(x, y, th), color=colour, lw=0.8, alpha=0.6)
                last = t
        ax.plot(*outline(*series[-1][1:]), color=colour, lw=1.5)
    ax.plot(*outline(float(goal["x"]), float(goal["y"]), float(goal["theta"])), color="tab:green", lw=2, label="goal")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (odom)")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=8, loc="best")
    ax.set_title("simulated push: MuJoCo world, laser-tracked box, feedback table", fontsize=9)
    save(fig, d, "demo")
    print("figure: %s" % os.path.join(d, "demo.png"))


if __name__ == "__main__":
    raise SystemExit(run(__doc__, draw))
