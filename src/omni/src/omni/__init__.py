"""omni library: ROS-free (numpy in, numpy out); the rospy nodes live in ../../nodes."""
