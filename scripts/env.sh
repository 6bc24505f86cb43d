#!/usr/bin/env bash
# The README's environment: the venv's python first (it sees Debian's rospy), then the workspace.
# Source it (`. scripts/env.sh`) or prefix a command (`scripts/env.sh rosrun kuka listener.py`).
_ws="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PATH="$_ws/.venv/bin:/usr/bin:$PATH"
# shellcheck disable=SC1091
source "$_ws/devel/setup.bash"
export ROS_HOME="${ROS_HOME:-$_ws/build/ros_home}"
# A one-machine run must not depend on the host name resolving (containers, chroots): with no
# ROS_IP/ROS_HOSTNAME and a local (or no) master, nodes advertise themselves as localhost.
# Two-machine set-ups set ROS_IP or ROS_HOSTNAME themselves (README).
if [[ -z "${ROS_IP:-}${ROS_HOSTNAME:-}" ]]; then
  case "${ROS_MASTER_URI:-http://localhost:11311}" in
    http://localhost:*|http://127.0.0.1:*) export ROS_HOSTNAME=localhost ;;
  esac
fi
if [[ "${BASH_SOURCE[0]}" == "$0" ]]; then
  exec "$@"
fi
