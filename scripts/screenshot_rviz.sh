#!/usr/bin/env bash
# Screenshot of one rviz config under Xvfb, for docs/ and the README.
#   scripts/screenshot_rviz.sh CONFIG.rviz OUT.png [SECONDS]
# Needs a running system (roslaunch) to show anything; starts its own X server on a free display.
set -euo pipefail
config="$1"; out="$2"; wait_s="${3:-12}"
display=":$((90 + RANDOM % 9))"
Xvfb "$display" -screen 0 1600x1000x24 >/dev/null 2>&1 &
xvfb=$!
trap 'kill $rviz $xvfb 2>/dev/null || true' EXIT
sleep 1
DISPLAY="$display" rviz -d "$config" >/dev/null 2>&1 &
rviz=$!
sleep "$wait_s"
DISPLAY="$display" import -window root "$out"
echo "wrote $out"
