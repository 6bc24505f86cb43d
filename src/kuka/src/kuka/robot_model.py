"""The LBR iiwa models of config/iiwa_models.yaml: URDF joints, derived DH, limits, in SI units.

Everything that needs a joint limit (URDF, IK, workspace guard, simulated iiwa) reads it here.
The geometry is described once, as URDF joints; the DH table is derived from it at load
(kuka.dh.dh_from_urdf_joints).
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from kuka.dh import DhDerivationError, dh_from_urdf_joints

MODELS_FILE = Path(__file__).resolve().parents[2] / "config" / "iiwa_models.yaml"
JOINT_NAMES = tuple(f"iiwa_joint_{i}" for i in range(1, 8))


class RobotModelError(ValueError):
    """Unknown robot or flange, or a malformed model file."""


@dataclass(frozen=True)
class RobotModel:
    """One iiwa with one flange. Angles in rad, lengths in m, arrays of shape (7,)."""

    name: str
    flange: str
    dh_alpha: np.ndarray  # alpha_(i-1) [rad], derived from the URDF joints
    dh_d: np.ndarray  # d_i [m], derived; d[6] includes the flange
    urdf_joint_origins: np.ndarray  # (7, 3) [m]
    urdf_joint_axes: np.ndarray  # (7, 3)
    flange_offset_a7: float  # link 7 -> A7 flange [m]
    flange_length: float  # A7 flange -> iiwa_link_ee [m]
    position_limits: np.ndarray  # symmetric +- [rad]
    velocity_limits: np.ndarray  # [rad/s]

    @property
    def joint_names(self):
        return JOINT_NAMES

    def within_limits(self, q, margin=0.0):
        """True when every joint of q (7,) [rad] is at least `margin` [rad] inside its limit."""
        # nan and inf fail the comparison, so it alone decides (one reduction: this runs at 1 kHz)
        return bool((np.abs(np.asarray(q, dtype=float)) <= self.position_limits - margin).all())


def load_robot_model(robot="LBR7R800", flange="media_flange", path=MODELS_FILE):
    """Load `robot` (LBR7R800 | LBR14R820) with `flange` (none | media_flange | ...)."""
    with open(path, encoding="utf-8") as f:
        data = yaml.safe_load(f)
    models, flanges = data["models"], data["flanges"]
    if robot not in models:
        raise RobotModelError(f"robot = {robot!r}: allowed values {sorted(models)}")
    if flange not in flanges:
        raise RobotModelError(f"flange = {flange!r}: allowed values {sorted(flanges)}")
    m = models[robot]
    flange_length = float(flanges[flange])
    origins = np.array(m["urdf_joint_origins"], dtype=float)
    axes = np.array(m["urdf_joint_axes"], dtype=float)
    if origins.shape != (7, 3) or axes.shape != (7, 3):
        raise RobotModelError(f"{path}: {robot}: urdf_joint_origins and axes must be 7 x 3")
    try:
        alpha, d = dh_from_urdf_joints(origins, axes, float(m["flange_offset_a7"]))
    except DhDerivationError as e:
        raise RobotModelError(f"{path}: {robot}: no DH table for these URDF joints: {e}") from e
    d[6] += flange_length
    return RobotModel(
        name=robot,
        flange=flange,
        dh_alpha=alpha,
        dh_d=d,
        urdf_joint_origins=origins,
        urdf_joint_axes=axes,
        flange_offset_a7=float(m["flange_offset_a7"]),
        flange_length=flange_length,
        position_limits=np.radians(m["position_limits_deg"]),
        velocity_limits=np.radians(m["velocity_limits_deg_s"]),
    )
