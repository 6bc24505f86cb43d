"""Meshes: generated solids are closed and outward, STL round trip, and the committed files."""

import numpy as np
import pytest

from omni.mesh import MeshError, TriangleMesh, read_stl, write_stl
from omni.mesh_generator import funnel_guide, prism_with_hole


@pytest.mark.parametrize("depth", [0.005, 0.010, 0.030])
def test_prism_is_watertight_with_the_hole_volume_removed(depth):
    m = prism_with_hole((0.12, 0.10, 0.04), 0.005, depth)
    m.check_watertight()
    hole = np.pi * 0.0025**2 * depth
    # a 32-gon hole: within 1 % of the cylinder
    assert m.volume() == pytest.approx(0.12 * 0.10 * 0.04 - hole, rel=1e-3)


def test_hole_wall_and_funnel_normals_face_the_axis():
    m = prism_with_hole((0.12, 0.12, 0.04), 0.005, 0.01)
    centres = m.triangles.mean(axis=1)
    n = m.normals()
    wall = (np.hypot(centres[:, 0], centres[:, 1]) < 0.003) & (np.abs(n[:, 2]) < 1e-9)
    assert wall.sum() == 64
    assert np.all(np.einsum("ij,ij->i", n[wall, :2], centres[wall, :2]) < 0)
    g = funnel_guide(0.02, 0.005, 0.06, 0.025, 0.003)
    gc, gn = g.triangles.mean(axis=1), g.normals()
    cone = (gn[:, 2] > 0.1) & (gn[:, 2] < 0.99)
    assert cone.sum() == 128
    assert np.all(np.einsum("ij,ij->i", gn[cone, :2], gc[cone, :2]) < 0)  # towards the axis
    g.check_watertight()
    assert g.triangles[:, :, 2].min() == pytest.approx(0.02)  # 20 mm above the prism


def test_stl_round_trip_is_watertight(tmp_path):
    g = funnel_guide(0.02, 0.005, 0.06, 0.025, 0.003)
    write_stl(tmp_path / "g.stl", g)
    back = read_stl(tmp_path / "g.stl")
    back.check_watertight()
    assert len(back.faces) == len(g.faces)
    assert back.volume() == pytest.approx(g.volume(), rel=1e-6)


def test_ascii_stl_is_read(tmp_path):
    tet = TriangleMesh(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    )
    lines = ["solid t"]
    for tri in tet.triangles:
        lines += ["facet normal 0 0 0", "outer loop"]
        lines += [f"vertex {x} {y} {z}" for x, y, z in tri]
        lines += ["endloop", "endfacet"]
    (tmp_path / "t.stl").write_text("\n".join([*lines, "endsolid t"]))
    back = read_stl(tmp_path / "t.stl")
    back.check_watertight()
    assert back.volume() == pytest.approx(1 / 6)


def test_open_or_inverted_meshes_are_rejected():
    tet = TriangleMesh(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    )
    tet.check_watertight()
    with pytest.raises(MeshError, match="open boundary"):
        TriangleMesh(tet.vertices, tet.faces[:3]).check_watertight()
    with pytest.raises(MeshError, match="inward"):
        TriangleMesh(tet.vertices, tet.faces[:, ::-1]).check_watertight()


def test_bad_generator_parameters_name_themselves():
    with pytest.raises(MeshError, match="hole"):
        prism_with_hole((0.12, 0.12, 0.04), 0.005, 0.05)
    with pytest.raises(MeshError, match="segments"):
        prism_with_hole((0.12, 0.12, 0.04), 0.005, 0.01, segments=30)
    with pytest.raises(MeshError, match="neck"):
        funnel_guide(0.02, 0.005, 0.06, 0.025, 0.03)


def test_missing_file_is_a_mesh_error(tmp_path):
    with pytest.raises(MeshError, match="nothing.stl"):
        read_stl(tmp_path / "nothing.stl")


def test_burr_model_shrinks_the_holes_to_the_clearance_and_sweeps_the_guide_down():
    """Haptic meshes of a 5 mm burr with 0.3 mm clearance: the axis has 0.3 mm of play."""
    from conftest import BURR_DIAMETER, CLEARANCE, OFFSET, SCENE_CONFIG

    from omni.mesh_generator import meshes_from_config

    prism, guide = meshes_from_config(SCENE_CONFIG, BURR_DIAMETER)
    assert (prism.name, guide.name) == ("prism_haptic", "guide_haptic")
    for m in (prism, guide):
        m.check_watertight()
    r = np.hypot(guide.vertices[:, 0], guide.vertices[:, 1])
    assert r.min() == pytest.approx(CLEARANCE)  # the column the guide leaves the axis
    assert r.max() == pytest.approx(0.06 + OFFSET)  # outer wall grown by the offset
    assert guide.vertices[:, 2].min() < -0.010  # swept down past the hole's bottom (shaft)
    assert guide.vertices[:, 2].max() == pytest.approx(0.045)  # the rim stays
    rp = np.hypot(prism.vertices[:, 0], prism.vertices[:, 1])
    hole = rp[(rp > 0.0) & (rp < 0.001)].min()  # its polygon circumscribes the column
    assert CLEARANCE < hole * np.cos(np.pi / 32) < CLEARANCE + 2e-6
    np.testing.assert_allclose(np.ptp(prism.vertices, axis=0), [0.12 + 2 * OFFSET] * 2 + [0.04])


def test_burr_larger_than_hole_plus_clearance_is_refused():
    from conftest import SCENE_CONFIG

    from omni.mesh_generator import burr_offset, meshes_from_config

    with pytest.raises(MeshError, match="clearance"):
        burr_offset(0.005, 0.003)
    with pytest.raises(MeshError, match="hole"):
        meshes_from_config(SCENE_CONFIG, 0.0062)  # offset 2.8 mm > the 2.5 mm hole radius
