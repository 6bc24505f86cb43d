#!/usr/bin/env python3
"""The checks of scripts/two_hosts_test.sh, run inside its network namespaces (not a rostest).

    drive    (on the robot PC) the operator's hand on the station's simulated handle: button 1,
             16 mm up; checks that the station's samples and the targets arrive, that the
             robot follows, measures the latency of the samples here, then runs --link-down
             (the station's link goes down) and checks that the watchdog takes the robot home.
    latency  (on the haptic station) the same latency measurement on the station's own loopback,
             the baseline the robot PC's figures are compared with.
    echo     (on the station) a TCP echo server for one client, and
    rtt      (on the robot PC) 2000 round trips of 64 bytes to it: the link itself, without ROS.

Both namespaces share one kernel clock, so `receive time - header.stamp` of a sample is its
latency across the link. Prints `two_hosts: ok ...` lines; exits 1 with `two_hosts: FAILED ...`.
"""

import argparse
import json
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from system_helpers import Latest, SimHand, point, settle, tool_tip, wait_for

from kuka.config import CONFIG_FILE, load_config
from teleop_msgs.msg import HapticState, KukaState


class CheckError(Exception):
    """A check failed; the message says what a user would see."""


class StampLatency:
    """now - header.stamp of every message of a topic while `recording` [s]; counts all."""

    def __init__(self, topic):
        self.count, self.values, self.recording = 0, [], False
        self._lock = threading.Lock()
        self.sub = rospy.Subscriber(topic, PoseStamped, self._on, queue_size=1000, tcp_nodelay=True)

    def _on(self, msg):
        now = rospy.get_rostime()
        with self._lock:
            self.count += 1
            if self.recording:
                self.values.append((now - msg.header.stamp).to_sec())

    def measure(self, seconds):
        """Record for `seconds`; returns {n, rate_hz, p50_ms, p99_ms, max_ms}."""
        with self._lock:
            self.values, self.recording = [], True
        rospy.sleep(seconds)
        with self._lock:
            self.recording, values = False, np.array(self.values)
        if values.size == 0:
            raise CheckError(f"no message on {self.sub.name} for {seconds:g} s")
        ms = values * 1e3
        return {
            "n": int(values.size),
            "rate_hz": round(values.size / seconds, 1),
            "p50_ms": round(float(np.percentile(ms, 50)), 3),
            "p99_ms": round(float(np.percentile(ms, 99)), 3),
            "max_ms": round(float(ms.max()), 3),
        }


def ok(text):
    print(f"two_hosts: ok   {text}", flush=True)


def wait_haptic_state(haptic, timeout):
    try:
        wait_for(lambda: haptic.msg is not None, timeout, "/HapticDev/state")
    except AssertionError:
        raise CheckError(
            f"no /HapticDev/state from the haptic station within {timeout:.0f} s: omni_node is "
            "not running there, is registered with another master (ROS_MASTER_URI), or "
            "advertises an address this machine cannot reach (ROS_IP)"
        ) from None


def drive(args):
    time_out = load_config(str(CONFIG_FILE)).time_out
    kuka = Latest("/kuka/state", KukaState, keep=True)
    haptic = Latest("/HapticDev/state", HapticState)
    samples = StampLatency("/HapticDev/pose")  # published by omni_node on the station
    targets = StampLatency("/Pose4kuka")  # listener.py here, stamped with the station's sample
    wait_for(lambda: kuka.msg is not None, args.timeout, "/kuka/state from kuka_test.py")
    ok(f"robot side up: /kuka/state {kuka.msg.mode_name}")
    wait_haptic_state(haptic, args.station_timeout)
    ok(f"haptic station seen from the robot PC: /HapticDev/state {haptic.msg.state_name}")

    hand = SimHand()
    hand.start_main_loop(haptic, timeout=args.timeout)
    ok("robot at home seen by the station (robot_home), button 1 -> MAIN_LOOP")
    home = point(kuka.msg.tool_pose.position)
    before = (samples.count, targets.count)
    # handle x is the robot's z (R_HK): 16 mm up at the tool (scaling 0.8), along the guide's
    # hole, the one free direction while the station renders the scene (sideways meets the guide)
    hand.hold([0.02, 0.0, 0.0])
    # on a loaded machine the stream lags: wait for the move itself, then for it to settle
    wait_for(
        lambda: np.linalg.norm(tool_tip(kuka) - home) > 0.01, 120.0, "the tool to follow 10 mm"
    )
    moved = settle(lambda: tool_tip(kuka), 90.0, 5e-5, what="the tool following the handle")
    distance = float(np.linalg.norm(moved - home))
    if samples.count <= before[0] or targets.count <= before[1]:
        raise CheckError(
            f"samples {samples.count - before[0]}, targets {targets.count - before[1]}"
        )
    if distance < 0.01 or kuka.msg.mode != KukaState.REAL_TIME:
        raise CheckError(f"the robot moved {distance * 1e3:.1f} mm in {kuka.msg.mode_name}")
    ok(
        f"the station drives the robot: {samples.count} station samples and {targets.count} "
        f"targets arrived, the tool moved {distance * 1e3:.1f} mm (REAL_TIME)"
    )
    figures = {
        "samples_at_robot_pc": samples.measure(args.seconds),
        "targets_at_robot_pc": targets.measure(args.seconds),
    }
    ok(f"latency at the robot PC over the link: {json.dumps(figures)}")

    print(f"two_hosts: link down: {args.link_down}", flush=True)
    subprocess.run(args.link_down, shell=True, check=True)
    down = rospy.get_rostime()
    wait_for(lambda: kuka.msg.mode == KukaState.HOMING, 30.0, "HOMING after the link went down")
    waited = (rospy.get_rostime() - down).to_sec()
    if waited < 0.5 * time_out:
        raise CheckError(
            f"HOMING {waited:.2f} s after the link went down, before time_out {time_out} s"
        )
    wait_for(lambda: kuka.msg.mode == KukaState.AT_HOME, 120.0, "AT_HOME after the link went down")
    error = float(np.linalg.norm(tool_tip(kuka) - home))
    modes = {m.mode_name for m in kuka.messages()}
    if error > 1e-3 or {"STOPPED", "EMERGENCY"} & modes:
        raise CheckError(f"back {error * 1e3:.2f} mm from home; modes seen {sorted(modes)}")
    ok(
        f"watchdog: HOMING {waited:.2f} s after the link went down (time_out {time_out} s), "
        f"AT_HOME {error * 1e3:.2f} mm from home, never STOPPED or EMERGENCY"
    )
    figures["watchdog_s"] = round(waited, 2)
    return figures


