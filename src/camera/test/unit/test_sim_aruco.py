"""Rendered Acusense images: known marker poses recovered within the issue's targets."""

from pathlib import Path

import numpy as np
import pytest

from camera.aruco import MarkerDetector, identify_dictionary
from camera.markers import MarkerConfig
from camera.relative_pose import RelativePoseAverager, RelativePoseError, average_poses
from camera.sim_render import (
    ACUSENSE_DEPTH,
    ACUSENSE_RGB,
    add_noise,
    depth_to_points,
    render_depth,
    render_rgb,
)
from camera.sim_world import SimWorld
from camera.transforms import invert, make_transform, rot_x, rot_z, rotation_angle

CONFIG = Path(__file__).resolve().parents[2] / "config"


@pytest.fixture(scope="module")
def markers():
    return MarkerConfig.load(CONFIG / "markers.yaml")


@pytest.fixture(scope="module")
def world(markers):
    return SimWorld.load(CONFIG / "sim_world.yaml", markers)


def camera_above(world, height=0.25, tilt=0.0, target=None):
    """Optical frame looking down at the markers' midpoint (or target) from height [m], tilted
    about the camera's x axis by tilt [rad] while still aiming at the same point."""
    if target is None:
        target = (world.T_world_divot_marker[:3, 3] + world.T_world_work_marker[:3, 3]) / 2
    R = rot_x(np.pi) @ rot_x(tilt)
    return make_transform(R, target - R[:, 2] * height)


def frames(world, T_world_cam, n, seed=0, noise=2.0, blur=0.5):
    clean = render_rgb(world.scene, T_world_cam, blur_sigma=blur)
    rng = np.random.default_rng(seed)
    return [add_noise(clean, noise, rng) for _ in range(n)]


def truth(world, T_world_cam, marker_id, markers):
    T = world.T_world_divot_marker if marker_id == markers.divot_id else world.T_world_work_marker
    return invert(T_world_cam) @ T


@pytest.mark.parametrize("marker_role", ["divot", "work"])
def test_tilted_view_10_frame_mean_within_targets(world, markers, marker_role):
    """0.25 m, 20 deg tilt: <= 0.2 mm and <= 0.3 deg for the 40 mm marker (10-frame mean)."""
    marker_id = markers.ids[marker_role]
    T_marker = world.T_world_divot_marker if marker_role == "divot" else world.T_world_work_marker
    T_wc = camera_above(world, 0.25, np.radians(20), target=T_marker[:3, 3])
    det = MarkerDetector(markers, ACUSENSE_RGB.K)
    poses = [det.detect(img).markers[marker_id].T_cam_marker for img in frames(world, T_wc, 10)]
    mean = average_poses(poses).T
    T_true = truth(world, T_wc, marker_id, markers)
    assert np.linalg.norm(mean[:3, 3] - T_true[:3, 3]) <= 0.2e-3
    assert np.degrees(rotation_angle(mean[:3, :3].T @ T_true[:3, :3])) <= 0.3


def test_relative_pose_from_the_calibration_pose(world, markers):
    T_wc = camera_above(world)
    det = MarkerDetector(markers, ACUSENSE_RGB.K)
    avg = RelativePoseAverager(markers.divot_id, markers.work_id, frames=10)
    for img in frames(world, T_wc, 10, seed=1):
        avg.add({i: m.T_cam_marker for i, m in det.detect(img).markers.items()})
    result = avg.result()
    T_true = world.T_divot_marker_work_marker
    assert result.frames_used == 10 and result.frames_skipped == 0
    assert np.linalg.norm(result.T[:3, 3] - T_true[:3, 3]) <= 0.2e-3
    assert np.degrees(rotation_angle(result.T[:3, :3].T @ T_true[:3, :3])) <= 0.3
    assert 0 < result.position_spread < 0.5e-3


def test_frontal_view_flips_are_rejected(world, markers):
    """Face-on, the IPPE solutions are mirrored in tilt: every frame must keep the true one."""
    T_wc = camera_above(world)
    det = MarkerDetector(markers, ACUSENSE_RGB.K)
    for img in frames(world, T_wc, 5, seed=2, noise=4.0):
        result = det.detect(img)
        assert sorted(result.markers) == [markers.divot_id, markers.work_id]
        for i, m in result.markers.items():
            n_true = truth(world, T_wc, i, markers)[:3, 2]
            assert np.degrees(np.arccos(np.clip(m.T_cam_marker[:3, 2] @ n_true, -1, 1))) < 1.0


