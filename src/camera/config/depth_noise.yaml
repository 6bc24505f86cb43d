# Depth noise of the simulated Acusense, a structured-light camera (camera.depth_noise), read by
# camera_node.py (~depth_noise_config) and the markerless benchmark. Millimetres and degrees.
#
# sigma_at_1m_mm: axial noise std at 1 m; it grows with the distance squared (triangulation):
#   sigma(z) = sigma_at_1m * z^2, 0.16 mm at the calibration pose's 0.25 m (the thesis: an
#   accuracy "down to the millimetre"; close-range structured light is of this order).
# max_incidence_deg: no return where the ray meets the surface more obliquely than this.
# grazing_ramp_deg: the dropout probability rises from 0 to 1 over [max - ramp, max] (linear
#   in the cosine of the incidence angle).
# edge_jump_mm: a depth step between neighbouring pixels larger than this is an edge.
# edge_width_px: pixels on each side of an edge that may drop out (projector shadow, mixing).
# edge_dropout: their probability of no return.
# random_dropout: the probability of no return of any other pixel.
sigma_at_1m_mm: 2.5
max_incidence_deg: 75.0
grazing_ramp_deg: 10.0
edge_jump_mm: 3.0
edge_width_px: 1
edge_dropout: 0.5
random_dropout: 0.01
