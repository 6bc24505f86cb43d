"""Client of the KUKA Sunrise Toolbox (KST) server: the iiwaPy3 operations the thesis uses.

Protocol (docs/kst.md): plain TCP, the robot is the server (port 30001); one ASCII command per
line ending "\\n", fields joined by "_", numbers rounded to 1e-4. Replies are `done`, `nak`,
`interrupted` or values `v1_v2_..._vn_`. Every read has a timeout; a reply that is not the
expected one raises KstProtocolError naming the command, a lost or silent connection raises
KstConnectionError (and the client closes its socket: the stream is no longer in step).
Joint positions are (7,) arrays in rad; the flange pose is x, y, z [mm], A, B, C [rad].
"""

import contextlib
import socket
import time

import numpy as np

N_JOINTS = 7
LINE_LIMIT = 4096  # bytes; a longer reply is malformed


class KstError(Exception):
    """Base of the KST client's errors."""


class KstProtocolError(KstError):
    """`nak`, `interrupted` or a malformed reply; the message names the command and the reply."""


class KstConnectionError(KstError):
    """Cannot connect, no reply within the timeout, or the connection was lost."""


def format_number(value):
    """A number as the KST server reads it: rounded to 1e-4."""
    return f"{float(value):.4f}"


def check_joints(jpos, name="jpos", position_limits=None):
    """jpos as a finite (7,) float array [rad], or ValueError naming the bad value."""
    try:
        q = np.asarray(jpos, dtype=float).reshape(-1)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name} = {jpos!r}: expected {N_JOINTS} numbers [rad]") from e
    if q.shape != (N_JOINTS,):
        raise ValueError(f"{name} has {q.size} values: expected {N_JOINTS} joint positions [rad]")
    if not np.all(np.isfinite(q)):
        raise ValueError(f"{name} = {q.tolist()}: every joint position must be finite")
    if position_limits is not None:
        rounded = np.round(q, 4)  # what the server will receive
        beyond = np.abs(rounded) > np.asarray(position_limits, dtype=float)
        if np.any(beyond):
            i = int(np.argmax(beyond))
            raise ValueError(
                f"{name}[{i}] = {q[i]:.4f} rad is beyond the joint limit "
                f"+-{position_limits[i]:.4f} rad"
            )
    return q


def parse_values(command, reply, count):
    """The `count` numbers of a values reply `v1_..._vn_`, or KstProtocolError."""
    fields = reply[:-1].split("_") if reply.endswith("_") else reply.split("_")
    try:
        values = np.array([float(f) for f in fields])
    except ValueError:
        values = None
    if values is None or values.shape != (count,) or not np.all(np.isfinite(values)):
        raise KstProtocolError(f"{command}: expected {count} numbers, got reply {reply!r}")
    return values


