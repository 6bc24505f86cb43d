"""The reader thread of the simulated KST server (the real one's BackgroundTask), one client.

Every line (split at "\\n"; a trailing "\\r" is dropped, nothing else is stripped) first goes
into the server's command slot (kuka.sim_iiwa.SimIiwaServer.post), then, by prefix, as the real
reader does:
- `end...`: ends the session (the server then terminates the application);
- `jp_` (and `jpJP_`, `jpEEfP_`, `jpExT_`, `jpMT_`): up to 7 numbers into the joint target,
  answered `done` (or the joints, the flange pose, zero torques); `jf_`: the same, no answer;
- `stopDirectServoJoints...`: ends the servo, `done` at once in any mode;
- `getJointsPositions...`: the measured joints;
- `cArtixanPosition...`: `done` (Cartesian targets are not simulated);
- anything else (an empty line, an unknown command, the main thread's commands): no answer
  here; the main thread acts on its own commands from the slot.
A number the reader cannot parse (Double.parseDouble) kills the real reader thread: from then
on nothing is answered and the socket stays open (outcome "dead").
"""

import threading

from kuka.java_numbers import JavaNumberFormatError, java_parse_double, java_tokens
from kuka.kst_client import N_JOINTS

LINE_LIMIT = 65536  # bytes without a newline: treated as a broken client
JP_REPLIES = ("jp_", "jpJP_", "jpEEfP_", "jpExT_", "jpMT_", "jpEEfFrelEEF_")


def parse_java_numbers(line, count):
    """The first `count` numbers after the command name (StringTokenizer "_", parseDouble)."""
    return [java_parse_double(t) for t in java_tokens(line)[1 : 1 + count]]


class SimKstSession:
    """Reads one connected socket until `end`, a disconnect, a fault or the server's stop."""

    def __init__(self, server, conn):
        self.server, self.conn = server, conn
        self.rx = bytearray()
        self._send_lock = threading.Lock()
        conn.settimeout(0.1)

    def run(self):
        """ "end" (the client sent `end`), "closed" (disconnect, fault) or "dead" (see above)."""
        while (line := self._read_line()) is not None:
            self.server.commands_received += 1
            n = self.server.commands_received
            fault = self.server.fault
            if n >= fault.get("drop_after", n + 1):
                return "closed"
            if n >= fault.get("mute_after", n + 1):
                continue
            if n >= fault.get("nak_after", n + 1):
                self.send("nak")
                continue
            try:
                if self.handle(line) == "end":
                    return "end"
            except JavaNumberFormatError:
                return "dead"
        return "closed"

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
        return line.decode("latin-1").removesuffix("\r")

    def send(self, text):
        """One reply line; False when the client is gone (the real server ignores that)."""
        try:
            with self._send_lock:
                self.conn.sendall(text.encode("ascii") + b"\n")
        except OSError:
            return False
        return True

    def handle(self, line):
        """Act on one line as the real reader does; "end" when the session must end."""
        server = self.server
        server.post(line)
        if line.startswith("jf_"):
            server.set_jpos(parse_java_numbers(line, N_JOINTS))
            server.clear_slot()
        elif line.startswith("end"):
            return "end"
        elif line.startswith("jp"):
            prefix = next((p for p in JP_REPLIES if line.startswith(p)), None)
            if prefix is not None:
                server.set_jpos(parse_java_numbers(line, N_JOINTS))
                server.clear_slot()
                self.send(self._jp_reply(prefix))
        elif line.startswith("cArtixanPosition"):
            parse_java_numbers(line, 6)
            server.clear_slot()
            self.send("done")
        elif line.startswith("stopDirectServoJoints"):
            server.stop_servo()
            server.clear_slot()
            self.send("done")
        elif line.startswith("getJointsPositions"):
            server.clear_slot()
            self.send(server.joints_reply())
        return None

    def _jp_reply(self, prefix):
        server = self.server
        if prefix == "jpJP_":
            return server.joints_reply()
        if prefix == "jpEEfP_":
            return server.eef_reply()
        if prefix == "jpEEfFrelEEF_":
            return server.zeros_reply(3)
        if prefix in ("jpExT_", "jpMT_"):
            return server.zeros_reply(N_JOINTS)
        return "done"
