"""The thesis's two haptic meshes, generated from documented parameters (work-area frame).

Work-area frame ``W`` (m): origin at the centre of the target hole's mouth (the workspace centre
T_KUKA^WS), z up along the hole axis, x along the robot's centre line. The foam prism's top face
is z = 0. Both meshes are closed solids with outward normals, so the funnel's inner surface faces
the axis: a tool inside the funnel touches its front side (CHAI3D renders front sides only).

- Prism (6.2.3 "foam prism"): a box ``size`` = (x, y, z) with its top at z = 0 and a blind
  cylindrical hole of ``hole_diameter`` and ``hole_depth`` on the axis.
- Guide (6.2.3 "virtual guide"): a solid of revolution about the axis. Its bottom face is at
  ``height`` (20 mm) above the prism, so the burr cannot get lower anywhere within its
  ``outer_radius``; its top is a cone (funnel) falling from the rim at ``height + funnel_depth``
  down to the through-hole of the target's diameter, whose ``neck`` is a short cylinder ending
  at the bottom face.

Run ``rosrun omni generate_meshes.py`` to rewrite src/omni/meshes/*.stl from config/scene.yaml.
"""

import numpy as np

from omni.mesh import MeshError, TriangleMesh


def _ring(radius, z, n):
    """n points (n, 3) on a circle of ``radius`` at height z, counter-clockwise about +z."""
    a = 2.0 * np.pi * np.arange(n) / n
    return np.column_stack([radius * np.cos(a), radius * np.sin(a), np.full(n, z)])


def _annulus(inner, outer, n, up=True):
    """Faces between an inner and an outer ring (vertex offsets, n each): normal +z if ``up``.

    The rings may be at different heights (a cone); the normal then also tilts towards the
    axis when the outer ring is higher.
    """
    i = np.arange(n)
    j = (i + 1) % n
    f = np.concatenate(
        [
            np.column_stack([inner + i, outer + i, outer + j]),
            np.column_stack([inner + i, outer + j, inner + j]),
        ]
    )
    return f if up else f[:, ::-1]


def _wall(lower, upper, n, outward=True):
    """Faces between a lower and an upper ring: normal radially outwards if ``outward``."""
    i = np.arange(n)
    j = (i + 1) % n
    f = np.concatenate(
        [
            np.column_stack([lower + i, lower + j, upper + j]),
            np.column_stack([lower + i, upper + j, upper + i]),
        ]
    )
    return f if outward else f[:, ::-1]


def _fan(centre, ring, n, up=True):
    """Disc from a centre vertex to a ring: normal +z if ``up``."""
    i = np.arange(n)
    j = (i + 1) % n
    f = np.column_stack([np.full(n, centre), ring + i, ring + j])
    return f if up else f[:, ::-1]


def prism_with_hole(size, hole_diameter, hole_depth, segments=32):
    """Foam prism: box ``size`` (3,) [m] with its top at z = 0, blind hole on the z axis.

    ``segments`` (multiple of 8) sets the hole's polygon. The top face joins the hole's mouth to
    the box edge: mouth direction k maps to the point of the rectangle found by projecting it
    onto the unit square and scaling to the box, so the four corners are vertices (k = n/8,
    3n/8, ...) and every edge is shared by exactly two faces.
    """
    sx, sy, sz = (float(v) for v in size)
    r = hole_diameter / 2.0
    if segments % 8 or segments < 8:
        raise MeshError(f"prism segments = {segments}: must be a multiple of 8")
    if not (0.0 < r < min(sx, sy) / 4.0 and 0.0 < hole_depth < sz):
        raise MeshError(
            f"prism hole (diameter {hole_diameter} m, depth {hole_depth} m) must fit well inside "
            f"size {list(size)} m"
        )
    n = segments
    a = 2.0 * np.pi * np.arange(n) / n
    c, s = np.cos(a), np.sin(a)
    square = 1.0 / np.maximum(np.abs(c), np.abs(s))
    outer = np.column_stack([c * square * sx / 2, s * square * sy / 2, np.zeros(n)])
    V = np.vstack(
        [
            _ring(r, 0.0, n),  # mouth
            outer,  # top edge of the box
            outer - [0.0, 0.0, sz],  # bottom edge of the box
            _ring(r, -hole_depth, n),  # hole bottom edge
            [[0.0, 0.0, -sz], [0.0, 0.0, -hole_depth]],  # bottom and hole-bottom centres
        ]
    )
    mouth, top, bottom, hole, c_bottom, c_hole = 0, n, 2 * n, 3 * n, 4 * n, 4 * n + 1
    faces = [
        _annulus(mouth, top, n, up=True),
        _wall(bottom, top, n, outward=True),
        _fan(c_bottom, bottom, n, up=False),
        _wall(hole, mouth, n, outward=False),  # hole wall faces the axis
        _fan(c_hole, hole, n, up=True),
    ]
    return TriangleMesh(V, np.concatenate(faces), "prism")


def funnel_guide(height, hole_diameter, outer_radius, funnel_depth, neck, segments=64):
    """Virtual guide: solid of revolution about the z axis (all lengths in m).

    Profile (r, z): hole bottom (r_h, height) -> rim bottom (R, height) -> rim top
    (R, height + funnel_depth) -> funnel bottom (r_h, height + neck) -> hole bottom.
    """
    r_h = hole_diameter / 2.0
    if not (0.0 < r_h < outer_radius and 0.0 < neck < funnel_depth and height > 0.0):
        raise MeshError(
            f"guide: need 0 < hole radius {r_h} < outer_radius {outer_radius}, "
            f"0 < neck {neck} < funnel_depth {funnel_depth} and height {height} > 0 (m)"
        )
    n = segments
    profile = [
        (r_h, height),
        (outer_radius, height),
        (outer_radius, height + funnel_depth),
        (r_h, height + neck),
    ]
    V = np.vstack([_ring(r, z, n) for r, z in profile])
    hole_bottom, rim_bottom, rim_top, funnel_bottom = 0, n, 2 * n, 3 * n
    faces = [
        _annulus(hole_bottom, rim_bottom, n, up=False),  # bottom face, 20 mm above the prism
        _wall(rim_bottom, rim_top, n, outward=True),
        _annulus(funnel_bottom, rim_top, n, up=True),  # funnel: normal up, towards the axis
        _wall(hole_bottom, funnel_bottom, n, outward=False),  # through-hole faces the axis
    ]
    return TriangleMesh(V, np.concatenate(faces), "guide")


PRISM_KEYS = ("size", "hole_diameter", "hole_depth", "segments")
GUIDE_KEYS = ("height", "hole_diameter", "outer_radius", "funnel_depth", "neck", "segments")


def meshes_from_config(config):
    """(prism, guide) TriangleMesh from the dict of config/scene.yaml (every key required)."""
    for part, keys in (("prism", PRISM_KEYS), ("guide", GUIDE_KEYS)):
        given = set(config.get(part, {}))
        if given != set(keys):
            raise MeshError(
                f"scene config '{part}': keys {sorted(given)}, expected exactly {sorted(keys)}"
            )
    extra = set(config) - {"prism", "guide"}
    if extra:
        raise MeshError(f"scene config: unknown sections {sorted(extra)}")
    return prism_with_hole(**config["prism"]), funnel_guide(**config["guide"])
