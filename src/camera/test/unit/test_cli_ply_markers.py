"""Command lines (calibrate_fixed_point.py, create_markers.py), PLY files and marker config."""

import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from camera.csv_files import read_matrix, read_points
from camera.markers import MarkerConfig, MarkerConfigError
from camera.ply import read_ply, write_ply
from camera.sim_world import KEYS, SimWorld, SimWorldError

PKG = Path(__file__).resolve().parents[2]
CONFIG = PKG / "config"


def run(script, *args):
    return subprocess.run(
        [sys.executable, str(PKG / "nodes" / script), *map(str, args)],
        capture_output=True,
        text=True,
    )


def test_calibrate_cli_reproduces_the_thesis_file(tmp_path):
    out = tmp_path / "kukaTqr.csv"
    r = run(
        "calibrate_fixed_point.py",
        "--kuka-divot",
        CONFIG / "divots_kuka.csv",
        "--marker-divot",
        CONFIG / "divots_marker.csv",
        "--out",
        out,
        "--tool-length",
        250,
    )
    assert r.returncode == 0, r.stderr
    assert sum(line.startswith("point ") for line in r.stdout.splitlines()) == 4
    assert "RMS residual: 1.163 mm" in r.stdout  # Appendix D.1's hand-read divots
    np.testing.assert_allclose(read_matrix(out), read_matrix(CONFIG / "kukaTqr.csv"), atol=0.01)
    residuals = read_points(tmp_path / "kukaTqr_residuals.csv")
    assert residuals.shape == (4, 3)
    assert np.sqrt(np.mean(np.sum(residuals**2, axis=1))) == pytest.approx(1.163, abs=1e-3)
    # the shipped residual file (computation.py reports it) is this fit's
    np.testing.assert_allclose(read_points(CONFIG / "kukaTqr_residuals.csv"), residuals, atol=1e-4)


def test_calibrate_cli_full_3d_and_errors(tmp_path):
    r = run(
        "calibrate_fixed_point.py",
        "--kuka-divot",
        CONFIG / "divots_kuka.csv",
        "--marker-divot",
        CONFIG / "divots_marker.csv",
        "--out",
        tmp_path / "k.csv",
        "--full-3d",
    )
    assert r.returncode == 0 and "rotation about z" not in r.stdout
    bad = tmp_path / "bad.csv"
    bad.write_text("1,2,3\n4,5,6\n")
    r = run(
        "calibrate_fixed_point.py",
        "--kuka-divot",
        bad,
        "--marker-divot",
        bad,
        "--out",
        tmp_path / "k2.csv",
    )
    assert r.returncode == 2 and "at least 3" in r.stderr and not (tmp_path / "k2.csv").exists()
    r = run(
        "calibrate_fixed_point.py",
        "--kuka-divot",
        tmp_path / "none.csv",
        "--marker-divot",
        bad,
        "--out",
        tmp_path / "k3.csv",
    )
    assert r.returncode == 2 and "no such file" in r.stderr
    assert run("calibrate_fixed_point.py", "--help").returncode == 0


def test_create_markers_writes_detectable_prints_and_config(tmp_path):
    cfg = tmp_path / "markers.yaml"
    r = run(
        "create_markers.py",
        "--config",
        cfg,
        "--out-dir",
        tmp_path / "png",
        "--dictionary",
        "DICT_5X5_50",
        "--divot-id",
        3,
        "--work-id",
        4,
        "--side-mm",
        30,
        "--dpi",
        300,
    )
    assert r.returncode == 0, r.stderr
    m = MarkerConfig.load(cfg)
    assert (m.dictionary, m.divot_id, m.work_id, m.sides[3]) == ("DICT_5X5_50", 3, 4, 0.03)
    pngs = sorted((tmp_path / "png").glob("*.png"))
    assert len(pngs) == 2
    img = cv2.imread(str(pngs[0]), cv2.IMREAD_GRAYSCALE)
    d = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_5X5_50))
    corners, ids, _ = d.detectMarkers(img)
    assert ids.ravel().tolist() == [3]
    side_px = np.linalg.norm(corners[0][0, 0] - corners[0][0, 1])
    assert side_px == pytest.approx(30 / 25.4 * 300, abs=2)  # printed at the configured size
    assert b"pHYs" in pngs[0].read_bytes()[:100]
    r = run("create_markers.py", "--config", cfg, "--out-dir", tmp_path, "--work-id", 99)
    assert r.returncode == 2 and "has ids 0..49" in r.stderr


@pytest.mark.parametrize("binary", [True, False])
def test_ply_round_trip(tmp_path, binary):
    xyz = np.random.default_rng(0).normal(size=(50, 3)).astype(np.float32)
    rgb = np.random.default_rng(1).integers(0, 256, (50, 3)).astype(np.uint8)
    path = write_ply(tmp_path / "c.ply", xyz, rgb, binary=binary)
    header = path.read_bytes()[:300]
    assert b"element vertex 50" in header and b"property uchar red" in header
    x2, c2 = read_ply(path)
    np.testing.assert_allclose(x2, xyz, atol=1e-6)
    np.testing.assert_array_equal(c2, rgb)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.update(dictionary="DICT_9X9"), "not an OpenCV ArUco dictionary"),
        (lambda d: d["markers"]["work"].update(id=0), "share id 0"),
        (lambda d: d["markers"]["divot"].update(side_mm=1), r"side_mm = 1.0: allowed range"),
        (lambda d: d["markers"]["divot"].pop("side_mm"), "exactly id and side_mm"),
        (lambda d: d.update(extra=1), "exactly the keys"),
    ],
)
def test_marker_config_errors(change, message):
    data = yaml.safe_load((CONFIG / "markers.yaml").read_text())
    change(data)
    with pytest.raises(MarkerConfigError, match=message):
        MarkerConfig.from_dict(data)


def test_every_sim_world_key_is_used():
    data = yaml.safe_load((CONFIG / "sim_world.yaml").read_text())
    markers = MarkerConfig.load(CONFIG / "markers.yaml")
    assert set(KEYS) <= set(data)
    for key, sub in KEYS.items():
        for k in sub if isinstance(sub, tuple) else ():
            broken = yaml.safe_load((CONFIG / "sim_world.yaml").read_text())
            broken[key].pop(k)
            with pytest.raises(SimWorldError, match=key):
                SimWorld.from_dict(broken, markers)
    # Values are used: moving the work marker moves the ground truth.
    data["work_block"]["marker_xyz_mm"][0] += 10.0
    moved = SimWorld.from_dict(data, markers)
    base = SimWorld.load(CONFIG / "sim_world.yaml", markers)
    assert np.linalg.norm(
        moved.T_world_work_marker[:3, 3] - base.T_world_work_marker[:3, 3]
    ) == pytest.approx(0.01)


def test_sim_world_divot_frame_matches_kuka_t_qr():
    """The sim world's fixed-point calibration is exact: qr_divot equals config/kukaTqr.csv."""
    w = SimWorld.load(CONFIG / "sim_world.yaml", MarkerConfig.load(CONFIG / "markers.yaml"))
    T = read_matrix(CONFIG / "kukaTqr.csv")
    np.testing.assert_allclose(w.T_world_divot[:3, 3] * 1000, T[:3, 3], atol=1e-9)
    np.testing.assert_allclose(w.T_world_divot[:3, :3], T[:3, :3], atol=1e-4)
