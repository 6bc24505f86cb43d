"""The virtual scene of thesis 6.2.3, registered to the robot's work area.

Frames: meshes are stored in the work-area frame ``W`` (m; origin at the target hole's mouth,
z up along the hole axis, x along the robot's centre line, see :mod:`omni.mesh_generator`).
``W`` sits at the workspace centre T_KUKA^WS in ``iiwa_link_0``; the robot frame maps into the
haptic frame ``sigma7_base`` through the *same* haptic-to-tool mapping listener.py uses
(``kuka.mapping.HapticToToolMapping``, passed in, whose anchor is the tool tip at the home pose,
15 mm above the hole). So the hole rendered on the handle is exactly where the robot drills:
``mapping.haptic_to_robot(hole in sigma7_base) == ws_center``.
"""

import numpy as np

from omni.collider import TriangleCollider
from omni.effects import ViscousSphere
from omni.rendering import ProxyRenderer

PRISM, GUIDE = 0, 1
OBJECT_NAMES = ("prism", "guide")


def work_area_rotation(center_line):
    """Rotation (3, 3) of W in iiwa_link_0: columns x (centre line, horizontal), y, z (up)."""
    c = np.asarray(center_line, dtype=float)
    x = np.array([c[0], c[1], 0.0]) / np.hypot(c[0], c[1])
    z = np.array([0.0, 0.0, 1.0])
    return np.column_stack([x, np.cross(z, x), z])


def work_area_to_haptic(mapping, ws_center, center_line):
    """Affine map W -> sigma7_base as (A (3, 3), b (3,)): p_haptic = A @ p_W + b.

    It is robot_to_haptic(ws_center + R_W p_W) written as one matrix, so positions scale by
    1 / scaling_factor; ``mapping`` provides R_haptic_to_robot, scaling_factor, robot_to_haptic.
    """
    R_W = work_area_rotation(center_line)
    A = mapping.R_haptic_to_robot.T @ R_W / mapping.scaling_factor
    b = mapping.robot_to_haptic(np.asarray(ws_center, dtype=float))
    return A, b


class HapticScene:
    """Prism and guide (meshes in sigma7_base) rendered with a proxy, plus the viscous sphere.

    ``meshes``: (prism, guide) TriangleMesh in sigma7_base; ``stiffness`` (2,) [N/m] already
    clamped; ``viscous``: ViscousSphere in sigma7_base; ``max_force`` [N].
    """

    def __init__(self, meshes, stiffness, viscous, max_force, cell_size=0.004, use_grid=True):
        self.meshes = list(meshes)
        triangles = np.concatenate([m.triangles for m in self.meshes])
        ids = np.concatenate([np.full(len(m.faces), i) for i, m in enumerate(self.meshes)])
        self.collider = TriangleCollider(triangles, ids, cell_size=cell_size, use_grid=use_grid)
        self.renderer = ProxyRenderer(self.collider, stiffness, max_force)
        self.viscous = viscous
        self.max_force = float(max_force)
        self.feedback_enabled = True
        self.last_contact_force = np.zeros(3)
        self.last_viscous_force = np.zeros(3)

    def set_feedback(self, enabled, device_position):
        """Prism and guide forces on/off (viscosity stays); the proxy restarts at the device."""
        self.feedback_enabled = bool(enabled)
        self.renderer.enabled = self.feedback_enabled
        self.renderer.reset(device_position)

    def warm_up(self):
        """The renderer's compiled step loaded before the haptic loop (ProxyRenderer.warm_up)."""
        self.renderer.warm_up()

    def reset(self, device_position):
        """Start rendering with the proxy at the device position (3,) [m]."""
        self.renderer.reset(device_position)

    @property
    def proxy(self):
        return self.renderer.proxy

    def force(self, position, velocity):
        """Total scene force (3,) [N] at ``position`` [m], ``velocity`` [m/s]."""
        contact = self.renderer.render(position)
        viscous = self.viscous.force(position, velocity)
        self.last_contact_force, self.last_viscous_force = contact, viscous
        total = contact + viscous
        norm = float(np.sqrt(total @ total))
        return total * (self.max_force / norm) if norm > self.max_force else total


def build_scene(
    prism_W,
    guide_W,
    mapping,
    ws_center,
    center_line,
    stiffness,
    viscosity,
    viscous_radius,
    max_force,
    use_grid=True,
):
    """HapticScene from work-area meshes registered with ``mapping`` (see module docstring).

    The viscous sphere is centred on the haptic origin with ``viscous_radius`` [m]."""
    A, b = work_area_to_haptic(mapping, ws_center, center_line)
    meshes = [prism_W.transformed(A, b), guide_W.transformed(A, b)]
    viscous = ViscousSphere(np.zeros(3), viscous_radius, viscosity)
    return HapticScene(meshes, stiffness, viscous, max_force, use_grid=use_grid)
