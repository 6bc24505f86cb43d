#!/usr/bin/env bash
# `make test`: lint, unit tests (pytest, no roscore), rostest integration tests; one summary.
# Assumes scripts/setup.sh has run (the Makefile does that first).
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
# shellcheck disable=SC1091
set +u; source scripts/env.sh; set -u
RESULTS="$ROOT/build/test_results"
rm -rf "$RESULTS" && mkdir -p "$RESULTS/unit" "$RESULTS/integration"
status=0

echo "== lint (ruff, ruff.toml)"
if ruff check . && ruff format --check --quiet . ; then echo "lint: clean"; else echo "lint: FAILED"; status=1; fi

echo "== unit tests (pytest)"
unit_dirs=(src/*/test/unit tests/unit)
python -m pytest -q -p no:cacheprovider --junitxml="$RESULTS/unit/pytest.xml" "${unit_dirs[@]}" \
  || status=1

echo "== rostests (catkin_make run_tests: src/*/test/*.test and tests/*.test)"
catkin_make run_tests -DPYTHON_EXECUTABLE="$ROOT/.venv/bin/python" >"$ROOT/build/run_tests.log" 2>&1 \
  || { echo "run_tests did not complete, see build/run_tests.log"; status=1; }
# run_tests exits 0 when tests fail: catkin_test_results is the gate.
catkin_test_results build/test_results --verbose >"$ROOT/build/catkin_test_results.log" 2>&1 \
  || { grep -E "Summary|FAIL|ERROR" "$ROOT/build/catkin_test_results.log" | head -20; status=1; }
tail -n 1 "$ROOT/build/catkin_test_results.log"

echo "== summary"
python scripts/summarize_tests.py "$RESULTS" || status=1
exit $status
