# The LBR iiwa models, in one place (STYLE.md: joint limits live once). Read by the URDF
# generator, the kinematics (KDL chain), the IK limit checks, the workspace guard and the
# simulated iiwa. SI units: metres, radians in code; this file gives angles in DEGREES
# (as KUKA's data sheets do) and kuka.robot_model converts them at load.
#
# ONE description of the geometry: the URDF joints. urdf_joint_origins: xyz [m] of joint i
#   in link i-1 (lbr_description convention: every link frame parallel to iiwa_link_0 at
#   q = 0), urdf_joint_axes per joint; link 7 to the A7 flange is flange_offset_a7 along z.
#   The URDF (tf, rviz) and the KDL chain of the IK are built from these numbers; the modified
#   DH table (alpha, d, a = 0; d[6] ends at the A7 flange) used by the home pose, the
#   workspace and the simulated iiwa is derived from them (kuka.dh.dh_from_urdf_joints), so a
#   change here changes all of them. For the LBR7R800 it is alpha = 0, -90, 90, 90, -90, -90,
#   90 deg, d = 0.34, 0, 0.40, 0, 0.40, 0, 0.126 m (LBR14R820: d1 = 0.36, d3 = 0.42).
# flanges: extra length from the A7 flange to iiwa_link_ee for each `flange` of
#   kuka_params_rt.yaml.
# position_limits_deg: symmetric +- limits. velocity_limits_deg_s: maximum joint speeds.
flanges:
  none: 0.0
  media_flange: 0.035
  media_flange_touch: 0.061

models:
  LBR7R800:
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
