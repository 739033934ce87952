#!/usr/bin/python3
"""Draws `point_push identify --plot DIR`: for six windows, the measured object path and the
paths the nominal and the identified body predict from the window's start (left, about the start,
in mm), and every window's end-of-window position error before and after (right), into
DIR/identify.png.
Usage: plot_identify.py DIR"""
import os
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import run, read, save  # noqa: E402


def draw(directory):
    windows = OrderedDict()
    for r in read(os.path.join(directory, "windows.csv")):
        windows.setdefault(int(r["window"]), []).append(r)
    fig = plt.figure(figsize=(13, 5.5))
    grid = fig.add_gridspec(2, 5)
    keys = list(windows)
    shown = keys[:: max(1, len(keys) // 6)][:6]
    for n, w in enumerate(shown):
        ax = fig.add_subplot(grid[n // 3, n % 3])
        rows = windows[w]
        x0, y0 = float(rows[0]["measured_x"]), float(rows[0]["measured_y"])
        for prefix, style, label in (("measured", "k-", "measured"),
                                     ("nominal", "r--", "nominal body"),
                                     ("identified", "b-.", "identified body")):
            ax.plot([1000 * (float(r[prefix + "_x"]) - x0) for r in rows],
                    [1000 * (float(r[prefix + "_y"]) - y0) for r in rows], style, lw=1.2,
                    label=label)
        ax.plot(0, 0, "ko", ms=3)
        ax.set_aspect("equal", adjustable="datalim")
        ax.tick_params(labelsize=7)
        ax.set_title("window %d (push %s%s)" % (w, rows[0]["recording"],
                                                 ", held out" if rows[0]["held_out"] == "1" else ""),
                     fontsize=8)
        if n == 0:
            ax.legend(loc="best", fontsize=6)
        if n % 3 == 0:
            ax.set_ylabel("y - y0 [mm]", fontsize=8)
        if n // 3 == 1:
            ax.set_xlabel("x - x0 [mm]", fontsize=8)
    bx = fig.add_subplot(grid[:, 3:])

    def end_error(rows, prefix):
        last = rows[-1]
        return 1000 * ((float(last[prefix + "_x"]) - float(last["measured_x"])) ** 2 +
                       (float(last[prefix + "_y"]) - float(last["measured_y"])) ** 2) ** 0.5

    xs = list(range(len(keys)))
    bx.plot(xs, [end_error(windows[w], "nominal") for w in keys], "r.-", label="nominal body")
    bx.plot(xs, [end_error(windows[w], "identified") for w in keys], "b.-", label="identified body")
    held = [i for i, w in enumerate(keys) if windows[w][0]["held_out"] == "1"]
    runs = []  # contiguous runs of held-out windows (the last part of each push)
    for i in held:
        if runs and runs[-1][1] == i - 1:
            runs[-1][1] = i
        else:
            runs.append([i, i])
    for n, (first, last) in enumerate(runs):
        bx.axvspan(first - 0.5, last + 0.5, color="0.9",
                   label="held out (not fitted)" if n == 0 else None)
    starts = [i for i, w in enumerate(keys) if i > 0 and
              windows[w][0]["recording"] != windows[keys[i - 1]][0]["recording"]]
    for i in starts:
        bx.axvline(i - 0.5, color="k", lw=0.8, ls=":")
    bx.set_xlabel("window (dotted: the next push)")
    bx.set_ylabel("position error at the window's end [mm]")
    bx.set_yscale("log")
    bx.legend(loc="best", fontsize=8)
    save(fig, directory, "identify")
    return 0


if __name__ == "__main__":
    sys.exit(run(__doc__, draw))
