# Ground truth of the simulated calibration scene (thesis Appendix D, Figures D.1-D.5): the
# NOMINAL world, blocks where CAD puts them. iiwa_link_0 (z up), millimetres and degrees. Read by
# camera_node.py and sim_camera_error.py (driver sim), sim_operator.py, task_report.py, tests.
# Per-trial worlds with modelled errors (block placement, marker print scale and placement,
# fixed-point calibration, camera mount and detection, calibration pose) are drawn from it by
# experiments.world_model (experiments/config/world.yaml) and written in this same format.
# Alternative: sim_world_thesis_6_3.yaml (the thesis's 6.3 comparison, CAD mode 21 mm off).
#
# divot_block.xyz_mm / yaw_deg: the frame qr_divot defined by the divots; equal to
#   config/kukaTqr.csv (yaw = atan2(-0.6194, 0.7851)): the fixed-point calibration is exact here.
# divot_block.marker_yaw_deg: the printed divot marker on its block (0: as drawn).
# work_block.marker_xyz_mm / marker_yaw_deg: qr_cut in the divot marker's frame: CAD's 65 mm.
# *.top_mm: the block's top face [x_min, x_max, y_min, y_max] in its marker's frame; rgb colour.
# *.marker_scale (optional, 1): printed marker size / nominal size (markers.yaml).
# camera (optional): the true camera mount in the nominal one (mount_xyz_mm, mount_rpy_deg) and
#   the detection bias (camera/detection_bias.py): yaw_bias_deg 4 is the thesis's systematic
#   camera error at its calibration pose, which cad.yaml's R_axis (-4 deg) corrects.
ground_z_mm: 0.0
ground_rgb: [105, 105, 110]
background_rgb: [20, 20, 20]
divot_block:
  xyz_mm: [563.51, -153.825, 88.8575]
  yaw_deg: -38.27142
  marker_yaw_deg: 0.0
  top_mm: [-35.0, 27.0, -45.0, 35.0]
  rgb: [200, 190, 170]
  marker_scale: 1.0
work_block:
  marker_xyz_mm: [65.0, 0.0, 0.0]
  marker_yaw_deg: 0.0
  top_mm: [-27.0, 95.0, -32.0, 32.0]
  rgb: [185, 185, 180]
  marker_scale: 1.0
camera:
  mount_xyz_mm: [0.0, 0.0, 0.0]
  mount_rpy_deg: [0.0, 0.0, 0.0]
  yaw_bias_deg: 4.0
  radial_k1: 0.0
  noise_mm: 0.0
  noise_deg: 0.0
