"""System level of the platform (thesis chapter 7), ROS-free: the simulated operator, the task
report, and the experiment's models and measurements. Builds on kuka, omni and camera; nothing
below imports it."""
