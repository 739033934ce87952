#!/bin/sh
# The randomized campaign on ROS, a few episodes (issue 16, item 4): each episode is one run of
# test/ros/campaign_episode.test (its own master; the sim node draws the episode as
# `point_push campaign --seed S` does, the controller node pushes it through the push_box action,
# in real time) and prints one JSON line; a summary line last. Episode i here is episode i of
# `point_push campaign --seed S`, so the two can be compared one by one.
#   scripts/ros_campaign.sh [--seed S] [--episodes N] [--first I]   (after source build/ws/devel/setup.bash)
# Each episode takes its pushing time in real time (30-240 s): a few episodes, not a hundred.
set -u
seed=1
episodes=3
first=0
while [ $# -gt 0 ]; do
  case "$1" in
    --seed) seed=$2; shift 2 ;;
    --episodes) episodes=$2; shift 2 ;;
    --first) first=$2; shift 2 ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) echo "ros_campaign.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
for n in "$seed" "$episodes" "$first"; do
  case "$n" in ''|*[!0-9]*) echo "ros_campaign.sh: --seed, --episodes, --first: integers >= 0" >&2; exit 2 ;; esac
done
command -v rostest > /dev/null || { echo "ros_campaign.sh: no rostest: source build/ws/devel/setup.bash" >&2; exit 2; }
export ROS_HOME="${ROS_HOME:-${TMPDIR:-/tmp}/point_push_ros_campaign}"
delivered=0
i=$first
last=$((first + episodes))
while [ "$i" -lt "$last" ]; do
  echo "ros_campaign: episode $i of seed $seed ($((i - first + 1))/$episodes)" >&2
  log=$(rostest point_push campaign_episode.test episode_seed:="$seed" episode:="$i" --text 2>&1)
  result=$(printf '%s\n' "$log" | grep 'system push: [A-Z]* (' | tail -n 1 | sed 's/^.*system push: //')
  if printf '%s\n' "$log" | grep -q 'RESULT: SUCCESS'; then ok=true; else ok=false; fi
  [ -n "$result" ] || ok=false
  [ "$ok" = true ] && delivered=$((delivered + 1))
  printf '{"episode": %d, "seed": %d, "delivered": %s, "result": "%s"}\n' "$i" "$seed" "$ok" \
    "$(printf '%s' "$result" | sed 's/"/\\"/g')"
  i=$((i + 1))
done
printf '{"episodes": %d, "delivered": %d}\n' "$episodes" "$delivered"
