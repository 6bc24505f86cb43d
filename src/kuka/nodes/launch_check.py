#!/usr/bin/env python3
"""Check kuka.launch's arguments before any node starts (a <param command>, run at parse time).

Usage: launch_check.py --config FILE --robot NAME --sim true|false [--robot-ip ADDRESS]
Prints "ok" (the parameter's value); on a bad argument or config prints one line naming it
and exits 1, so that roslaunch stops at once with that line and a non-zero status.
"""

import argparse
import sys

from kuka.config import ConfigError, check_launch_args


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", required=True, help="kuka_params_rt.yaml")
    parser.add_argument("--robot", required=True, help="the launch's robot argument")
    parser.add_argument("--sim", required=True, choices=("true", "false", "True", "False"))
    parser.add_argument("--robot-ip", default="", help="the launch's robot_ip argument")
    args, _ = parser.parse_known_args(argv)  # roslaunch may append __name:= style arguments
    try:
        check_launch_args(args.config, args.robot, args.sim.lower() == "true", args.robot_ip)
    except ConfigError as e:
        print(f"kuka.launch: {e}", file=sys.stderr)
        return 1
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
