# A batch of the servo stream's joint-position commands, for measuring the end-to-end latency
# without one message per 1 ms command (bench/bench_ros_streams.py: a 1 kHz rospy stream costs
# about 150 us of CPU per message, a batch of 50 about as much as one).
# kuka_test.py: /kuka/command_log, stamps = the /HapticDev/pose stamp each command answers.
# sim_iiwa: /sim_iiwa/command_log, stamps = the command's arrival at the simulated server.

Header header
string[] joint_names
float64[] stamps      # [s], one per command, in the order sent or received
float64[] positions   # [rad], len(stamps) x len(joint_names), row-major
uint32 dropped        # commands left out since the previous batch (the buffer was full)
