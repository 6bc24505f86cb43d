# Acusense camera mount on the mill holder (thesis chapter 5, Figure 5.4; chapter 6.3.4, first
# configuration: optical axis parallel to the burr, for calibration from above).
# Read by the URDF generator (camera_link and optical frames) and nothing else: every other
# user takes the camera pose from tf. Metres and radians.
#
# rgb_optical_in_flange: pose of camera_rgb_optical_frame (REP 103 optical: z forward,
#   x right, y down) in iiwa_link_ee (media flange, z out of the flange). Identity rotation:
#   the camera looks along the burr. 0.07 m beside the burr along the flange x axis and 0.05 m
#   from the flange, i.e. 0.1997 m behind the tool tip with the thesis's 0.2497 m tool.
# depth_optical_in_rgb_optical: the depth sensor's optical frame in the RGB optical frame.
rgb_optical_in_flange:
  xyz: [0.07, 0.0, 0.05]
  rpy: [0.0, 0.0, 0.0]
depth_optical_in_rgb_optical:
  xyz: [-0.025, 0.0, 0.0]
  rpy: [0.0, 0.0, 0.0]
