#!/usr/bin/env python3
"""calibration.py (thesis Appendix D.2): move the tool tip, facing down, to x y z [mm].

Used so that the camera sees both markers: the target may lie outside the teleoperation
workspace. The tool keeps the home orientation (z down, x along the centre line); the IK
starts from the home joints and the motion is a PTP at velocity_ptp.
"""

import argparse
import sys

import numpy as np

from kuka.config import CONFIG_FILE, ConfigError
from kuka.home import HomeError
from kuka.kst_client import KstClient, KstError
from kuka.setup_ros import SetupError, load_teleop


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("x", type=float, help="tool-tip x in iiwa_link_0 [mm]")
    p.add_argument("y", type=float, help="tool-tip y in iiwa_link_0 [mm]")
    p.add_argument("z", type=float, help="tool-tip z in iiwa_link_0 [mm]")
    p.add_argument("--robot-ip", default="127.0.0.1", help="KST server (default: the simulator)")
    p.add_argument("--port", type=int, default=30001, help="KST server port")
    p.add_argument("--config", default=str(CONFIG_FILE), help="kuka_params_rt.yaml")
    return p.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    try:
        teleop = load_teleop(args.config, "")
        T = teleop.home.tool_pose.copy()
        T[:3, 3] = np.array([args.x, args.y, args.z]) / 1000.0
        result = teleop.kinematics.ikine(T, teleop.home.joints, max_iterations=500)
        if not result.converged or not teleop.model.within_limits(result.q, np.radians(2.0)):
            print(
                f"calibration: {T[:3, 3].tolist()} m is not reachable facing down", file=sys.stderr
            )
            return 1
        with KstClient(args.robot_ip, args.port, position_limits=teleop.model.position_limits) as c:
            c.movePTPJointSpace(result.q, teleop.config.velocity_ptp)
            print(f"calibration: tool tip at {np.round(T[:3, 3] * 1000, 2).tolist()} mm")
    except (ConfigError, SetupError, HomeError, KstError, ValueError) as e:
        print(f"calibration: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
