"""KukaTWS.csv: the thesis's T_KUKA^WS chain and its reader."""

import numpy as np
import pytest

from kuka.ws_center import (
    WS_CENTER_FILE,
    WsCenterError,
    read_ws_center,
    thesis_ws_center,
    write_ws_center,
)


def test_committed_file_is_the_thesis_chain_in_metres():
    T = read_ws_center()
    np.testing.assert_allclose(T, thesis_ws_center(), atol=1e-6)
    np.testing.assert_allclose(T[:3, 3], [0.66, -0.22, 0.089], atol=0.002)


def test_file_is_in_millimetres_as_the_thesis_file():
    rows = np.loadtxt(WS_CENTER_FILE, delimiter=",")
    assert rows.shape == (4, 4)
    assert rows[2, 3] == pytest.approx(88.8575, abs=1e-3)  # no tool length added


def test_round_trip(tmp_path):
    T = thesis_ws_center()
    write_ws_center(tmp_path / "t.csv", T)
    np.testing.assert_allclose(read_ws_center(tmp_path / "t.csv"), T, atol=1e-9)


@pytest.mark.parametrize(
    "text",
    [
        "1,2,3\n4,5,6\n",
        "2,0,0,0\n0,1,0,0\n0,0,1,0\n0,0,0,1\n",
        "-1,0,0,0\n0,1,0,0\n0,0,1,0\n0,0,0,1\n",
    ],
)
def test_bad_files_are_rejected(tmp_path, text):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(WsCenterError, match="bad.csv"):
        read_ws_center(path)
