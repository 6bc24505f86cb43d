"""The simulated Appendix D scene (config/sim_world.yaml): two blocks with their markers.

Ground truth, in iiwa_link_0: the divot block's frame qr_divot (what the fixed-point calibration
measures), its printed marker turned by marker_yaw_deg on it (qr_divot_corrected: what R_axis
models), and the work-block marker (qr_cut) at a pose in the divot marker's frame that differs
from CAD's 65 mm, as the real blocks did. The YAML is in mm and degrees; SimWorld holds metres.
"""

from dataclasses import dataclass

import numpy as np

from camera.chain import mm_to_m
from camera.markers import marker_bits, marker_texture
from camera.sim_render import Scene, TexturedPlane
from camera.transforms import make_transform, rot_z
from camera.yaml_files import parse_guarded


class SimWorldError(ValueError):
    """A sim-world file with missing keys or values out of range."""


KEYS = {
    "ground_z_mm": "ground",
    "ground_rgb": "colour",
    "background_rgb": "colour",
    "divot_block": ("xyz_mm", "yaw_deg", "marker_yaw_deg", "top_mm", "rgb"),
    "work_block": ("marker_xyz_mm", "marker_yaw_deg", "top_mm", "rgb"),
}


def _vector(d, key, n, source):
    v = np.asarray(d[key], dtype=float)
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise SimWorldError(f"{source}: {key} = {d[key]!r}: expected {n} finite numbers")
    return v


def _section(d, key, source):
    sec = d.get(key)
    if not isinstance(sec, dict) or sorted(sec) != sorted(KEYS[key]):
        raise SimWorldError(f"{source}: {key} needs exactly the keys {list(KEYS[key])}")
    return sec


@dataclass
class SimWorld:
    """Poses (4, 4, m) in iiwa_link_0 and the rendered scene."""

    T_world_divot: np.ndarray  # qr_divot (the divot pattern)
    T_world_divot_marker: np.ndarray  # qr_divot_corrected (the printed divot marker)
    T_world_work_marker: np.ndarray  # qr_cut
    scene: Scene

    @property
    def T_divot_marker_work_marker(self):
        """True relative pose (4, 4, m) RGB_reader measures: qr_cut in qr_divot_corrected."""
        return np.linalg.inv(self.T_world_divot_marker) @ self.T_world_work_marker

    def ws_center(self, cut_to_ws_mm):
        """True hole pose (4, 4, m) in iiwa_link_0, given the hole in qr_cut (3,) [mm]."""
        return self.T_world_work_marker @ make_transform(t=np.asarray(cut_to_ws_mm) / 1000.0)

    @classmethod
    def from_dict(cls, d, markers, source="sim world"):
        if not isinstance(d, dict) or sorted(d) != sorted(KEYS):
            raise SimWorldError(f"{source}: expected exactly the keys {sorted(KEYS)}")
        div, work = _section(d, "divot_block", source), _section(d, "work_block", source)
        T_div = mm_to_m(
            make_transform(
                rot_z(np.radians(float(div["yaw_deg"]))), _vector(div, "xyz_mm", 3, source)
            )
        )
        T_dm = T_div @ make_transform(rot_z(np.radians(float(div["marker_yaw_deg"]))))
        T_rel = make_transform(
            rot_z(np.radians(float(work["marker_yaw_deg"]))),
            _vector(work, "marker_xyz_mm", 3, source) / 1000.0,
        )
        T_wm = T_dm @ T_rel
        planes = []
        for name, sec, T_marker, marker_id in (
            ("divot", div, T_dm, markers.divot_id),
            ("work", work, T_wm, markers.work_id),
        ):
            top = _vector(sec, "top_mm", 4, source) / 1000.0  # x_min, x_max, y_min, y_max
            if top[1] <= top[0] or top[3] <= top[2]:
                raise SimWorldError(
                    f"{source}: {name}_block.top_mm = {top * 1e3}: x_min < x_max, y_min < y_max"
                )
            rgb = np.clip(_vector(sec, "rgb", 3, source), 0, 255)
            centre = make_transform(t=[(top[0] + top[1]) / 2, (top[2] + top[3]) / 2, 0.0])
            tex = np.ones((64, 64, 3)) * rgb
            planes.append(
                TexturedPlane(
                    T_marker @ centre, (top[1] - top[0], top[3] - top[2]), tex, f"{name}_block"
                )
            )
            # The marker texture has a one-cell white quiet zone around the black square.
            side = markers.sides[marker_id]
            cells = marker_bits(markers.dictionary)
            grey = marker_texture(markers.dictionary, marker_id, px_per_cell=64, quiet_cells=1)
            full = side * (cells + 2) / cells
            tex = np.dstack([grey] * 3)
            planes.append(
                TexturedPlane(T_marker, (full, full), tex, f"marker_{marker_id}", layer=1)
            )
        scene = Scene(
            planes,
            ground_z=float(d["ground_z_mm"]) / 1000.0,
            ground_rgb=tuple(_vector(d, "ground_rgb", 3, source)),
            background_rgb=tuple(_vector(d, "background_rgb", 3, source)),
        )
        if scene.ground_z >= min(T_div[2, 3], T_wm[2, 3]):
            raise SimWorldError(
                f"{source}: ground_z_mm = {d['ground_z_mm']}: must be below the block tops"
            )
        return cls(T_div, T_dm, T_wm, scene)

    @classmethod
    def load(cls, path, markers):
        return parse_guarded(path, SimWorldError, cls.from_dict, markers)
