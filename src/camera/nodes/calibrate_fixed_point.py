#!/usr/bin/env python3
"""Fixed-point calibration (thesis Appendix D.1, replaces calibration.m): writes kukaTqr.csv.

  rosrun camera calibrate_fixed_point.py --kuka-divot A.csv --marker-divot B.csv --out kukaTqr.csv

A.csv: the divots in iiwa_link_0 (tool tip, mm), B.csv: the same divots in the divot marker's
frame (mm); one x,y,z row each. Fits a rotation about z plus a translation (--full-3d: any
rotation) and prints the residual of every point.
"""

import argparse
import sys

import numpy as np

from camera.calibration import CalibrationError, fit_fixed_point
from camera.csv_files import CsvFormatError, read_points, write_matrix


def parse_args(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--kuka-divot", required=True, help="CSV of divot points in iiwa_link_0 [mm]")
    ap.add_argument(
        "--marker-divot", required=True, help="CSV of the same divots in the marker frame [mm]"
    )
    ap.add_argument("--out", required=True, help="output 4x4 matrix CSV [mm] (kukaTqr.csv)")
    ap.add_argument(
        "--full-3d", action="store_true", help="fit any rotation (Kabsch), not only about z"
    )
    ap.add_argument(
        "--tool-length",
        type=float,
        default=0.0,
        help="mm subtracted from every robot z, if the robot reported the flange, not the tool "
        "tip (the thesis's kukaTqr.csv matches 250). Default 0: points are tool-tip positions",
    )
    return ap.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    try:
        if not 0.0 <= args.tool_length <= 1000.0:
            raise CalibrationError(
                f"--tool-length = {args.tool_length}: allowed range [0, 1000] mm"
            )
        kuka = read_points(args.kuka_divot)
        kuka[:, 2] -= args.tool_length
        marker = read_points(args.marker_divot)
        fit = fit_fixed_point(kuka, marker, full_3d=args.full_3d)
    except (CalibrationError, CsvFormatError) as e:
        print(f"calibrate_fixed_point: error: {e}", file=sys.stderr)
        return 2
    np.set_printoptions(precision=4, suppress=True)
    print("T_KUKA^DIVOT [mm]:")
    print(fit.T)
    if fit.yaw is not None:
        print(f"rotation about z: {np.degrees(fit.yaw):.4f} deg")
    for i, r in enumerate(fit.residuals):
        print(f"point {i}: residual {r:.3f} mm")
    print(f"RMS residual: {fit.rms:.3f} mm")
    write_matrix(args.out, fit.T)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
