#!/usr/bin/env bash
# Screenshot of one rviz config under Xvfb, for docs/ and the README.
#   scripts/screenshot_rviz.sh CONFIG.rviz OUT.png [SECONDS]
# Needs a running system (roslaunch, same ROS_MASTER_URI) to show anything. Starts its own X
# server on a display Xvfb picks itself (-displayfd), so several screenshots can run at once;
# the screen is 1600x1000, the Window Geometry of the launch/*.rviz files. SECONDS (default 12)
# is how long rviz gets to load the robot model and receive the latched markers and images.
set -euo pipefail
if [[ $# -lt 2 || "$1" == "-h" || "$1" == "--help" ]]; then
  sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'
  [[ $# -lt 2 ]] && exit 2 || exit 0
fi
config="$1"; out="$2"; wait_s="${3:-12}"
[[ -f "$config" ]] || { echo "screenshot_rviz: config '$config' not found" >&2; exit 2; }
[[ "$wait_s" =~ ^[0-9]+$ && "$wait_s" -ge 1 ]] || {
  echo "screenshot_rviz: SECONDS '$wait_s' must be a whole number >= 1" >&2; exit 2; }
for tool in Xvfb rviz import; do
  command -v "$tool" >/dev/null || { echo "screenshot_rviz: '$tool' not on PATH" >&2; exit 2; }
done
mkdir -p "$(dirname "$out")"
tmp="$(mktemp -d)"
rviz=""
Xvfb -displayfd 3 -screen 0 1600x1000x24 -nolisten tcp 3>"$tmp/display" >/dev/null 2>&1 &
xvfb=$!
trap 'kill $rviz $xvfb 2>/dev/null || true; rm -rf "$tmp"' EXIT
for _ in $(seq 50); do [[ -s "$tmp/display" ]] && break; sleep 0.1; done
[[ -s "$tmp/display" ]] || { echo "screenshot_rviz: Xvfb did not start" >&2; exit 1; }
display=":$(head -n1 "$tmp/display")"
DISPLAY="$display" rviz -d "$config" >"$tmp/rviz.log" 2>&1 &
rviz=$!
sleep "$wait_s"
# On a loaded machine Qt may not have painted every widget yet: a complete rviz window has
# almost no pure-black pixels (grey panels, the 3D view's background), so capture until the
# black fraction is small, for up to 20 more tries 3 s apart.
for try in $(seq 0 20); do
  kill -0 "$rviz" 2>/dev/null || { echo "screenshot_rviz: rviz exited:" >&2; tail -5 "$tmp/rviz.log" >&2; exit 1; }
  DISPLAY="$display" import -window root "$tmp/shot.png"
  black="$(convert "$tmp/shot.png" -fill white +opaque black -format '%[fx:1-mean]' info:)"
  awk -v b="$black" 'BEGIN { exit !(b < 0.25) }' && break
  sleep 3
done
mv "$tmp/shot.png" "$out"
echo "wrote $out ($display, black fraction $black after $try retries)"