class KstClient:
    """One TCP connection to a KST server (the robot's MATLAB Toolbox Server or SimIiwaServer).

    host, port: the server; timeout [s]: every read; connect_timeout [s]: connect() retries
    until then; ptp_timeout [s]: the wait for the end of a PTP motion. position_limits
    (optional, (7,) rad): refuse joint targets beyond them before sending.
    """

    def __init__(
        self,
        host,
        port=30001,
        timeout=2.0,
        connect_timeout=10.0,
        ptp_timeout=120.0,
        position_limits=None,
    ):
        for name, value in (
            ("timeout", timeout),
            ("connect_timeout", connect_timeout),
            ("ptp_timeout", ptp_timeout),
        ):
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: must be a positive number of seconds")
        if not (isinstance(port, int | np.integer) and 0 < port < 65536):
            raise ValueError(f"port = {port!r}: must be an integer in 1..65535")
        self.host, self.port = host, port
        self.timeout, self.connect_timeout, self.ptp_timeout = timeout, connect_timeout, ptp_timeout
        self.position_limits = None if position_limits is None else np.asarray(position_limits)
        self._sock = None
        self._rx = bytearray()

    # --- connection -------------------------------------------------------------------------
    @property
    def connected(self):
        return self._sock is not None

    def connect(self):
        """Connect, retrying until connect_timeout (the robot's server may not listen yet)."""
        if self._sock is not None:
            return
        deadline = time.monotonic() + self.connect_timeout
        while True:
            remaining = deadline - time.monotonic()
            try:
                sock = socket.create_connection(
                    (self.host, self.port), timeout=max(0.05, min(self.timeout, remaining))
                )
                break
            except OSError as e:
                if time.monotonic() + 0.1 >= deadline:
                    raise KstConnectionError(
                        f"cannot connect to the KST server {self.host}:{self.port} within "
                        f"{self.connect_timeout} s: {e}"
                    ) from e
                time.sleep(0.1)
        # Small synchronous messages: without TCP_NODELAY, Nagle's algorithm can delay them.
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        sock.settimeout(self.timeout)
        self._sock, self._rx = sock, bytearray()

    def close(self):
        """Send `end` (if connected) and close; idempotent, never raises."""
        if self._sock is None:
            return
        with contextlib.suppress(OSError):  # the server may already be gone
            self._sock.sendall(b"end\n")
        self._drop()

    def _drop(self):
        sock, self._sock = self._sock, None
        if sock is not None:
            sock.close()

    def __enter__(self):
        self.connect()
        return self

    def __exit__(self, *exc):
        self.close()

    # --- one exchange -----------------------------------------------------------------------
    def _send(self, command):
        if self._sock is None:
            raise KstConnectionError(f"{command}: not connected to {self.host}:{self.port}")
        try:
            self._sock.sendall(command.encode("ascii") + b"\n")
        except OSError as e:
            self._drop()
            raise KstConnectionError(f"{command}: connection lost while sending: {e}") from e

    def _read_reply(self, command, timeout):
        """One reply line (without the newline) within `timeout` [s]."""
        deadline = time.monotonic() + timeout
        while (end := self._rx.find(b"\n")) < 0:
            if len(self._rx) > LINE_LIMIT:
                self._drop()
                raise KstProtocolError(f"{command}: reply longer than {LINE_LIMIT} bytes")
            remaining = deadline - time.monotonic()
            try:
                if remaining <= 0:
                    raise TimeoutError
                self._sock.settimeout(remaining)
                chunk = self._sock.recv(4096)
            except TimeoutError as e:
                self._drop()
                raise KstConnectionError(f"{command}: no reply within {timeout} s") from e
            except OSError as e:
                self._drop()
                raise KstConnectionError(f"{command}: connection lost: {e}") from e
            if not chunk:
                self._drop()
                raise KstConnectionError(f"{command}: the server closed the connection")
            self._rx += chunk
        line = bytes(self._rx[:end])
        del self._rx[: end + 1]
        return line.decode("ascii", errors="replace").strip()

    def _expect_done(self, command, timeout=None):
        reply = self._read_reply(command, self.timeout if timeout is None else timeout)
        if reply != "done":
            raise KstProtocolError(f"{command}: expected 'done', got reply {reply!r}")

    def _command(self, command):
        self._send(command)
        self._expect_done(command)

    def _query(self, command, count):
        self._send(command)
        return parse_values(command, self._read_reply(command, self.timeout), count)

    @staticmethod
    def _jp_command(q):
        return "jp_" + "".join(format_number(v) + "_" for v in q)

    # --- the iiwaPy3 operations -------------------------------------------------------------
    def getJointsPositions(self):
        """Measured joint positions (7,) [rad]."""
        return self._query("getJointsPositions", N_JOINTS)

    def getEEFPos(self):
        """Flange pose (6,) in the robot base: x, y, z [mm], A, B, C [rad] (KUKA ZYX)."""
        return self._query("Eef_pos", 6)

    def movePTPJointSpace(self, jpos, relVel):
        """PTP to jpos (7,) [rad] at relVel in (0, 1] of the joint speed; blocks until the end."""
        q = check_joints(jpos, "jpos", self.position_limits)
        try:
            rel = float(relVel)
        except (TypeError, ValueError):
            rel = float("nan")
        if not (np.isfinite(rel) and 0.0 < rel <= 1.0):
            raise ValueError(f"relVel = {relVel!r}: must be in (0, 1]")
        self._command(f"jRelVel_{format_number(rel)}_")
        self._command(self._jp_command(q))
        self._command("doPTPinJS")  # accepted
        self._expect_done("doPTPinJS (motion end)", self.ptp_timeout)

    def realTime_startDirectServoJoints(self):
        """Enter soft real-time joint servo (then sendJointsPositions, then stop)."""
        self._command("startDirectServoJoints")

    def sendJointsPositions(self, jpos):
        """One servo step to jpos (7,) [rad]; waits for `done`. The server limits the step."""
        self._command(self._jp_command(check_joints(jpos, "jpos", self.position_limits)))

    def realTime_stopDirectServoJoints(self):
        """Leave the joint servo."""
        self._command("stopDirectServoJoints")