def latency(args):
    haptic = Latest("/HapticDev/state", HapticState)
    samples = StampLatency("/HapticDev/pose")
    wait_haptic_state(haptic, args.timeout)
    wait_for(lambda: haptic.msg.state == HapticState.MAIN_LOOP, args.timeout, "MAIN_LOOP")
    rospy.sleep(5.0)  # the same phase as drive's measurement: the robot following the hold
    figures = {"samples_at_station": samples.measure(args.seconds)}
    ok(f"latency on the station's own loopback: {json.dumps(figures)}")
    return figures


RTT_PORT = 7777  # inside the test's own namespaces only
RTT_BYTES = 64


def echo(args):
    """Echo one client's bytes back until it closes (bounded: 20 s without a client)."""
    with socket.create_server((args.address, RTT_PORT)) as server:
        server.settimeout(20.0)
        conn, _ = server.accept()
        with conn:
            conn.settimeout(20.0)
            conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            while data := conn.recv(RTT_BYTES):
                conn.sendall(data)
    return {}


def rtt(args, count=2000):
    """`count` TCP round trips of RTT_BYTES to echo() at args.address: {n, p50_us, ...}."""
    deadline = time.monotonic() + 20.0
    while True:  # the echo server may still be starting
        try:
            conn = socket.create_connection((args.address, RTT_PORT), timeout=20.0)
            break
        except ConnectionRefusedError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.2)
    with conn:
        conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        payload, times = b"x" * RTT_BYTES, []
        for _ in range(count):
            start = time.perf_counter()
            conn.sendall(payload)
            received = 0
            while received < RTT_BYTES:
                chunk = conn.recv(RTT_BYTES - received)
                if not chunk:
                    raise CheckError("the echo server closed the connection")
                received += len(chunk)
            times.append(time.perf_counter() - start)
    us = np.array(times) * 1e6
    figures = {
        "n": count,
        **{
            f"{k}_us": round(float(v), 1)
            for k, v in (
                ("p50", np.percentile(us, 50)),
                ("p99", np.percentile(us, 99)),
                ("max", us.max()),
            )
        },
    }
    ok(f"TCP round trip to {args.address}: {json.dumps(figures)}")
    return figures


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("role", choices=["drive", "latency", "echo", "rtt"])
    parser.add_argument("--address", default="", help="echo, rtt: the station's address")
    parser.add_argument("--link-down", default="", help="drive: shell command cutting the link")
    parser.add_argument("--timeout", type=float, default=400.0, help="start-up waits [s]")
    parser.add_argument(
        "--station-timeout", type=float, default=120.0, help="drive: wait for the station [s]"
    )
    parser.add_argument("--seconds", type=float, default=10.0, help="latency window [s]")
    parser.add_argument("--figures", default="", help="write the figures here (JSON)")
    args = parser.parse_args()
    if args.role == "drive" and not args.link_down:
        parser.error("drive needs --link-down")
    if args.role in ("echo", "rtt") and not args.address:
        parser.error(f"{args.role} needs --address")
    try:
        if args.role in ("echo", "rtt"):
            figures = echo(args) if args.role == "echo" else rtt(args)
        else:
            rospy.init_node(f"two_hosts_{args.role}", anonymous=True, disable_signals=True)
            figures = drive(args) if args.role == "drive" else latency(args)
    except (CheckError, AssertionError, OSError, subprocess.CalledProcessError) as e:
        print(f"two_hosts: FAILED {args.role}: {e}", flush=True)
        return 1
    if args.figures:
        Path(args.figures).write_text(json.dumps(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
