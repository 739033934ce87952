#!/usr/bin/python3
"""Draws `point_push identify --plot DIR`: for a few windows, the measured object path and the
paths the nominal and the identified body predict from the window's start (left), and each
window's end-of-window position error before and after (right), into DIR/identify.png.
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
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 5.5))
    keys = list(windows)
    shown = keys[:: max(1, len(keys) // 6)][:6]
    for n, w in enumerate(shown):
        rows = windows[w]
        for prefix, style, label in (("measured", "k-", "measured"),
                                     ("nominal", "r--", "nominal body"),
                                     ("identified", "b-.", "identified body")):
            ax.plot([float(r[prefix + "_x"]) for r in rows], [float(r[prefix + "_y"]) for r in rows],
                    style, lw=1.2, label=label if n == 0 else None)
        ax.plot(float(rows[0]["measured_x"]), float(rows[0]["measured_y"]), "ko", ms=3)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("%d of %d windows, each replayed from its measured start" % (len(shown), len(keys)))
    ax.legend(loc="best", fontsize=8)

    def end_error(rows, prefix):
        last = rows[-1]
        return 1000 * ((float(last[prefix + "_x"]) - float(last["measured_x"])) ** 2 +
                       (float(last[prefix + "_y"]) - float(last["measured_y"])) ** 2) ** 0.5

    xs = list(range(len(keys)))
    bx.plot(xs, [end_error(windows[w], "nominal") for w in keys], "r.-", label="nominal body")
    bx.plot(xs, [end_error(windows[w], "identified") for w in keys], "b.-", label="identified body")
    held = [i for i, w in enumerate(keys) if windows[w][0]["held_out"] == "1"]
    if held:
        bx.axvspan(held[0] - 0.5, held[-1] + 0.5, color="0.9", label="held out (not fitted)")
    bx.set_xlabel("window")
    bx.set_ylabel("position error at the window's end [mm]")
    bx.set_yscale("log")
    bx.legend(loc="best", fontsize=8)
    save(fig, directory, "identify")
    return 0


if __name__ == "__main__":
    sys.exit(run(__doc__, draw))
