# Calibration pose of Appendix D.2 (thesis 7: the camera sees both markers from above), read by
# kuka.calibration_pose (kuka_test.py ~calibration_position:=config, calibration.py --config).
#
# calibration_position_mm: tool-tip position [mm] in iiwa_link_0, tool facing down with the home
#   orientation (tool x along the centre line). Computed for the default camera mount
#   (camera_mount.yaml: camera_rgb_optical_frame 0.07 m along the flange x, 0.05 m from the
#   flange, looking along the flange z) and the sim world's markers (src/camera/config/
#   sim_world.yaml: divot marker at kukaTqr.csv, work marker CAD's 65 mm from it along the
#   divot marker's x, plane z = 88.86 mm): the camera is then 0.25 m straight above the
#   markers' midpoint (0.5890, -0.1740, 0.0889) m. The tool tip is 0.07 m further along the
#   centre line than the camera, because tool_tip is turned 180 deg about the flange z, and
#   0.1997 m below it. test_calibration_pose.py checks this by FK.
calibration_position_mm: [655.4, -196.1, 139.2]
