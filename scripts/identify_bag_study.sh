#!/bin/sh
# Issue 18's bag route: two pushes of a box the controller does not know (config/hidden_box.yaml)
# recorded on ROS by launch/record_push_bag.launch (in real time, at --rate), from its default
# start and from a start turned a quarter (so that the tracker pushes another face and calls it
# x), then identified from the tracker's box_state and the tip's tf frame. Prints identify's JSON.
#   scripts/identify_bag_study.sh [--out DIR] [--rate R]   (after make build; source build/ws/devel/setup.bash)
# About 5 minutes of wall time at rate 1.5; the pushes run 20-180 s of simulated time (bags/README.md).
set -eu
out=${TMPDIR:-/tmp}/point_push_identify_bags
rate=1.5
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift 2 ;;
    --rate) rate=$2; shift 2 ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) echo "identify_bag_study.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
command -v roslaunch > /dev/null || { echo "identify_bag_study.sh: no roslaunch: source build/ws/devel/setup.bash" >&2; exit 2; }
pp=${POINT_PUSH:-build/bin/point_push}
[ -x "$pp" ] || { echo "identify_bag_study.sh: no $pp: run make build (or set POINT_PUSH)" >&2; exit 2; }
mkdir -p "$out"
export ROS_HOME="${ROS_HOME:-$out/ros}"
hidden=$(pwd)/config/hidden_box.yaml
echo "identify_bag_study: recording the first push" >&2
roslaunch point_push record_push_bag.launch world_body_file:="$hidden" for_identify:=true bag:="$out/first.bag" \
  rate_factor:="$rate" > "$out/first.log" 2>&1
echo "identify_bag_study: recording the second push (the box turned a quarter)" >&2
roslaunch point_push record_push_bag.launch world_body_file:="$hidden" for_identify:=true bag:="$out/second.bag" \
  rate_factor:="$rate" "box_start:=[0.3, -0.3, 1.5708]" "robot_start:=[-0.45, -0.3, 0.0]" \
  > "$out/second.log" 2>&1
echo "identify_bag_study: identify (the truth's centre of friction: 0.0458, 0.0448 m)" >&2
"$pp" identify --body config/box.yaml --bag "$out/first.bag,$out/second.bag" \
  --tip-frame pusher_tip --pusher-radius 0.01 --contact-friction 0.5 \
  --penetration-tolerance 0.01 --holdout 0.3 --out "$out/identified.yaml" 2> "$out/identify.log"
