# CAD values of the calibration chain (thesis Appendix A and D.2). Millimetres and degrees, as
# the thesis gives them; camera.chain converts. Read by computation.py and the simulated world.
#
# divot_to_cut_mm: T_DIVOT^CUT in CAD mode (~camera_calibration false): the work-block marker
#   65 mm along x of the divot marker, no rotation (Appendix A, Figure A.2).
# cut_to_ws_mm: T_CUT^WS, the hole in the work-block marker frame. The thesis gives 51.92 mm in
#   the Appendix A matrix, 58.01 mm in the sentence below it and 58.1 mm in the Appendix D.2
#   matrix "imposed in computation.cpp": 58.1 is used (two of three mentions agree to 0.1 mm,
#   and D.2 is the value the code used).
# r_axis_deg: R_axis, the correction of the camera's systematic 4 deg error (Appendix A), applied
#   in camera mode only (CAD mode: identity). The printed [[cos4, sin4], [sin4, cos4]] is no
#   rotation; -4 turns the thesis's measured T_DIVOT^CUT toward CAD's x axis and keeps the
#   printed first row (docs/camera.md, "R_axis").
divot_to_cut_mm: [65.0, 0.0, 0.0]
cut_to_ws_mm: [58.1, 0.05, 0.0]
r_axis_deg: -4.0
