"""The simulated depth camera: solids with their hole, structured-light noise, fast RGB noise."""

from pathlib import Path

import numpy as np
import pytest

from camera.block_solid import BlockModel, BlockModelError
from camera.chain import CadConfig
from camera.depth_noise import DepthNoise, DepthNoiseError, DepthNoiseModel
from camera.depth_render import render_solid_depth
from camera.markers import MarkerConfig
from camera.sim_render import ACUSENSE_DEPTH, NoisePool, Scene
from camera.sim_solids import world_solids
from camera.sim_world import SimWorld
from camera.transforms import invert, make_transform, rot_x

CONFIG = Path(__file__).resolve().parents[2] / "config"


@pytest.fixture(scope="module")
def setup():
    cad = CadConfig.load(CONFIG / "cad.yaml")
    model = BlockModel.load(CONFIG / "block_model.yaml", cad.cut_to_ws_mm)
    world = SimWorld.load(CONFIG / "sim_world.yaml", MarkerConfig.load(CONFIG / "markers.yaml"))
    return cad, model, world, world_solids(world, model, cad.cut_to_ws_mm)


def above(p, height):
    R = rot_x(np.pi)
    return make_transform(R, p - R[:, 2] * height)


def pixel_of(T_cam, p):
    q = (invert(T_cam) @ np.append(p, 1.0))[:3]
    u, v = (ACUSENSE_DEPTH.K @ q)[:2] / q[2]
    return int(round(v)), int(round(u)), q[2]


def test_block_top_hole_bottom_and_table_at_their_depths(setup):
    cad, model, world, faces = setup
    hole = world.ws_center(cad.cut_to_ws_mm)[:3, 3]
    T_cam = above(hole, 0.25)
    depth, cos = render_solid_depth(world.scene, faces, T_cam)
    v, u, z = pixel_of(T_cam, hole)
    assert depth[v, u] == pytest.approx(z + model.hole.depth, abs=1e-5)  # the hole's bottom
    v2, u2, z2 = pixel_of(T_cam, hole + [0.0, 0.01, 0.0])  # 1 cm aside: the top face
    assert depth[v2, u2] == pytest.approx(z2, abs=1e-5)
    assert np.nanmax(depth) == pytest.approx(T_cam[2, 3] - world.scene.ground_z, abs=2e-3)
    assert cos[v, u] == pytest.approx(1.0, abs=1e-3)


def test_noise_grows_with_distance_squared():
    model = DepthNoiseModel.from_dict(
        {
            "sigma_at_1m_mm": 2.5,
            "max_incidence_deg": 75.0,
            "grazing_ramp_deg": 10.0,
            "edge_jump_mm": 3.0,
            "edge_width_px": 1,
            "edge_dropout": 0.5,
            "random_dropout": 0.0,
        }
    )
    stds = []
    for z in (0.3, 0.6):
        depth, cos = render_solid_depth(Scene([], 0.0), [], above(np.zeros(3), z))
        noise = DepthNoise(model, depth.shape, seed=3)
        stds.append(np.nanstd(noise.apply(depth, noise.prepare(depth, cos)) - depth))
    assert stds[0] == pytest.approx(2.5e-3 * 0.3**2, rel=0.05)
    assert stds[1] / stds[0] == pytest.approx(4.0, rel=0.05)


def test_grazing_surfaces_and_edges_drop_out(setup):
    _, _, world, faces = setup
    model = DepthNoiseModel.load(CONFIG / "depth_noise.yaml")
    # The table seen at 80 deg incidence: beyond max_incidence, no return at all.
    R = rot_x(np.pi) @ rot_x(np.radians(80))
    T = make_transform(R, [0.6, -0.2, 0.1])
    depth, cos = render_solid_depth(Scene([], 0.0), [], T)
    hit = np.isfinite(depth)
    noise = DepthNoise(model, depth.shape)
    grazing = np.degrees(np.arccos(cos[hit])) > 75.0
    assert grazing.any()
    assert np.isnan(noise.apply(depth, noise.prepare(depth, cos))[hit][grazing]).all()
    # Along the block edges about edge_dropout of the pixels are lost, elsewhere random_dropout.
    T_cam = above(world.T_world_work_marker[:3, 3], 0.25)
    depth, cos = render_solid_depth(world.scene, faces, T_cam)
    p_drop = DepthNoise(model, depth.shape).prepare(depth, cos)[1]
    assert p_drop.max() >= 0.5 and np.median(p_drop) == pytest.approx(0.01, abs=1e-6)


def test_configs_name_the_bad_value(setup):
    cad = setup[0]
    d = {
        "sigma_at_1m_mm": -1,
        "max_incidence_deg": 75.0,
        "grazing_ramp_deg": 10.0,
        "edge_jump_mm": 3.0,
        "edge_width_px": 1,
        "edge_dropout": 0.5,
        "random_dropout": 0.01,
    }
    with pytest.raises(DepthNoiseError, match="sigma_at_1m_mm = -1: allowed range"):
        DepthNoiseModel.from_dict(d)
    bad = {
        "top_mm": [-27, 95, -32, 32],
        "height_mm": 88.8,
        "hole_diameter_mm": 5.0,
        "hole_depth_mm": 10.0,
        "hole_segments": 32,
        "sample_spacing_mm": 1.0,
    }
    with pytest.raises(BlockModelError, match="hole at .* is not inside top_mm"):
        BlockModel.from_dict(bad, [200.0, 0.0, 0.0])
    BlockModel.from_dict(bad, cad.cut_to_ws_mm)


def test_noise_pool_frames_are_gaussian_and_differ():
    pool = NoisePool((120, 160, 3), 2.0, seed=1)
    img = np.full((120, 160, 3), 100, np.uint8)
    a, b = pool.apply(img).astype(float) - 100, pool.apply(img).astype(float) - 100
    assert a.std() == pytest.approx(2.0, rel=0.1) and abs(a.mean()) < 0.05
    assert (a != b).mean() > 0.5
    assert (pool.apply(np.full_like(img, 255)) <= 255).all()  # saturates, no wrap-around


def test_depth_images_read_back_in_both_encodings():
    """camera_node's 32FC1 (m) and 16UC1 (mm, 0 = no return) images, as computation reads them."""
    import rospy

    from camera import conversions

    depth = np.array([[0.25, np.nan], [0.339, 1.0]], np.float32)
    msg = conversions.numpy_to_image(depth, "32FC1", "d", rospy.Time(0))
    np.testing.assert_array_equal(conversions.depth_image_to_numpy(msg), depth)
    mm = np.where(np.isfinite(depth), np.rint(depth * 1000), 0).astype(np.uint16)
    back = conversions.depth_image_to_numpy(
        conversions.numpy_to_image(mm, "16UC1", "d", rospy.Time(0))
    )
    assert np.isnan(back[0, 1]) and back[1, 0] == pytest.approx(0.339, abs=1e-6)
    info = conversions.camera_info(ACUSENSE_DEPTH, "d", rospy.Time(0))
    assert conversions.intrinsics_of(info) == ACUSENSE_DEPTH
