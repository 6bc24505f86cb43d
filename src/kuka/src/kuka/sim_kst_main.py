"""The main thread of the simulated KST server (the real one's MatlabToolboxServer.run).

A mixin of kuka.sim_iiwa.SimIiwaServer (it uses the server's state under its condition
variable): it takes its commands from the slot the reader fills (kuka.sim_kst_session) only
while no motion runs, and runs the motions itself, as the real main thread does:
- `startDirectServoJoints`: `done`, then after servo_start_delay the copy of the measured joints
  into the target (an earlier `jp` is lost) and the servo loop, kuka.servo_law.servo_step once
  per elapsed 1 ms cycle within the joint speed limits, until the reader clears the servo flag
  (`stopDirectServoJoints`, `end`); a destination beyond a joint limit ends the servo;
- `doPTPinJS`: `done`, then a synchronous joint-space PTP at constant speed to the target at
  jRelVel, then (the slot cleared) `done`; `nak` instead when jRelVel is outside (0, 1] or the
  target beyond a joint limit;
- `jRelVel_v_` (any number; `nak` when none), `Eef_pos`, and zeros for torques and forces.
Any error of a command is answered `nak` (the real main loop's catch-all).
"""

import time

import numpy as np

from kuka.java_numbers import JavaNumberFormatError, java_parse_double
from kuka.kst_client import N_JOINTS
from kuka.servo_law import SERVO_CYCLE, servo_step

MAX_CATCH_UP = 200  # servo cycles applied at once at most (a longer stall is lost time)
# The servo thread's wake-up period [s]. The law runs in exact 1 ms cycles whenever anything
# reads the joints or stores a target (_advance_servo), so this thread only keeps an idle
# servo current and ends it on a refused destination: waking it every 1 ms cost sim_iiwa
# about a tenth of a core in thread switches (bench_cpu_budget.py) and changed no joint value.
SERVO_WAKE = 0.005


class _CommandError(Exception):
    """An exception of the server's main thread: answered `nak`."""


class KstMainThread:
    """The main-thread half of SimIiwaServer (see the module docstring)."""

    def _reply(self, text):
        session = self._session
        if session is not None:
            session.send(text)

    def _take_command(self):
        """The slot's main-thread command (taken out of the slot); None when shutting down."""
        with self._cond:
            while not self._done():
                line = self._slot
                if line is not None and _is_main_command(line):
                    self._slot = None
                    return line
                seen = self._slot_version
                while self._slot_version == seen and not self._done():
                    self._cond.wait(0.1)
            return None

    def _done(self):
        return self._stop.is_set() or self.app_state == "terminated"

    def _main_loop(self):
        while not self._done():
            line = self._take_command()
            if line is None:
                continue
            try:
                self._handle(line)
            except _CommandError:
                self._reply("nak")
            except Exception as e:  # the real main loop's catch-all: nak, and go on
                self.servo_end_reason = f"main thread error: {e!r}"
                self._reply("nak")

    def _handle(self, line):
        if line.startswith("startDirectServoJoints"):
            self._run_servo()
        elif line.startswith("doPTPinJS"):
            self._run_ptp()
        elif line.startswith("jRelVel"):
            fields = [t for t in line.split("_") if t]
            try:
                value = java_parse_double(fields[1] if len(fields) > 1 else fields[0])
            except JavaNumberFormatError as e:
                raise _CommandError(str(e)) from e
            with self._cond:
                self._rel_vel = value
            self._reply("done")
        elif line.startswith(("Torques_ext_J", "Torques_m_J")):
            self._reply(self.zeros_reply(N_JOINTS))
        elif line == "Eef_pos":
            self._reply(self.eef_reply())
        elif line in ("Eef_force", "Eef_moment"):
            self._reply(self.zeros_reply(3))

    def _sleep_until(self, t):
        while (left := t - time.monotonic()) > 0 and not self._stop.is_set():
            time.sleep(min(left, 0.01))

    def _run_servo(self):
        with self._cond:
            self._mode, self._servo_flag = "servo", True
            self._servo_wake.clear()
        try:
            self._reply("done")  # before the servo is active, as the real server
            active_at = time.monotonic() + self.servo_start_delay
            self._sleep_until(active_at)
            with self._cond:  # the copy overwrites a target that came before it
                if self._jpos_time is None or self._jpos_time < active_at:
                    self._jpos = self._joints.copy()
                self._servo_active = True
                self._servo_t0, self._servo_cycles = time.monotonic(), 0
            while not self._stop.is_set():  # woken at once when the servo must end
                self._servo_wake.wait(max(1.0 / self.rate, SERVO_WAKE))
                with self._cond:
                    if not self._servo_flag or not self._advance_servo():
                        return
        finally:
            with self._cond:
                self._mode, self._servo_active, self._servo_flag = "idle", False, False
                self._cond.notify_all()

    def _advance_servo(self, now=None):
        """Under the lock: the law once per 1 ms cycle elapsed since the last call, with the
        target that held during them (the reader calls this before it stores a new target and
        before it reads the joints, so a late wake-up of this thread changes nothing); False
        when a destination beyond a joint limit ends the servo."""
        if not (self._servo_active and self._servo_flag):
            return True
        now = time.monotonic() if now is None else now
        total = int((now - self._servo_t0) / SERVO_CYCLE)
        if total <= self._servo_cycles:  # `now` taken before another thread advanced further
            return True
        due, self._servo_cycles = min(total - self._servo_cycles, MAX_CATCH_UP), total
        max_step = self.model.velocity_limits * SERVO_CYCLE
        q = self._joints
        for _ in range(due):
            q = servo_step(q, self._jpos, max_step)
        if not self.model.within_limits(q):  # a refused destination: the servo ends
            self.servo_end_reason = "a servo destination beyond a joint limit"
            self._clear_servo_flag()
            return False
        self._joints = q
        return True

    def _run_ptp(self):
        self._reply("done")  # accepted
        with self._cond:
            target, rel_vel, start = self._jpos.copy(), self._rel_vel, self._joints.copy()
        if not (0.0 < rel_vel <= 1.0):
            raise _CommandError(f"setJointVelocityRel({rel_vel}): allowed (0, 1]")
        if not self.model.within_limits(target):
            raise _CommandError(f"PTP target {target.tolist()} beyond the joint limits")
        delta = target - start
        duration = float(np.max(np.abs(delta) / (rel_vel * self.model.velocity_limits)))
        with self._cond:
            self._mode = "ptp"
        t0 = time.monotonic()
        while not self._stop.is_set():
            time.sleep(1.0 / self.rate)
            s = 1.0 if duration <= 0 else min((time.monotonic() - t0) / duration, 1.0)
            with self._cond:
                self._joints = start + delta * s
            if s >= 1.0:
                break
        with self._cond:
            self._mode, self._slot = "idle", None  # the end of a PTP clears the slot
            self._cond.notify_all()
        self._reply("done")


def _is_main_command(line):
    """Lines the server's main thread acts on (all others are the reader's or ignored)."""
    return line.startswith(
        ("startDirectServoJoints", "doPTPinJS", "jRelVel", "Torques_ext_J", "Torques_m_J")
    ) or line in ("Eef_pos", "Eef_force", "Eef_moment")
