"""The world-error model: its draws follow world.yaml, CAD mode stays sub-millimetre with the
default world, a drawn world is a sim-world file the camera and the operator read."""

from pathlib import Path

import numpy as np
import pytest

from camera.chain import compute_chain, mm_to_m
from camera.markers import MarkerConfig
from camera.sim_world import SimWorld
from experiments.world_model import WorldConfig, camera_config_dir, draw_world, write_world

CONFIG = Path(__file__).resolve().parents[2] / "config"
MARKERS = MarkerConfig.load(camera_config_dir() / "markers.yaml")


def cad_errors(config, n, seed=1):
    """CAD-mode workspace centre minus the true hole (n, 3) [m] over n drawn worlds."""
    rng = np.random.default_rng(seed)
    cad = mm_to_m(compute_chain(config.kuka_t_qr_mm, config.cad).T_kuka_ws)[:3, 3]
    out = []
    for _ in range(n):
        truth = draw_world(config, rng).truth(MARKERS).ws_center(config.cad.cut_to_ws_mm)
        out.append(cad - truth[:3, 3])
    return np.array(out)


def test_cad_mode_is_sub_millimetre_over_100_default_worlds():
    err = np.linalg.norm(cad_errors(WorldConfig.load(), 100), axis=1)
    assert np.sqrt(np.mean(err**2)) < 1e-3
    assert np.percentile(err, 95) < 1e-3
    assert err.max() > 1e-5  # the errors are there


def test_the_thesis_d1_residuals_would_put_cad_mode_millimetres_off():
    err = np.linalg.norm(cad_errors(WorldConfig.load(CONFIG / "world_d1.yaml"), 100), axis=1)
    assert np.sqrt(np.mean(err**2)) > 1.5e-3


def test_draws_follow_their_distributions():
    config = WorldConfig.load()
    rng = np.random.default_rng(3)
    draws = [draw_world(config, rng) for _ in range(400)]
    e = config.entries
    placement = np.array([d.errors["work_marker_in_divot_vs_cad_mm"] for d in draws])
    sd = np.hypot(e["block_xy_mm"]["sd"], e["marker_xy_mm"]["sd"])
    assert np.std(placement[:, :2], axis=0) == pytest.approx([sd, sd], rel=0.12)
    assert np.abs(placement[:, 2]).max() < 1e-9  # the blocks stay on the table
    # the planar fit of 4 touched divots (+-20, -25/-35 mm): yaw SD = touch SD / sqrt(sum r^2)
    fit_yaw = np.array([d.errors["fit_yaw_deg"] for d in draws])
    m = config.divots_marker_mm[:, :2]
    expected = np.degrees(e["touch_mm"]["sd"] / np.sqrt(((m - m.mean(axis=0)) ** 2).sum()))
    assert np.std(fit_yaw) == pytest.approx(expected, rel=0.12)
    bias = np.array([d.world["camera"]["yaw_bias_deg"] for d in draws])
    assert np.mean(bias) == pytest.approx(4.0, abs=0.03)
    assert np.std(bias) == pytest.approx(e["camera_yaw_bias_deg"]["sd"], rel=0.12)
    scale = np.array([d.world["work_block"]["marker_scale"] for d in draws])
    assert np.std(scale) == pytest.approx(e["marker_scale"]["sd"], rel=0.12)
    mount = np.array([d.world["camera"]["mount_xyz_mm"] for d in draws])
    sd = np.hypot(e["mount_mm"]["sd"], e["pose_repeat_mm"]["sd"])
    assert np.std(mount, axis=0) == pytest.approx([sd] * 3, rel=0.12)


def test_a_drawn_world_is_a_sim_world_file_and_the_same_seed_gives_the_same_world(tmp_path):
    config = WorldConfig.load()
    a = draw_world(config, np.random.default_rng(9))
    b = draw_world(config, np.random.default_rng(9))
    assert a.world == b.world
    path = write_world(a.world, tmp_path / "trial" / "sim_world.yaml")
    loaded = SimWorld.load(path, MARKERS)
    truth = a.truth(MARKERS)
    np.testing.assert_allclose(loaded.T_world_work_marker, truth.T_world_work_marker, atol=1e-12)
    np.testing.assert_allclose(loaded.T_mount_error, truth.T_mount_error, atol=1e-12)
    assert loaded.detection == truth.detection
    # the nominal world is CAD's: the CAD chain hits its hole exactly
    nominal = SimWorld.load(camera_config_dir() / "sim_world.yaml", MARKERS)
    cad = mm_to_m(compute_chain(config.kuka_t_qr_mm, config.cad).T_kuka_ws)
    hole = nominal.ws_center(config.cad.cut_to_ws_mm)
    np.testing.assert_allclose(hole[:3, 3], cad[:3, 3], atol=5e-6)  # kukaTqr.csv's 4 digits
