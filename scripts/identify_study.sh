#!/bin/sh
# Issue 18's closed-loop check: a box the controller does not know (config/hidden_box.yaml) is
# pushed twice in the physics world, identified from those pushes, a feedback table is built on
# the identified body, and the thesis's table law pushes the hidden box from several starts with
# the nominal body's table and with the identified body's. Prints a markdown table.
#   scripts/identify_study.sh [--out DIR] [--hidden H.yaml]   (run from the repository, after make build)
# About 3 minutes on this machine (the table's 580 plans take most of it).
set -eu
out=${TMPDIR:-/tmp}/point_push_identify_study
hidden=config/hidden_box.yaml
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift 2 ;;
    --hidden) hidden=$2; shift 2 ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    *) echo "identify_study.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
pp=${POINT_PUSH:-build/bin/point_push}
[ -x "$pp" ] || { echo "identify_study.sh: no $pp: run make build (or set POINT_PUSH)" >&2; exit 2; }
mkdir -p "$out"
common="--body config/box.yaml --table config/default.table --world config/world.yaml"
echo "identify_study: two pushes of $hidden (60 s each)" >&2
"$pp" world-push $common --start -0.9,0.3,0 --max-time 60 --world-body "$hidden" \
  --push-log "$out/push_a" > /dev/null 2>&1
"$pp" world-push $common --start -0.9,-0.3,1.5708 --max-time 60 --world-body "$hidden" \
  --push-log "$out/push_b" > /dev/null 2>&1
echo "identify_study: identify" >&2
"$pp" identify --body config/box.yaml --pusher-radius 0.01 --contact-friction 0.5 \
  --pusher-path "$out/push_a/tip.csv,$out/push_b/tip.csv" \
  --poses "$out/push_a/poses.csv,$out/push_b/poses.csv" --holdout 0.3 \
  --out "$out/identified.yaml" --plot "$out/identify" 2> "$out/identify.log" > "$out/identify.json"
cat "$out/identify.json" >&2
echo "identify_study: build-table on the identified body" >&2
"$pp" build-table --body "$out/identified.yaml" --out "$out/identified.table" 2> "$out/table.log"
echo "| start (goal frame) | nominal body's table | identified body's table |"
echo "|---|---|---|"
for start in -0.9,0.3,0 -0.9,-0.7,0.5 -0.8,0.2,0.3 -1.0,0.0,0 -0.9,-0.3,-0.3; do
  row="| $start |"
  for body in nominal identified; do
    if [ $body = nominal ]; then args=$common; else
      args="--body $out/identified.yaml --table $out/identified.table --world config/world.yaml"; fi
    json=$("$pp" world-push $args --start="$start" --law table --world-body "$hidden" 2> /dev/null)
    row="$row $(echo "$json" | "${PYTHON:-/usr/bin/python3}" -c '
import json, sys
r = json.load(sys.stdin)
e = r["final_error"]
print("%s: %.1f cm, %.2f rad, %.0f s" % ("delivered" if r["reached"] else "not delivered",
      100 * (e[0] ** 2 + e[1] ** 2) ** 0.5, abs(e[2]), r["time"]))') |"
  done
  echo "$row"
done