def test_a_frame_missing_a_marker_is_skipped_and_counted(world, markers):
    T_wc = camera_above(world, target=world.T_world_divot_marker[:3, 3] + [-0.06, 0.03, 0])
    det = MarkerDetector(markers, ACUSENSE_RGB.K)
    seen = det.detect(render_rgb(world.scene, T_wc)).markers
    assert markers.divot_id in seen and markers.work_id not in seen
    avg = RelativePoseAverager(markers.divot_id, markers.work_id, frames=2)
    assert not avg.add({i: m.T_cam_marker for i, m in seen.items()})
    assert avg.skipped == 1 and avg.poses == []
    with pytest.raises(RelativePoseError, match="1 skipped"):
        avg.result()


def test_wrong_ids_and_dictionary_are_reported(world, markers):
    img = render_rgb(world.scene, camera_above(world))
    other = MarkerConfig.from_dict(
        {
            "dictionary": "DICT_4X4_50",
            "markers": {"divot": {"id": 7, "side_mm": 40}, "work": {"id": 1, "side_mm": 40}},
        }
    )
    result = MarkerDetector(other, ACUSENSE_RGB.K).detect(img)
    assert sorted(result.markers) == [1] and result.unexpected_ids == [0]
    wrong_dict = MarkerConfig.from_dict({**markers.to_dict(), "dictionary": "DICT_6X6_50"})
    assert MarkerDetector(wrong_dict, ACUSENSE_RGB.K).detect(img).markers == {}
    assert identify_dictionary(img).get("DICT_4X4_50") == [0, 1]


def test_depth_and_cloud_follow_the_same_geometry(world):
    T_wc = camera_above(world)
    depth = render_depth(world.scene, T_wc)
    assert depth.shape == (ACUSENSE_DEPTH.height, ACUSENSE_DEPTH.width)
    # The ray through the divot marker's centre meets it at its true z-depth.
    p = (invert(T_wc) @ world.T_world_divot_marker)[:3, 3]
    u, v = (ACUSENSE_DEPTH.K @ p)[:2] / p[2]
    assert depth[round(v), round(u)] == pytest.approx(p[2], abs=2e-4)
    assert p[2] == pytest.approx(0.25, abs=1e-3)
    points, valid = depth_to_points(depth, ACUSENSE_DEPTH)
    world_pts = points @ T_wc[:3, :3].T + T_wc[:3, 3]
    top = world.T_world_divot[2, 3]
    on_plane = np.isclose(world_pts[:, 2], top, atol=1e-4) | np.isclose(
        world_pts[:, 2], 0.0, atol=1e-4
    )
    assert on_plane.all() and valid.sum() == len(points)
    # Out of range (2 m) is NaN, as REP 118 wants for "no return".
    far = render_depth(world.scene, camera_above(world, height=3.0))
    assert np.isnan(far).all()


def test_rotated_marker_yaw_is_measured(markers):
    """The relative yaw the detector reports follows the sim world (here 4 deg plus 10)."""
    data = {
        "ground_z_mm": 0.0,
        "ground_rgb": [100, 100, 100],
        "background_rgb": [0, 0, 0],
        "divot_block": {
            "xyz_mm": [500, 0, 50],
            "yaw_deg": 0,
            "marker_yaw_deg": 0,
            "top_mm": [-30, 27, -30, 30],
            "rgb": [200, 200, 200],
        },
        "work_block": {
            "marker_xyz_mm": [60, 0, 0],
            "marker_yaw_deg": 14,
            "top_mm": [-27, 30, -30, 30],
            "rgb": [200, 200, 200],
        },
    }
    w = SimWorld.from_dict(data, markers)
    det = MarkerDetector(markers, ACUSENSE_RGB.K)
    found = det.detect(render_rgb(w.scene, camera_above(w, 0.25))).markers
    rel = invert(found[0].T_cam_marker) @ found[1].T_cam_marker
    assert np.degrees(np.arctan2(rel[1, 0], rel[0, 0])) == pytest.approx(14.0, abs=0.3)
    np.testing.assert_allclose(rel[:3, :3], rot_z(np.radians(14)), atol=0.01)
