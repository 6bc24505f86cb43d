#!/usr/bin/env python3
"""Sum the JUnit XML results of pytest, catkin run_tests and rostest into one line.

Usage: summarize_tests.py DIR [DIR ...]. Exits 1 on any failure or error, or when no test ran.
"""

import sys
import xml.etree.ElementTree as ET
from pathlib import Path


def count(path):
    """Return (tests, failures, errors, skipped) of one JUnit XML file."""
    root = ET.parse(path).getroot()
    suites = [root] if root.tag == "testsuite" else list(root.iter("testsuite"))
    totals = [0, 0, 0, 0]
    for suite in suites:
        for i, key in enumerate(("tests", "failures", "errors", "skipped")):
            totals[i] += int(float(suite.get(key, 0) or 0))
    return totals


def main(argv):
    totals = [0, 0, 0, 0]
    for directory in argv[1:]:
        for path in sorted(Path(directory).rglob("*.xml")):
            try:
                counts = count(path)
            except ET.ParseError as exc:
                print(f"unreadable result {path}: {exc}")
                totals[2] += 1
                continue
            totals = [a + b for a, b in zip(totals, counts, strict=True)]
            if counts[1] or counts[2]:
                print(f"  failing: {path}")
    tests, failures, errors, skipped = totals
    failed = failures + errors
    passed = tests - failed - skipped
    print(f"tests: {passed} passed, {failed} failed, {skipped} skipped")
    return 1 if failed or tests == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
