#!/usr/bin/python3
"""The pushing laws side by side in the physics world: runs `point_push world-push` (MuJoCo, the
simulated laser, the tracker, the supervisor) for each law on the thesis's starts and
disturbances, and prints a markdown table (success, true final error, time, path length) and the
runs' JSON lines to stderr.

Usage: compare_laws.py POINT_PUSH_EXECUTABLE PACKAGE_DIR [--seed S] [--laws table,replan,adaptive]
(doc/control.md, "The laws in the physics world")."""
import argparse
import json
import math
import os
import subprocess
import sys

STARTS = [("A [−0.9, 0.3, 0]", "-0.9,0.3,0"), ("B [−0.9, −0.7, 0.5]", "-0.9,-0.7,0.5"),
          ("C [−0.9, 0.3, 0.6]", "-0.9,0.3,0.6")]
# The +y supports (0 and 1 in config/box.yaml); times from the push's start.
DISTURBANCES = [("none", None), ("+100 % for 2–6 s (Fig. 4.8)", "0:2@2-6,1:2@2-6"),
                ("+50 % throughout (Sec. 4.3)", "0:1.5,1:1.5")]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("executable")
    parser.add_argument("package")
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--laws", default="table,replan,adaptive")
    a = parser.parse_args()
    laws = a.laws.split(",")
    cfg = lambda name: os.path.join(a.package, "config", name)  # noqa: E731
    print("| start | disturbance | " + " | ".join(laws) + " |")
    print("|---|---|" + "---|" * len(laws))
    for start_name, start in STARTS:
        for dist_name, dist in DISTURBANCES:
            if start.endswith("0.6") and dist:
                continue  # the loop start is studied undisturbed
            cells = []
            for law in laws:
                cmd = [a.executable, "world-push", "--body", cfg("box.yaml"), "--table",
                       cfg("default.table"), "--world", cfg("world.yaml"), "--start", start,
                       "--law", law]
                if dist:
                    cmd += ["--support-friction-scale", dist]
                if a.seed is not None:
                    cmd += ["--seed", str(a.seed)]
                p = subprocess.run(cmd, capture_output=True, text=True)
                if p.returncode not in (0, 1):
                    sys.exit("world-push failed: " + p.stderr.strip())
                r = json.loads(p.stdout.strip().splitlines()[-1])
                print(json.dumps({"start": start, "disturbance": dist, "law": law, **r}),
                      file=sys.stderr)
                e = r["final_error"]
                mark = "✓" if r["reached"] else "✗"
                cells.append("%s %.1f cm, %.3f rad, %.0f s, %.1f m" % (
                    mark, 100 * math.hypot(e[0], e[1]), abs(e[2]), r["time"], r["path_length"]))
            print("| %s | %s | %s |" % (start_name, dist_name, " | ".join(cells)))
            sys.stdout.flush()


if __name__ == "__main__":
    main()
