# The world of world.yaml with the fixed-point touch error the thesis's own Appendix D.1 data
# imply: residuals 1.16 mm RMS over 4 divots, a planar fit (4 parameters from 12 coordinates):
# sigma = 1.16 / sqrt(8 / 4) = 0.82 mm per coordinate. All other entries as world.yaml.

# --- fixed-point calibration (Appendix D.1): the tool tip touched into each divot ---
touch_mm: {dist: normal, mean: 0.0, sd: 0.82, unit: mm,
  source: "assumed: the iiwa's repeatability (+-0.1 mm, KUKA LBR iiwa data sheet) with the tip seated in a conical divot; the thesis's own residuals (1.16 mm RMS) imply 0.82 mm (world_d1.yaml)"}

# --- the blocks and their printed markers ---
block_xy_mm: {dist: normal, mean: 0.0, sd: 0.2, unit: mm,
  source: "assumed: the work block against its fixture, CAD placement 65 mm from the divot marker (Appendix A)"}
block_yaw_deg: {dist: normal, mean: 0.0, sd: 0.1, unit: deg,
  source: "assumed: the work block's rotation against its fixture"}
marker_xy_mm: {dist: normal, mean: 0.0, sd: 0.1, unit: mm,
  source: "assumed: a printed marker glued on its block by hand"}
marker_yaw_deg: {dist: normal, mean: 0.0, sd: 0.1, unit: deg,
  source: "assumed: a printed marker glued on its block by hand"}
marker_scale: {dist: normal, mean: 1.0, sd: 0.002, low: 0.98, high: 1.02, unit: "-",
  source: "assumed: office printer scale error of about 0.2 %"}

# --- the camera ---
mount_mm: {dist: normal, mean: 0.0, sd: 0.5, unit: mm,
  source: "assumed: the 3-D printed camera holder (thesis 8.2: too flexible, clamps added) vs the URDF's nominal mount"}
mount_deg: {dist: normal, mean: 0.0, sd: 0.5, unit: deg,
  source: "assumed, as mount_mm"}
pose_repeat_mm: {dist: normal, mean: 0.0, sd: 0.05, unit: mm,
  source: "the robot returning to the calibration pose: KUKA LBR iiwa repeatability +-0.1 mm (ISO 9283), SD taken as half"}
pose_repeat_deg: {dist: normal, mean: 0.0, sd: 0.01, unit: deg,
  source: "assumed: the orientation repeatability at the calibration pose"}
camera_yaw_bias_deg: {dist: normal, mean: 4.0, sd: 0.1, unit: deg,
  source: "thesis Appendix A: the camera's relative pose 'presents a rotation around the z axis of 4 deg' (R_axis corrects it); SD assumed"}
camera_radial_k1: {dist: normal, mean: 0.0, sd: 0.05, unit: "-",
  source: "assumed: residual lens distortion of the factory intrinsics; the thesis: the Acusense is 'strongly affected by the perspective' (6.3.4, 8.2)"}
camera_noise_mm: {dist: fixed, value: 0.1, unit: mm,
  source: "assumed: calibration-to-calibration spread of the measured relative pose"}
camera_noise_deg: {dist: fixed, value: 0.05, unit: deg,
  source: "assumed, as camera_noise_mm"}
