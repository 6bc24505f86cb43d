"""The test gate: scripts/summarize_tests.py fails on failures, errors and on no tests at all."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "summarize_tests.py"


def run(tmp_path, *suites):
    for i, (tests, failures, errors, skipped) in enumerate(suites):
        (tmp_path / f"r{i}.xml").write_text(
            f'<testsuite tests="{tests}" failures="{failures}" errors="{errors}" '
            f'skipped="{skipped}"/>'
        )
    return subprocess.run(
        [sys.executable, str(SCRIPT), str(tmp_path)], capture_output=True, text=True
    )


def test_all_passing_exits_zero_with_counts(tmp_path):
    result = run(tmp_path, (3, 0, 0, 1), (2, 0, 0, 0))
    assert result.returncode == 0
    assert result.stdout.strip().endswith("tests: 4 passed, 0 failed, 1 skipped")


def test_a_failure_or_an_error_exits_non_zero(tmp_path):
    result = run(tmp_path, (3, 1, 0, 0), (2, 0, 1, 0))
    assert result.returncode == 1
    assert "tests: 3 passed, 2 failed, 0 skipped" in result.stdout


def test_no_test_at_all_is_a_failure(tmp_path):
    assert run(tmp_path).returncode == 1


def test_pytest_testsuites_root_is_read(tmp_path):
    (tmp_path / "p.xml").write_text(
        '<testsuites><testsuite tests="5" failures="0" errors="0" skipped="0"/></testsuites>'
    )
    result = subprocess.run(
        [sys.executable, str(SCRIPT), str(tmp_path)], capture_output=True, text=True
    )
    assert "tests: 5 passed, 0 failed, 0 skipped" in result.stdout
