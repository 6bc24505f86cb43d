"""Appendix A chain against hand-computed matrices, the CAD config and the CSV files."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from camera.chain import CadConfig, ChainError, compute_chain, m_to_mm, mm_to_m
from camera.csv_files import CsvFormatError, read_matrix, read_points, write_matrix, write_points
from camera.transforms import make_transform, rot_z

CONFIG = Path(__file__).resolve().parents[2] / "config"


def test_cad_mode_by_hand_has_no_r_axis():
    cad = CadConfig.load(CONFIG / "cad.yaml")
    T_kd = read_matrix(CONFIG / "kukaTqr.csv")
    chain = compute_chain(T_kd, cad)
    # By hand: the hole is (65 + 58.1, 0.05) in qr_divot; R_axis corrects the camera only.
    expected = T_kd[:2, :2] @ [123.1, 0.05] + T_kd[:2, 3]
    np.testing.assert_allclose(chain.T_kuka_ws[:2, 3], expected, atol=1e-9)
    assert chain.T_kuka_ws[2, 3] == pytest.approx(88.8575)
    np.testing.assert_allclose(chain.R_axis, np.eye(4), atol=1e-15)
    # The contract's figure: the hole near (0.66, -0.22, 0.089) m in iiwa_link_0.
    np.testing.assert_allclose(mm_to_m(chain.T_kuka_ws)[:3, 3], [0.66, -0.22, 0.089], atol=0.02)


def test_camera_mode_uses_the_measured_pose_with_its_rotation():
    cad = CadConfig.load(CONFIG / "cad.yaml")
    measured = make_transform(rot_z(np.radians(4)), [56.96, 15.09, 0.0])
    chain = compute_chain(np.eye(4), cad, measured)
    c, s = np.cos(np.radians(4)), np.sin(np.radians(4))
    np.testing.assert_allclose(chain.R_axis[:2, :2], [[c, s], [-s, c]], atol=1e-12)
    # R_axis(-4) and the measured +4 deg cancel in rotation; the hole is 58.1 along the
    # measured marker's x: R_axis @ (t + Rz(4) @ (58.1, 0.05)).
    t = rot_z(cad.r_axis) @ (np.array([56.96, 15.09, 0]) + rot_z(np.radians(4)) @ [58.1, 0.05, 0])
    np.testing.assert_allclose(chain.T_kuka_ws[:3, 3], t, atol=1e-9)
    np.testing.assert_allclose(chain.T_kuka_ws[:3, :3], np.eye(3), atol=1e-12)


def test_r_axis_turns_the_thesis_measurement_toward_cad():
    """The sign argument of docs/camera.md: Rz(-4) brings the measured T_DIVOT^CUT's direction
    (+14.8 deg) closer to CAD's x axis; Rz(+4) would take it further away."""
    cad = CadConfig.load(CONFIG / "cad.yaml")
    measured = np.array([56.96, 15.09, 0.0])
    corrected = rot_z(cad.r_axis) @ measured
    wrong = rot_z(-cad.r_axis) @ measured
    angle = lambda v: abs(np.degrees(np.arctan2(v[1], v[0])))  # noqa: E731
    assert angle(corrected) < angle(measured) < angle(wrong)


def test_mm_m_round_trip():
    T = make_transform(rot_z(0.3), [563.5, -153.8, 88.9])
    np.testing.assert_allclose(m_to_mm(mm_to_m(T)), T)
    assert mm_to_m(T)[0, 3] == pytest.approx(0.5635)


def test_every_cad_key_is_used(tmp_path):
    data = yaml.safe_load((CONFIG / "cad.yaml").read_text())
    assert sorted(data) == sorted(CadConfig.KEYS)
    for key in data:
        partial = {k: v for k, v in data.items() if k != key}
        with pytest.raises(ChainError, match=key):
            CadConfig.from_dict(partial)


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [("r_axis_deg", 90.0, "allowed range"), ("cut_to_ws_mm", [1, 2], r"\[x, y, z\]")],
)
def test_bad_cad_values(key, value, message):
    data = yaml.safe_load((CONFIG / "cad.yaml").read_text())
    data[key] = value
    with pytest.raises(ChainError, match=message):
        CadConfig.from_dict(data)
    with pytest.raises(ChainError, match="unknown keys"):
        CadConfig.from_dict({**data, "extra": 1})


def test_csv_round_trips(tmp_path):
    T = make_transform(rot_z(-0.668), [563.51, -153.825, 88.8575])
    write_matrix(tmp_path / "sub" / "KukaTWS.csv", T)
    np.testing.assert_allclose(read_matrix(tmp_path / "sub" / "KukaTWS.csv"), T, atol=1e-6)
    pts = np.array([[1.5, -2.25, 3.0], [4.0, 5.0, 6.0]])
    write_points(tmp_path / "p.csv", pts)
    np.testing.assert_allclose(read_points(tmp_path / "p.csv"), pts)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("1,2,3\n4,5\n", "2 values, expected 3"),
        ("1,2,x\n", "not a number"),
        ("# only a comment\n", "no data rows"),
    ],
)
def test_malformed_point_csv(tmp_path, text, message):
    (tmp_path / "a.csv").write_text(text)
    with pytest.raises(CsvFormatError, match=message):
        read_points(tmp_path / "a.csv")


def test_matrix_csv_errors(tmp_path):
    with pytest.raises(CsvFormatError, match="no such file"):
        read_matrix(tmp_path / "missing.csv")
    (tmp_path / "three.csv").write_text("1,0,0,0\n0,1,0,0\n0,0,1,0\n")
    with pytest.raises(CsvFormatError, match="expected 4"):
        read_matrix(tmp_path / "three.csv")
    (tmp_path / "bad.csv").write_text("2,0,0,0\n0,1,0,0\n0,0,1,0\n0,0,0,1\n")
    with pytest.raises(CsvFormatError, match="not a proper rotation"):
        read_matrix(tmp_path / "bad.csv")
