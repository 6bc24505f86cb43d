# The LBR iiwa models, in one place (STYLE.md: joint limits live once). Read by the URDF
# generator, the kinematics (KDL chain), the IK limit checks, the workspace guard and the
# simulated iiwa. SI units: metres, radians in code; this file gives angles in DEGREES
# (as KUKA's data sheets do) and kuka.robot_model converts them at load.
#
# dh: modified Denavit-Hartenberg (Craig), a = 0 for every joint; alpha_deg[i] is alpha_(i-1),
#   d[i] is d_i. d[6] ends at the robot's own flange (A7 flange), before any media flange.
# urdf_joint_origins: xyz of joint i in link i-1 (lbr_description convention), axes per joint;
#   link 7 to the A7 flange is flange_offset_a7 along z.
# flanges: extra length from the A7 flange to iiwa_link_ee for each `flange` of
#   kuka_params_rt.yaml.
# position_limits_deg: symmetric +- limits. velocity_limits_deg_s: maximum joint speeds.
flanges:
  none: 0.0
  media_flange: 0.035
  media_flange_touch: 0.061

models:
  LBR7R800:
    dh:
      alpha_deg: [0, -90, 90, 90, -90, -90, 90]
      d: [0.34, 0.0, 0.40, 0.0, 0.40, 0.0, 0.126]
    urdf_joint_origins:
      - [0.0, 0.0, 0.1475]
      - [0.0, -0.0105, 0.1925]
      - [0.0, 0.0105, 0.2075]
      - [0.0, 0.0105, 0.1925]
      - [0.0, -0.0105, 0.2075]
      - [0.0, -0.0707, 0.1925]
      - [0.0, 0.0707, 0.091]
    urdf_joint_axes: [[0, 0, 1], [0, 1, 0], [0, 0, 1], [0, -1, 0], [0, 0, 1], [0, 1, 0], [0, 0, 1]]
    flange_offset_a7: 0.035
    position_limits_deg: [170, 120, 170, 120, 170, 120, 175]
    velocity_limits_deg_s: [98, 98, 100, 130, 140, 180, 180]
  LBR14R820:
    dh:
      alpha_deg: [0, -90, 90, 90, -90, -90, 90]
      d: [0.36, 0.0, 0.42, 0.0, 0.40, 0.0, 0.126]
    urdf_joint_origins:
      - [0.0, 0.0, 0.1475]
      - [0.0, -0.01, 0.2125]
      - [0.0, 0.01, 0.228]
      - [0.0, 0.0105, 0.192]
      - [0.0, -0.0105, 0.2075]
      - [0.0, -0.0707, 0.1925]
      - [0.0, 0.0707, 0.091]
    urdf_joint_axes: [[0, 0, 1], [0, 1, 0], [0, 0, 1], [0, -1, 0], [0, 0, 1], [0, 1, 0], [0, 0, 1]]
    flange_offset_a7: 0.035
    position_limits_deg: [170, 120, 170, 120, 170, 120, 175]
    velocity_limits_deg_s: [85, 85, 100, 75, 130, 135, 135]
