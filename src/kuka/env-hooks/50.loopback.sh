# Local by default (sourced by devel/setup.bash): with neither ROS_IP nor ROS_HOSTNAME set and
# a local (or no) master, the master and every node advertise and bind on loopback only
# (rosgraph binds 127.0.0.1 for ROS_HOSTNAME=localhost), so nobody on the lab network can
# publish /Pose4kuka or call /kuka/* services. Setting ROS_IP or ROS_HOSTNAME (the README's
# two-machine set-up) turns this off.
if [ -z "${ROS_IP:-}${ROS_HOSTNAME:-}" ]; then
  case "${ROS_MASTER_URI:-http://localhost:11311}" in
    http://localhost:* | http://127.0.0.1:*) export ROS_HOSTNAME=localhost ;;
  esac
fi
