#!/usr/bin/env bash
# Screenshot of the operator's panel during a simulated trial, under Xvfb, for the README.
#   scripts/screenshot_panel.sh [OUT.png] [SECONDS]
# Starts the simulated system with the simulated operator (operator:=true, no rviz) on a master
# of its own, waits until the haptic station is in MAIN_LOOP, then lets the panel run SECONDS
# (default 20) and saves its window. Default OUT: docs/screenshots/station_panel.png.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'; exit 0
fi
out="$(realpath -m "${1:-$ROOT/docs/screenshots/station_panel.png}")"; wait_s="${2:-20}"
[[ "$wait_s" =~ ^[0-9]+$ && "$wait_s" -ge 1 ]] || {
  echo "screenshot_panel: SECONDS '$wait_s' must be a whole number >= 1" >&2; exit 2; }
for tool in Xvfb roslaunch rostopic; do
  command -v "$tool" >/dev/null || { echo "screenshot_panel: '$tool' not on PATH" >&2; exit 2; }
done
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
mkdir -p "$(dirname "$out")"
tmp="$(mktemp -d)"
port="$(python3 -c 'import socket; s = socket.socket(); s.bind(("localhost", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://localhost:$port"
Xvfb -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp 3>"$tmp/display" >/dev/null 2>&1 &
xvfb=$!
system=""
trap 'kill -INT $system 2>/dev/null; sleep 5; kill $system $xvfb 2>/dev/null || true; rm -rf "$tmp"' EXIT
for _ in $(seq 50); do [[ -s "$tmp/display" ]] && break; sleep 0.1; done
[[ -s "$tmp/display" ]] || { echo "screenshot_panel: Xvfb did not start" >&2; exit 1; }
export DISPLAY=":$(head -n1 "$tmp/display")"
roslaunch -p "$port" "$ROOT/launch/full_system.launch" operator:=true rviz:=false panel:=false \
  camera_rgb_rate:=3.0 camera_depth_rate:=1.0 publish_commands:=true >"$tmp/system.log" 2>&1 &
system=$!
echo "screenshot_panel: system on $ROS_MASTER_URI, display $DISPLAY; waiting for MAIN_LOOP"
for _ in $(seq 300); do
  timeout 5 rostopic echo -n 1 /HapticDev/state/state_name 2>/dev/null | grep -q MAIN_LOOP && break
  kill -0 "$system" 2>/dev/null || { tail -20 "$tmp/system.log" >&2; exit 1; }
  sleep 1
done
rosrun omni station_panel.py --screenshot "$out" --after "$wait_s" --quit
echo "wrote $out"
