"""A simulated LBR iiwa that speaks the KST protocol (docs/kst.md), so the real client is tested.

Joint positions are (7,) arrays in rad, in the model's joint order. A motion thread integrates
the joints at `rate` [Hz] with the measured elapsed time, within model.position_limits and
model.velocity_limits:
- PTP (`jRelVel_v_`, `jp_..._`, `doPTPinJS`): synchronous in joint space, no acceleration
  ramp: every joint moves at a constant speed so that all arrive together after
  T = max_i |dq_i| / (v * vmax_i); the second `done` is sent at the end, in real time.
- Servo (`startDirectServoJoints`, `jp_..._` ..., `stopDirectServoJoints`): each `jp` sets the
  destination to the target clamped per joint to +-servo_step_limit around the current
  position, answers `done` at once, and the joints move towards it at most at vmax.
on_servo_command(target (7,) [rad], wall time [s, time.time()]), when set, is called in the
protocol thread for every accepted servo `jp` (the end-to-end latency benchmark's end point).
`nak` answers a target beyond the joint limits, NaN, a malformed or unknown command and a
command in the wrong mode. The protocol runs in its own thread, one client at a time.
"""

import socket
import threading
import time

import numpy as np

from kuka.dh import dh_fkine
from kuka.kst_client import N_JOINTS, format_number
from kuka.rotations import rotation_to_abc
from kuka.servo_law import (
    servo_step,  # noqa: F401  (the law's public home: kuka.sim_iiwa.servo_step)
)
from kuka.sim_kst_session import SimKstSession

DEFAULT_INITIAL_JOINTS_DEG = (0.0, 30.0, 0.0, -60.0, 0.0, 60.0, 0.0)  # bent, far from limits
FAULTS = ("nak_after", "drop_after", "mute_after")


class SimIiwaError(Exception):
    """Bad construction parameter, or the server cannot bind its port."""


