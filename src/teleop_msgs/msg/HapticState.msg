# State of the haptic station (omni_node.py), thesis 6.2.1 and 6.2.3.
# Published at a few tens of Hz with the haptic loop's statistics over the last window.

uint8 HOMING=0     # spring-damper holds the handle at the origin while the robot goes home
uint8 MAIN_LOOP=1  # scene forces (prism, guide, viscosity) rendered, pose drives the robot
uint8 STOPPED=2    # loop ended or device fault; no force is rendered

Header header
uint8 state
string state_name
bool[] buttons          # user switches; index 0 is the thesis's "button 1"
bool feedback_enabled   # prism and guide forces on (viscosity is always on, as in the thesis)
bool robot_home         # the robot side reported that it reached the home pose
float64 loop_rate       # measured haptic loop rate [Hz]
float64 period_mean     # mean loop period [s]
float64 period_jitter   # standard deviation of the loop period [s]
float64 period_max      # worst loop period in the window [s]
uint64 overruns         # periods longer than twice the nominal period, since start
geometry_msgs/Vector3 force  # force last sent to the device [N], in sigma7_base
