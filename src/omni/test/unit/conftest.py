"""The thesis scene registered with the default mapping, shared by the rendering tests."""

import numpy as np
import pytest

from kuka.mapping import HapticToToolMapping
from omni.device import SIGMA7
from omni.mesh_generator import funnel_guide, prism_with_hole
from omni.scene import build_scene, work_area_to_haptic

WS_CENTER = np.array([0.655, -0.226, 0.0889])
CENTER_LINE = [0.95, -0.31, 0.0]
SCALING = 0.8
HOLE_DEPTH = 0.010
GUIDE_HEIGHT = 0.020


class Scene:
    """Scene plus the W -> haptic map, so tests speak in work-area millimetres."""

    def __init__(self, use_grid=True):
        self.mapping = HapticToToolMapping(
            CENTER_LINE, WS_CENTER + np.array([0, 0, 0.015]), SCALING
        )
        self.prism = prism_with_hole((0.12, 0.12, 0.04), 0.005, HOLE_DEPTH)
        self.guide = funnel_guide(GUIDE_HEIGHT, 0.005, 0.06, 0.025, 0.003)
        self.scene = build_scene(
            self.prism,
            self.guide,
            self.mapping,
            WS_CENTER,
            CENTER_LINE,
            stiffness=[SIGMA7.max_stiffness] * 2,
            viscosity=5.0,
            viscous_radius=0.1,
            max_force=SIGMA7.max_force,
        )
        self.A, self.b = work_area_to_haptic(self.mapping, WS_CENTER, CENTER_LINE)
        self.up = self.A @ [0, 0, 1] / np.linalg.norm(self.A @ [0, 0, 1])

    def h(self, p_W):
        """Work-area point (3,) [m] -> sigma7_base [m]."""
        return self.A @ np.asarray(p_W, float) + self.b

    def w(self, p_h):
        """sigma7_base point -> work-area point [m]."""
        return np.linalg.solve(self.A, np.asarray(p_h, float) - self.b)


@pytest.fixture(scope="module")
def world():
    return Scene()
