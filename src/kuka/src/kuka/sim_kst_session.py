"""One client connection of the simulated iiwa: reads KST command lines, answers each one.

The parsing and the answers live here, the motion in kuka.sim_iiwa.SimIiwaServer. Replies:
`done`, `nak`, or values `v1_..._vn_`; `doPTPinJS` is answered `done` twice (accepted, ended).
"""

import numpy as np

from kuka.kst_client import N_JOINTS

LINE_LIMIT = 1024  # bytes; the longest command (jp with 7 values) is about 80


def parse_numbers(fields, count):
    """`count` finite floats from the fields, or None (malformed, NaN, inf)."""
    if len(fields) != count:
        return None
    try:
        values = np.array([float(f) for f in fields])
    except ValueError:
        return None
    return values if np.all(np.isfinite(values)) else None


def split_command(line):
    """'jp_1_2_' -> ('jp', ['1', '2']); the trailing '_' of a command with values is optional."""
    name, _, rest = line.partition("_")
    fields = rest[:-1].split("_") if rest.endswith("_") else rest.split("_")
    return name, ([] if rest == "" else fields)


class SimKstSession:
    """Serves one connected socket until `end`, a disconnect, a fault or the server's stop."""

    def __init__(self, server, conn):
        self.server, self.conn = server, conn
        self.rx = bytearray()
        self.rel_vel = None  # set by jRelVel
        self.ptp_target = None  # set by jp while idle
        conn.settimeout(0.1)

    def run(self):
        while (line := self._read_line()) is not None:
            self.server.commands_received += 1
            n = self.server.commands_received
            fault = self.server.fault
            if n >= fault.get("drop_after", n + 1):
                return
            if n >= fault.get("mute_after", n + 1):
                continue
            if n >= fault.get("nak_after", n + 1):
                replies = ["nak"]
            elif line == "end":
                return
            else:
                replies = self.handle(line)
            if not self._send(replies):
                return

    def _read_line(self):
        while (end := self.rx.find(b"\n")) < 0:
            if self.server.stopping or len(self.rx) > LINE_LIMIT:
                return None
            try:
                chunk = self.conn.recv(4096)
            except TimeoutError:
                continue
            except OSError:
                return None
            if not chunk:
                return None
            self.rx += chunk
        line = bytes(self.rx[:end])
        del self.rx[: end + 1]
        return line.decode("ascii", errors="replace").strip()

    def _send(self, replies):
        """Send each reply; a reply that is a callable is evaluated first (PTP's end)."""
        try:
            for reply in replies:
                text = reply() if callable(reply) else reply
                if text is None:
                    return False
                self.conn.sendall(text.encode("ascii") + b"\n")
        except OSError:
            return False
        return True

    def handle(self, line):
        """The reply lines to one command line."""
        server = self.server
        name, fields = split_command(line)
        if line == "getJointsPositions":
            return [server.joints_reply()]
        if line == "Eef_pos":
            return [server.eef_reply()]
        if name == "jRelVel":
            values = parse_numbers(fields, 1)
            if values is None or not 0.0 < values[0] <= 1.0:
                return ["nak"]
            self.rel_vel = float(values[0])
            return ["done"]
        if name == "jp":
            target = parse_numbers(fields, N_JOINTS)
            if target is None or not server.within_limits(target):
                return ["nak"]
            if server.mode == "servo":
                return ["done" if server.set_servo_target(target) else "nak"]
            if server.mode != "idle":
                return ["nak"]
            self.ptp_target = target
            return ["done"]
        if line == "doPTPinJS":
            if self.ptp_target is None or self.rel_vel is None:
                return ["nak"]
            target, self.ptp_target = self.ptp_target, None
            if not server.begin_ptp(target, self.rel_vel):
                return ["nak"]
            return ["done", lambda: "done" if server.wait_ptp() else None]
        if line == "startDirectServoJoints":
            return ["done" if server.set_mode("idle", "servo") else "nak"]
        if line == "stopDirectServoJoints":
            if server.mode != "servo":
                return ["nak"]
            server.wait_servo_settled()
            return ["done" if server.set_mode("servo", "idle") else "nak"]
        return ["nak"]