class SimIiwaServer:
    """KST server of one simulated iiwa. port 0 picks a free port (read `port` after start()).

    fault (tests only): {"nak_after": N} answers nak from the N-th command on (1-based, counted
    over the server's life), {"drop_after": N} closes the connection at the N-th command,
    {"mute_after": N} never answers from the N-th command on.
    """

    def __init__(
        self,
        model,
        host="127.0.0.1",
        port=30001,
        initial_joints=None,
        rate=1000.0,
        servo_step_limit=0.07,
        fault=None,
    ):
        q0 = np.radians(DEFAULT_INITIAL_JOINTS_DEG) if initial_joints is None else initial_joints
        q0 = np.asarray(q0, dtype=float).reshape(-1)
        if q0.shape != (N_JOINTS,) or not model.within_limits(q0):
            raise SimIiwaError(
                f"initial_joints = {np.round(q0, 4).tolist()} rad: need {N_JOINTS} finite values "
                f"within +-{np.round(model.position_limits, 4).tolist()} rad"
            )
        if not (np.isfinite(rate) and 10.0 <= rate <= 10000.0):
            raise SimIiwaError(f"rate = {rate!r} Hz: allowed range [10, 10000]")
        if not (np.isfinite(servo_step_limit) and 0.0 < servo_step_limit <= 0.5):
            raise SimIiwaError(f"servo_step_limit = {servo_step_limit!r} rad: allowed (0, 0.5]")
        if not (isinstance(port, int) and 0 <= port < 65536):
            raise SimIiwaError(f"port = {port!r}: allowed 0 (any free port) .. 65535")
        fault = dict(fault or {})
        unknown = set(fault) - set(FAULTS)
        if unknown or any(not isinstance(n, int) or n < 1 for n in fault.values()):
            raise SimIiwaError(f"fault = {fault!r}: keys {FAULTS}, values integers >= 1")
        self.model, self.host, self._requested_port = model, host, port
        self.rate, self.servo_step_limit, self.fault = float(rate), float(servo_step_limit), fault
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._joints = q0.copy()
        self._mode = "idle"
        self._servo_target = q0.copy()
        self._ptp = None  # (start (7,), delta (7,), duration [s], elapsed [s]) while moving
        self._ptp_done = threading.Event()
        self._listener = None
        self._threads = []
        self.port = None
        self.commands_received = 0
        self.clients_served = 0
        self.last_servo_time = None  # time.monotonic() of the last servo `jp`
        self.on_servo_command = None  # callable(target (7,), arrival wall time [s]) or None

    # --- state read by tests and nodes (thread-safe copies) ---------------------------------
    @property
    def joints(self):
        with self._lock:
            return self._joints.copy()

    @property
    def mode(self):
        with self._lock:
            return self._mode

    @property
    def stopping(self):
        return self._stop.is_set()

    @property
    def servo_target(self):
        with self._lock:
            return self._servo_target.copy()

    # --- life cycle -------------------------------------------------------------------------
    def start(self):
        """Bind, listen and start the protocol and motion threads."""
        if self._listener is not None:
            return
        listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            listener.bind((self.host, self._requested_port))
        except OSError as e:
            listener.close()
            raise SimIiwaError(
                f"cannot bind {self.host}:{self._requested_port} (port in use?): {e}"
            ) from e
        listener.listen(1)
        listener.settimeout(0.1)
        self._listener, self.port = listener, listener.getsockname()[1]
        self._threads = [
            threading.Thread(target=self._serve, name="sim_iiwa_kst", daemon=True),
            threading.Thread(target=self._integrate, name="sim_iiwa_motion", daemon=True),
        ]
        for t in self._threads:
            t.start()

    def stop(self):
        """Stop the threads and close the sockets; idempotent."""
        self._stop.set()
        for t in self._threads:
            t.join(timeout=5.0)
        self._threads = []
        if self._listener is not None:
            self._listener.close()
            self._listener = None

    def __enter__(self):
        self.start()
        return self

    def __exit__(self, *exc):
        self.stop()

    # --- protocol thread: one client at a time ----------------------------------------------
    def _serve(self):
        while not self._stop.is_set():
            try:
                conn, _ = self._listener.accept()
            except TimeoutError:
                continue
            except OSError:
                return
            self.clients_served += 1
            with conn:
                conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
                SimKstSession(self, conn).run()
            with self._lock:  # a client that leaves mid-motion leaves the robot standing
                self._mode, self._ptp = "idle", None
                self._servo_target = self._joints.copy()

    # --- motion thread ----------------------------------------------------------------------
    def _integrate(self):
        period = 1.0 / self.rate
        last = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            dt, last = min(now - last, 0.05), now
            with self._lock:
                if self._mode == "ptp" and self._ptp is not None:
                    start, delta, duration, elapsed = self._ptp
                    elapsed = min(elapsed + dt, duration)
                    self._joints = start + delta * (elapsed / duration)
                    self._ptp = (start, delta, duration, elapsed)
                    if elapsed >= duration:
                        self._joints = start + delta
                        self._mode, self._ptp = "idle", None
                        self._ptp_done.set()
                elif self._mode == "servo":
                    step = self.model.velocity_limits * dt
                    self._joints += np.clip(self._servo_target - self._joints, -step, step)
            time.sleep(max(0.0, period - (time.monotonic() - now)))

    # --- commands (called by the session with the parsed values) ----------------------------
    def values_reply(self, values):
        return "".join(format_number(v) + "_" for v in values)

    def joints_reply(self):
        return self.values_reply(self.joints)

    def eef_reply(self):
        T = dh_fkine(self.model, self.joints)
        return self.values_reply(np.concatenate([T[:3, 3] * 1000.0, rotation_to_abc(T[:3, :3])]))

    def within_limits(self, q):
        return self.model.within_limits(q)

    def begin_ptp(self, target, rel_vel):
        """Start a PTP to target (7,) at rel_vel; False when not idle."""
        with self._lock:
            if self._mode != "idle":
                return False
            delta = target - self._joints
            duration = float(np.max(np.abs(delta) / (rel_vel * self.model.velocity_limits)))
            self._ptp_done.clear()
            if duration <= 0.0:
                self._ptp_done.set()
                return True
            self._mode, self._ptp = "ptp", (self._joints.copy(), delta, duration, 0.0)
            return True

    def wait_ptp(self):
        """Block until the PTP ends; False if the server stops first."""
        while not self._ptp_done.wait(0.05):
            if self._stop.is_set():
                return False
        return True

    def set_mode(self, old, new):
        """Switch mode old -> new; False when the current mode is not old."""
        with self._lock:
            if self._mode != old:
                return False
            self._mode = new
            self._servo_target = self._joints.copy()
            return True

    def set_servo_target(self, target):
        """Servo destination = target clamped around the current joints; False if not servo."""
        arrival = time.time()
        with self._lock:
            if self._mode != "servo":
                return False
            lim = self.servo_step_limit
            self._servo_target = np.clip(target, self._joints - lim, self._joints + lim)
            self.last_servo_time = time.monotonic()
        if self.on_servo_command is not None:
            self.on_servo_command(np.array(target, dtype=float), arrival)
        return True

    def wait_servo_settled(self, timeout=2.0):
        """Let the joints reach the last servo destination (at most 0.07 rad away)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not self._stop.is_set():
            with self._lock:
                if np.allclose(self._joints, self._servo_target, atol=1e-9, rtol=0.0):
                    return
            time.sleep(0.001)
