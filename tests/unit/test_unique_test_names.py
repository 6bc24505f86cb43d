"""pytest runs every package's unit tests in one session: test module basenames must differ."""

from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_unit_test_basenames_are_unique():
    names = [p.name for p in ROOT.glob("src/*/test/unit/test_*.py")]
    names += [p.name for p in ROOT.glob("tests/unit/test_*.py")]
    assert [n for n, c in Counter(names).items() if c > 1] == []
