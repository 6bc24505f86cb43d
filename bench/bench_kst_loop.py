"""Real-time servo loop over loopback: KstClient vs an iiwaPy3-style baseline, simulated iiwa.

Each run: startDirectServoJoints, then back-to-back sendJointsPositions (a slow sine on joint 7)
for DURATION seconds, then stopDirectServoJoints. Measures the loop rate [Hz] and the latency of
one sendJointsPositions round trip (p50, p99, max) [us]. The baseline sends the same commands the
way iiwaPy3's socket wrapper does (one send(), one recv(1024) per reply, no TCP_NODELAY, no
timeout, no framing). Writes docs/bench/kst_loop.md.

Run: scripts/env.sh python bench/bench_kst_loop.py [--duration 10]
"""

import argparse
import multiprocessing
import platform
import socket
import time
from pathlib import Path

import numpy as np

from kuka.kst_client import KstClient
from kuka.robot_model import load_robot_model
from kuka.sim_iiwa import SimIiwaServer

OUT = Path(__file__).resolve().parents[1] / "docs" / "bench" / "kst_loop.md"
TARGET_HZ = 500.0


class IiwaPy3StyleClient:
    """Baseline: the socket usage of iiwaPy3 (no TCP_NODELAY, one recv(1024) per reply)."""

    def __init__(self, host, port):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.sock.connect((host, port))

    def _exchange(self, command):
        self.sock.send((command + "\n").encode())
        return self.sock.recv(1024).decode("utf-8")

    def realTime_startDirectServoJoints(self):
        self._exchange("startDirectServoJoints")

    def sendJointsPositions(self, jpos):
        self._exchange("jp_" + "".join(f"{v:.4f}_" for v in jpos))

    def realTime_stopDirectServoJoints(self):
        self._exchange("stopDirectServoJoints")

    def close(self):
        self.sock.send(b"end\n")
        self.sock.close()


def run_loop(client, q0, duration):
    """Servo for `duration` s; returns (rate [Hz], latencies [s] array)."""
    client.realTime_startDirectServoJoints()
    latencies = []
    q = q0.copy()
    start = time.perf_counter()
    now = start
    while now - start < duration:
        q[6] = q0[6] + 0.05 * np.sin(2.0 * np.pi * 0.5 * (now - start))
        t0 = time.perf_counter()
        client.sendJointsPositions(q)
        now = time.perf_counter()
        latencies.append(now - t0)
    rate = len(latencies) / (now - start)
    client.realTime_stopDirectServoJoints()
    return rate, np.array(latencies)


def serve(port_queue, stop_event):
    """The simulated iiwa in its own process (as the robot is another machine: no shared GIL)."""
    with SimIiwaServer(load_robot_model("LBR7R800", "media_flange"), port=0) as server:
        port_queue.put((server.port, server.joints, server.rate))
        stop_event.wait()


def figures(rate, lat):
    us = lat * 1e6
    return {
        "rate_hz": rate,
        "p50_us": float(np.percentile(us, 50)),
        "p99_us": float(np.percentile(us, 99)),
        "max_us": float(us.max()),
        "steps": int(lat.size),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="seconds per client")
    args = parser.parse_args()
    names = ("KstClient (TCP_NODELAY, buffered line reads)", "iiwaPy3-style baseline")
    makers = {
        names[0]: lambda port: KstClient("127.0.0.1", port).__enter__(),
        names[1]: lambda port: IiwaPy3StyleClient("127.0.0.1", port),
    }
    ctx = multiprocessing.get_context("spawn")
    port_queue, stop_event = ctx.Queue(), ctx.Event()
    process = ctx.Process(target=serve, args=(port_queue, stop_event), daemon=True)
    process.start()
    counts, latencies = {n: 0 for n in names}, {n: [] for n in names}
    elapsed = dict.fromkeys(names, 0.0)
    try:
        port, q0, sim_rate = port_queue.get(timeout=30.0)
        # Interleaved rounds of 1 s, so a load change on the shared machine hits both clients.
        for _ in range(max(1, round(args.duration))):
            for name in names:
                client = makers[name](port)
                try:
                    rate, lat = run_loop(client, q0, args.duration / max(1, round(args.duration)))
                finally:
                    client.close()
                counts[name] += lat.size
                elapsed[name] += lat.size / rate
                latencies[name].append(lat)
    finally:
        stop_event.set()
        process.join(timeout=10.0)
    results = {n: figures(counts[n] / elapsed[n], np.concatenate(latencies[n])) for n in names}
    (ours, base) = results.values()
    ratio = ours["rate_hz"] / base["rate_hz"]
    lines = [
        "## KST servo loop over loopback (bench/bench_kst_loop.py)",
        "",
        f"Machine: {platform.machine()}, Python {platform.python_version()}, "
        f"{args.duration:.0f} s per client in interleaved 1 s rounds, simulated server in its "
        f"own process at {sim_rate:.0f} Hz, "
        f"{time.strftime('%Y-%m-%d %H:%M')}. Shared machine: figures are provisional.",
        "",
        "| client | rate [Hz] | p50 [us] | p99 [us] | max [us] | steps |",
        "|---|---|---|---|---|---|",
    ]
    for name, f in results.items():
        lines.append(
            f"| {name} | {f['rate_hz']:.0f} | {f['p50_us']:.0f} | {f['p99_us']:.0f} "
            f"| {f['max_us']:.0f} | {f['steps']} |"
        )
    verdict = "met" if ours["rate_hz"] >= TARGET_HZ else "NOT met"
    lines += [
        "",
        f"Rate ratio KstClient / baseline: {ratio:.2f}. Target >= {TARGET_HZ:.0f} Hz: {verdict}.",
        "",
    ]
    text = "\n".join(lines)
    print(text)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
