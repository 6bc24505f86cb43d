#!/usr/bin/env bash
# The README's environment: the venv's python first (it sees Debian's rospy), then the workspace.
# Source it (`. scripts/env.sh`) or prefix a command (`scripts/env.sh rosrun kuka listener.py`).
_ws="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PATH="$_ws/.venv/bin:/usr/bin:$PATH"
# shellcheck disable=SC1091
source "$_ws/devel/setup.bash"
export ROS_HOME="${ROS_HOME:-$_ws/build/ros_home}"
if [[ "${BASH_SOURCE[0]}" == "$0" ]]; then
  exec "$@"
fi
