#!/bin/bash
# Takes doc/rviz.png: launch/sim.launch with rviz (config/point_push.rviz) under Xvfb, captured
# mid-push, then stops everything it started. Debian packages: xvfb, rviz, imagemagick.
#   source build/ws/devel/setup.bash
#   scripts/rviz_screenshot.sh [OUT.png] [SECONDS after the plan, default 12: mid-push]
# RVIZ_DISPLAY (default :99) and RVIZ_MASTER_PORT (default 11399) keep it apart from a running
# X server or roscore.
set -eu -o pipefail
root=$(cd "$(dirname "$0")/.." && pwd)  # the repository (the workspace copies no doc/)
out=$(realpath -m "${1:-$root/doc/rviz.png}")
mkdir -p "$(dirname "$out")"
seconds=${2:-12}
display=${RVIZ_DISPLAY:-:99}
port=${RVIZ_MASTER_PORT:-11399}
export ROS_MASTER_URI=http://localhost:$port

Xvfb "$display" -screen 0 1280x800x24 -nolisten tcp &
xvfb=$!
launch=
stop() {
  [ -n "$launch" ] && kill -INT "$launch" 2>/dev/null && wait "$launch" || true
  kill "$xvfb" 2>/dev/null && wait "$xvfb" || true
}
trap stop EXIT
sleep 1
DISPLAY=$display roslaunch -p "$port" point_push sim.launch rviz:=true rate_factor:=1 &
launch=$!
# Nothing in sim.launch asks the planner for a plan: ask it for the box's start (sim.launch's
# default box_start) to the goal, so that plan and ~markers have something to show.
for _ in $(seq 120); do
  rosservice list 2>/dev/null | grep -x /plan_push >/dev/null && break
  sleep 0.5
done
reply=$(rosservice call /plan_push "{start: {x: 0.3, y: -0.7, theta: 0.5}, goal: {x: 1.2, y: 0.0,
                                     theta: 0.0}, speed: 0, segments: 0, max_angle: 0}")
echo "plan_push: $(grep -m1 success <<<"$reply")"
sleep "$seconds"
# /usr/bin: ImageMagick's own convert, not another one earlier on PATH. 256 colours keep the PNG
# small (rviz draws few distinct colours).
DISPLAY=$display import -window root png:- | /usr/bin/convert png:- -colors 256 "PNG8:$out"
echo "wrote $out ($(du -k "$out" | cut -f1) KB)"
