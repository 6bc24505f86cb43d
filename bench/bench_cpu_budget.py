#!/usr/bin/env python3
"""CPU budget of the whole demo (issue 13 item 1): CPU seconds per node and the system's share.

Runs `scripts/demo.sh` (the full system in simulation with the simulated operator, its own
master on a free port) with the camera at --rgb-rate / --depth-rate (default the thesis's 15 /
10 Hz, Table 5), and samples /proc every 0.25 s: every process below the demo is attributed to
its ROS node (the `__name:=` argument, else the script's name), and its last utime + stime
(children included) is kept, so a node that exits at the end still counts. The share is
(sum of CPU seconds) / (wall seconds x cores) over the demo's run, from start to the report.
The demo's own report (build/demo/report.txt) is appended, latency line included.
The machine's 1-min load average is printed with the figures (a shared machine: other work
competes for the same cores and makes the demo slower, not cheaper).

    scripts/env.sh python bench/bench_cpu_budget.py [--rgb-rate 15 --depth-rate 10] [ARGS...]

Extra ARGS go to full_system.launch (e.g. haptic_feedback:=false camera_calibration:=false).
Writes docs/bench/cpu_budget.md (--out). Target: <= 60 % of the two cores.
"""

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "bench" / "cpu_budget.md"
TICK = os.sysconf("SC_CLK_TCK")
TARGET_SHARE = 0.60


def read_stat(pid):
    """(ppid, utime + stime [s] of the process itself) or None if it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2 :].split()
    # fields[1] = ppid; utime, stime are fields 14, 15 of stat (1-based). Not cutime: the
    # children are sampled themselves (their last sample counts), so it would count them twice
    ticks = int(fields[11]) + int(fields[12])
    return int(fields[1]), ticks / TICK


def node_name(pid):
    """The ROS node name of a process (its __name:= argument) or its program's name."""
    try:
        argv = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
    except OSError:
        return None
    args = [a.decode(errors="replace") for a in argv if a]
    for a in args:
        if a.startswith("__name:="):
            return a[len("__name:=") :]
    for a in args[1:]:
        if a.endswith(".py") or ("/" in a and not a.startswith("-")):
            return Path(a).name
    return Path(args[0]).name if args else None


def descendants(root):
    """Pids of every process below ``root`` (included)."""
    children = {}
    for entry in os.scandir("/proc"):
        if entry.name.isdigit():
            st = read_stat(entry.name)
            if st is not None:
                children.setdefault(st[0], []).append(int(entry.name))
    found, todo = [], [root]
    while todo:
        pid = todo.pop()
        found.append(pid)
        todo.extend(children.get(pid, []))
    return found


def machine_busy():
    """(busy, total) jiffies of the whole machine from /proc/stat."""
    v = [int(x) for x in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    idle = v[3] + v[4]
    return sum(v) - idle, sum(v)


def run(demo_args, period=0.25):
    """Run the demo; returns (wall s, {node: cpu s}, machine busy share, exit status)."""
    proc = subprocess.Popen(
        ["scripts/demo.sh", *demo_args], cwd=ROOT, start_new_session=True, text=True
    )
    cpu, names = {}, {}
    busy0, total0 = machine_busy()
    t0 = time.monotonic()
    while proc.poll() is None:
        for pid in descendants(proc.pid):
            st = read_stat(pid)
            if st is None:
                continue
            name = node_name(pid)  # each time: rosrun execs the node in the same process
            if name is not None:
                names[pid] = name
            cpu[pid] = st[1]
        time.sleep(period)
    wall = time.monotonic() - t0
    busy1, total1 = machine_busy()
    per_node = {}
    for pid, seconds in cpu.items():
        name = names.get(pid, "?")
        per_node[name] = per_node.get(name, 0.0) + seconds
    return wall, per_node, (busy1 - busy0) / max(total1 - total0, 1), proc.returncode


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rgb-rate", type=float, default=15.0, help="camera RGB rate [Hz]")
    parser.add_argument("--depth-rate", type=float, default=10.0, help="camera depth rate [Hz]")
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("launch_args", nargs="*", help="more full_system.launch arguments")
    args = parser.parse_args()
    demo_args = [
        f"camera_rgb_rate:={args.rgb_rate:g}",
        f"camera_depth_rate:={args.depth_rate:g}",
        *args.launch_args,
    ]
    load_before = os.getloadavg()[0]
    wall, per_node, machine, status = run(demo_args)
    load_after = os.getloadavg()[0]
    cores = os.cpu_count()
    shells = {"demo.sh", "bash", "sleep", "roslaunch", "rosmaster", "rosout", "python"}
    total = sum(per_node.values())
    share = total / (wall * cores)
    lines = [
        "## CPU budget of the demo (bench/bench_cpu_budget.py)",
        "",
        f"`scripts/demo.sh {' '.join(demo_args)}`: {wall:.1f} s from start to the report, "
        f"{cores} cores; 1-min load average {load_before:.2f} before, {load_after:.2f} after "
        f"(the whole machine was {machine * 100:.0f} % busy meanwhile, this demo included).",
        "",
        "| node | CPU [s] | share of the cores [%] |",
        "|---|---|---|",
    ]
    for name, seconds in sorted(per_node.items(), key=lambda kv: -kv[1]):
        if seconds < 0.05:
            continue
        tag = " (launch machinery)" if name in shells else ""
        lines.append(f"| {name}{tag} | {seconds:.1f} | {seconds / (wall * cores) * 100:.1f} |")
    verdict = "met" if share <= TARGET_SHARE else "NOT met"
    lines += [
        f"| **whole system** | **{total:.1f}** | **{share * 100:.1f}** |",
        "",
        f"Target: the whole demo <= {TARGET_SHARE * 100:.0f} % of the cores: {verdict}. "
        f"Demo exit status {status}.",
        "",
    ]
    report = ROOT / "build" / "demo" / "report.txt"
    if report.exists():
        lines += ["The demo's report:", "", "```", report.read_text().rstrip(), "```", ""]
    text = "\n".join(lines)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    return 0 if status == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
