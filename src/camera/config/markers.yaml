# ArUco markers of the calibration (written by create_markers.py). Sides in mm.
# The thesis does not name its dictionary or size: DICT_4X4_50 (large cells, robust at 0.25 m),
# id 0 on the divot block (frame qr_divot_corrected), id 1 on the work block (qr_cut), 40 mm
# black squares. Read by RGB_reader.py, camera_node.py (sim) and create_markers.py.
dictionary: DICT_4X4_50
markers:
  divot:
    id: 0
    side_mm: 40.0
  work:
    id: 1
    side_mm: 40.0
