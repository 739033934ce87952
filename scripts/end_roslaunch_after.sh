#!/bin/sh
# A roslaunch launch-prefix: runs the node's command and, when it ends, ends the roslaunch that
# started it the way Ctrl-C does (every other node stopped, the master too), with the command's
# exit status. For a node whose end is the end of the run (push_goal with exit_when_done, rosbag
# play in replay.launch) this replaces required="true", which ends the run the same way but
# prints a red "REQUIRED process [...] has died!" banner even after a clean exit.
#   <node ... launch-prefix="$(find point_push)/scripts/end_roslaunch_after.sh"/>
# Started by anything but roslaunch (rostest, a shell), it only runs the command.
"$@"
status=$?
# The parent's command line: "python3 /usr/bin/roslaunch ..." (roslaunch starts nodes itself).
parent=$(tr '\0' '\n' < "/proc/$PPID/cmdline" 2>/dev/null | head -n 2)
for word in $parent; do
  if [ "$(basename "$word")" = roslaunch ]; then
    kill -INT "$PPID"
    break
  fi
done
exit "$status"
