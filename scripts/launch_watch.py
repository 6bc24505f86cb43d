#!/usr/bin/env python3
"""Tell whether a roslaunch run lost a node: roslaunch itself exits 0 when a required node died.

Usage (the command's output goes to LOG, roslaunch's own lines included):
  scripts/launch_watch.py --log LOG [--any] -- roslaunch ARGS...   run, then judge
  scripts/launch_watch.py --check LOG [--any]                      judge a finished log
Exit status: the command's own when it failed, else 1 when a required node died or a node
could not be launched (with --any: any node that died with a non-zero exit code), else 0.
The verdict is one line on stderr naming the node, its exit code and its last FATAL/ERROR
line. Importable (scripts/ on sys.path): failure(text, any_node=False) -> str | None, deaths.
"""

import argparse
import re
import signal
import subprocess
import sys
from pathlib import Path

_ANSI = re.compile(r"\x1b\[[0-9;]*m|\x1b\][^\x07]*\x07")
_REQUIRED = re.compile(r"REQUIRED process \[(?P<node>[^\]]+)\] has died!")
_DIED = re.compile(
    r"(?:\[(?P<node>[^\]]+)\] )?process has died \[pid \d+, exit code (?P<code>-?\d+), "
    r"cmd (?P<cmd>[^\]]*)\]"
)
_CANNOT = re.compile(r"ERROR: cannot launch node of type \[(?P<type>[^\]]+)\]: (?P<why>.*)")


def deaths(text):
    """[(node, exit code, required, node log path or None)] of the died nodes in roslaunch's
    output, in order; node names as roslaunch prints them (name-N)."""
    lines = _ANSI.sub("", text).splitlines()
    out, required = [], None
    for line in lines:
        m = _REQUIRED.search(line)
        if m:
            required = m.group("node")
        m = _DIED.search(line)
        if m:
            node = m.group("node") or required
            log = re.search(r"__log:=(\S+)", m.group("cmd"))
            out.append((node, int(m.group("code")), node == required, log and log.group(1)))
            if node == required:
                required = None
    return out


def _last_error(log_path):
    if not log_path or not Path(log_path).is_file():
        return ""
    lines = [ln for ln in Path(log_path).read_text(errors="replace").splitlines() if ln.strip()]
    bad = [ln for ln in lines if any(k in ln for k in ("[FATAL]", "[CRITICAL]", "[ERROR]"))]
    return (bad or lines or [""])[-1].strip()


def _screen_error(clean, node):
    """The node's last line printed before roslaunch reported its death (output=screen)."""
    for marker in (f"REQUIRED process [{node}]", f"[{node}] process has died"):
        if marker in clean:
            before = clean.split(marker, 1)[0].splitlines()
            break
    else:
        return ""
    own = ("process[", "started core", "setting /run_id", "ROS_MASTER_URI", "=====")
    lines = [ln.strip("= ").strip() for ln in before if ln.strip()]
    lines = [ln for ln in lines if ln and not ln.startswith(own)]
    bad = [ln for ln in lines if "FATAL" in ln or "ERROR" in ln]
    return (bad or lines or [""])[-1]


def failure(text, any_node=False):
    """The verdict line, or None when no required node died and every node could launch."""
    clean = _ANSI.sub("", text)
    m = _CANNOT.search(clean)
    if m:
        return f"a node could not be launched: {m.group('type')}: {m.group('why').strip()}"
    for node, code, required, log in deaths(text):
        if required or (any_node and code != 0):
            kind = "required node" if required else "node"
            error = _last_error(log) or _screen_error(clean, node)
            return f"{kind} {node} died (exit code {code})" + (f": {error}" if error else "")
    return None


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--log", help="write the command's output here")
    parser.add_argument("--check", help="only judge this finished log")
    parser.add_argument("--any", action="store_true", help="any node dying non-zero fails")
    parser.add_argument("command", nargs=argparse.REMAINDER, help="-- roslaunch ARGS...")
    args = parser.parse_args(argv)
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if args.check:
        status, text = 0, Path(args.check).read_text(errors="replace")
    elif command and args.log:
        with open(args.log, "w", encoding="utf-8") as log:
            child = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT)
            for sig in (signal.SIGINT, signal.SIGTERM):  # stop roslaunch as Ctrl-C does
                signal.signal(sig, lambda *_: child.send_signal(signal.SIGINT))
            status = child.wait()
        text = Path(args.log).read_text(errors="replace")
    else:
        parser.error("give --check LOG, or --log LOG -- COMMAND...")
    verdict = failure(text, args.any)
    if verdict:
        print(f"launch_watch: {verdict}", file=sys.stderr)
    if status != 0:
        return status
    return 1 if verdict else 0


if __name__ == "__main__":
    sys.exit(main())
