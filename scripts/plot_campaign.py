#!/usr/bin/python3
"""Draws a campaign's paths (`point_push campaign --out DIR`): every episode's box path from
DIR/episode_NNN.csv, green where it was delivered and red where not, its goal as a cross, into
DIR/campaign.png. Usage: plot_campaign.py DIR"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import run, read, save  # noqa: E402


def draw(directory):
    with open(os.path.join(directory, "episodes.jsonl")) as f:
        episodes = [json.loads(line) for line in f if line.strip()]
    with open(os.path.join(directory, "summary.json")) as f:
        summary = json.load(f)
    fig, ax = plt.subplots(figsize=(7, 7))
    for e in episodes:
        rows = read(os.path.join(directory, "episode_%03d.csv" % e["episode"]))
        colour = "tab:green" if e["delivered"] else "tab:red"
        ax.plot([float(r["x"]) for r in rows], [float(r["y"]) for r in rows], "-", color=colour,
                lw=0.8, alpha=0.7)
        ax.plot(e["box_start"][0], e["box_start"][1], "o", color=colour, ms=3)
        ax.plot(e["goal"][0], e["goal"][1], "x", color="k", ms=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("%d episodes: %d delivered (green), %d not (red); goals x" % (
        summary["episodes"], summary["delivered"], summary["episodes"] - summary["delivered"]))
    save(fig, directory, "campaign")
    return 0


if __name__ == "__main__":
    sys.exit(run(__doc__, draw))
