"""Figures of one drilling task (thesis 7.2), accumulated from the running system, ROS-free.

Positions in iiwa_link_0 [m]. The hole is the workspace centre T_KUKA^WS (its mouth) with a
vertical axis; the ground truth is the simulated world's hole, the calibrated one is what the
system computed (/kuka/ws_center).
"""

import threading
from collections import deque
from dataclasses import dataclass, field

import numpy as np

UNMATCHED_AGE = 1.0  # [s] an arrival waits this long for its command before it is dropped


@dataclass
class TaskReport:
    truth: np.ndarray  # (3,) ground-truth hole mouth [m]
    depth: float  # intended drilling depth [m]
    inside: object  # callable p (3,) -> bool: the workspace check (kuka Workspace.contains)
    calibrated: np.ndarray = None  # (3,) /kuka/ws_center [m]
    deepest: np.ndarray = None  # (3,) measured tool tip at its lowest during DRILL [m]
    samples: int = 0
    outside: int = 0  # measured tool-tip samples outside the workspace
    forbidden: int = 0  # targets refused by rule 4
    constrained: int = 0  # targets moved by rules 1-3
    targets: int = 0
    loop_rates: list = field(default_factory=list)
    latencies: list = field(default_factory=list)  # [s]
    _sent: deque = field(default_factory=deque, repr=False)  # (joints key, haptic stamp)
    _arrived: deque = field(default_factory=deque, repr=False)  # (joints key, arrival)
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def add_tool(self, p, phase):
        """A measured tool-tip position (3,) [m] during `phase` of the operator."""
        p = np.asarray(p, dtype=float)
        self.samples += 1
        if not self.inside(p):
            self.outside += 1
        if phase == "DRILL" and (self.deepest is None or p[2] < self.deepest[2]):
            self.deepest = p

    def add_target(self, rules_applied, error):
        self.targets += 1
        self.forbidden += bool(error)
        self.constrained += bool(rules_applied) and not error

    def add_sent(self, joints, stamp):
        """A joint command (7,) [rad] sent for the haptic sample stamped `stamp` [s]."""
        with self._lock:
            self._sent.append((self._key(joints), stamp))
            self._pair()

    def add_arrived(self, joints, stamp):
        """A joint command (7,) [rad] that arrived at the simulated server at `stamp` [s]."""
        with self._lock:
            self._arrived.append((self._key(joints), stamp))
            self._pair()

    @staticmethod
    def _key(joints):
        return tuple(round(float(v), 4) for v in joints)  # as the KST protocol rounds them

    def _pair(self):
        """Commands arrive in the order they were sent, one arrival each: pair the queues in
        order. A repeated joint value (the robot holding still) cannot pair a new arrival with
        an old command, and a send whose arrival was missed is dropped at the next match. An
        arrival that no command matches for UNMATCHED_AGE (a setpoint of a guarded home or
        calibration move, which no haptic sample produced) is dropped."""
        while self._sent and self._arrived:
            key, arrival = self._arrived[0]
            index = next((i for i, (k, _) in enumerate(self._sent) if k == key), None)
            if index is None:
                if self._arrived[-1][1] - arrival > UNMATCHED_AGE:
                    self._arrived.popleft()
                    continue
                return  # its send is not here yet (two topics, two callbacks): keep it
            for _ in range(index):
                self._sent.popleft()
            self.latencies.append(arrival - self._sent.popleft()[1])
            self._arrived.popleft()

    @property
    def violations(self):
        return self.outside + self.forbidden

    def figures(self):
        """Dict of the report's figures (SI); None where a figure could not be measured."""
        f = {
            "calibration_error": None,
            "hole_axis_error": None,
            "depth_error": None,
            "violations": self.violations,
            "samples": self.samples,
            "targets": self.targets,
            "constrained": self.constrained,
            "loop_rate": float(np.mean(self.loop_rates)) if self.loop_rates else None,
            "latency_p50": None,
            "latency_p99": None,
        }
        if self.calibrated is not None:
            f["calibration_error"] = float(np.linalg.norm(self.calibrated - self.truth))
        if self.deepest is not None:
            f["hole_axis_error"] = float(np.linalg.norm((self.deepest - self.truth)[:2]))
            f["depth_error"] = float((self.truth[2] - self.deepest[2]) - self.depth)
        if self.latencies:
            f["latency_p50"] = float(np.percentile(self.latencies, 50))
            f["latency_p99"] = float(np.percentile(self.latencies, 99))
        return f

    def text(self):
        """The report as printed by `make demo`."""
        f = self.figures()

        def mm(v):
            return "not measured" if v is None else f"{v * 1e3:.3f} mm"

        def ms(v):
            return "not measured" if v is None else f"{v * 1e3:.2f} ms"

        rate = "not measured" if f["loop_rate"] is None else f"{f['loop_rate']:.0f} Hz"
        return "\n".join(
            [
                "== drilling task report",
                f"workspace centre, calibrated vs sim ground truth : {mm(f['calibration_error'])}",
                f"tool tip at the hole bottom, off the hole axis    : {mm(f['hole_axis_error'])}",
                f"tool tip at the hole bottom, depth error          : {mm(f['depth_error'])}",
                f"workspace violations (must be 0)                  : {f['violations']}"
                f"  ({self.outside} tool samples outside of {self.samples}, "
                f"{self.forbidden} targets refused; {self.constrained} of {self.targets} "
                f"targets constrained)",
                f"haptic loop rate                                  : {rate}",
                f"end-to-end latency p50 / p99                      : "
                f"{ms(f['latency_p50'])} / {ms(f['latency_p99'])}",
            ]
        )
