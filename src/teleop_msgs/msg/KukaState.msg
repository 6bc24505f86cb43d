# State of the robot side (kuka_test.py, thesis 6.1.1 and Appendix C).

uint8 DISCONNECTED=0  # no connection to the robot (or the simulated server)
uint8 HOMING=1        # guarded joint trajectory to the home (or calibration) pose, or at the calibration pose
uint8 AT_HOME=2       # home reached, waiting for targets from listener.py
uint8 REAL_TIME=3     # direct servo: latest target -> IK -> joint command
uint8 STOPPED=4       # holding after /kuka/stop, a protocol error or a lost connection; /kuka/home or /kuka/reset leave it
uint8 EMERGENCY=5     # rule 4 (forbidden target) or a failed safety check: holding, no motion until /kuka/reset

Header header
uint8 mode
string mode_name
string reason                  # why the last mode change happened (empty when nominal)
string[] joint_names           # iiwa_joint_1 .. iiwa_joint_7
float64[] commanded            # last joint command sent [rad]
float64[] measured             # last joint positions read from the robot [rad]
geometry_msgs/Pose tool_pose   # measured tool tip pose in iiwa_link_0 (forward kinematics)
geometry_msgs/Pose target_pose # latest target received on /Pose4kuka
float64 position_error         # |target - measured| of the tool tip [m]
uint32 ik_iterations           # iterations of the last IK solve
float64 loop_rate              # real-time loop rate [Hz]
