#!/usr/bin/env python3
"""Count the messages of each topic a replay publishes; print them as JSON when it ends.

Run against the replay's master (ROS_MASTER_URI). It ends when no message arrived for
``--quiet`` s after the first one, or after ``--timeout`` s."""

import argparse
import json
import sys
import threading
import time

import rospy
from rospy import AnyMsg


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("topics", nargs="+")
    parser.add_argument("--quiet", type=float, default=5.0)
    parser.add_argument("--timeout", type=float, default=240.0)
    args = parser.parse_args(rospy.myargv(sys.argv)[1:])
    rospy.init_node("replay_counter", anonymous=True)
    counts, last, lock = dict.fromkeys(args.topics, 0), [None], threading.Lock()

    def on(_msg, topic):
        with lock:
            counts[topic] += 1
            last[0] = time.monotonic()

    subs = [rospy.Subscriber(t, AnyMsg, on, t, queue_size=10000) for t in args.topics]
    start = time.monotonic()
    while time.monotonic() - start < args.timeout:
        time.sleep(0.2)
        if last[0] is not None and time.monotonic() - last[0] > args.quiet:
            break
    for s in subs:
        s.unregister()
    description = rospy.get_param("/robot_description", "")
    print(json.dumps({"counts": counts, "robot_description": len(description)}))


if __name__ == "__main__":
    main()
