# A named alternative world: the thesis's chapter 6.3 / Appendix A CAD-vs-camera comparison
# taken literally (sim_world:=$(find camera)/config/sim_world_thesis_6_3.yaml). The blocks sit
# where the thesis's camera measured them, so CAD mode is about 21 mm off and camera mode is
# right; the 4 deg R_axis corrects here a printed divot marker turned on its block (the camera
# itself is ideal: no `camera` section). Not the experiment's default: the thesis's CAD-mode
# trials were 0.13 and 0.27 mm off (Table 7), so its blocks were where CAD says (sim_world.yaml).
# iiwa_link_0 (z up), millimetres and degrees.
#
# divot_block.xyz_mm / yaw_deg: the frame qr_divot defined by the divots; equal to
#   config/kukaTqr.csv (yaw = atan2(-0.6194, 0.7851)), i.e. the fixed-point calibration is exact.
# divot_block.marker_yaw_deg: the printed divot marker turned on its block (the 4 deg rotation
#   that R_axis corrects in this world; config/cad.yaml r_axis_deg must agree for camera mode).
# work_block.marker_xyz_mm / marker_yaw_deg: qr_cut in the divot marker's frame. Like the
#   thesis's measurement (56.96, 15.09) mm and 4 deg, not CAD's (65, 0): CAD mode is off by
#   about 21 mm here, camera mode is not.
# *.top_mm: the block's top face [x_min, x_max, y_min, y_max] in its marker's frame; rgb colour.
ground_z_mm: 0.0
ground_rgb: [105, 105, 110]
background_rgb: [20, 20, 20]
divot_block:
  xyz_mm: [563.51, -153.825, 88.8575]
  yaw_deg: -38.27142
  marker_yaw_deg: -4.0
  top_mm: [-35.0, 27.0, -45.0, 35.0]
  rgb: [200, 190, 170]
work_block:
  marker_xyz_mm: [56.96, 15.09, 0.0]
  marker_yaw_deg: 4.0
  top_mm: [-27.0, 95.0, -32.0, 32.0]
  rgb: [185, 185, 180]
