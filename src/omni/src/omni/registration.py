"""Where the haptic scene is registered: the mapping's parameters and the work area's place.

One source of truth for each number (thesis Appendix B/C; frames iiwa_link_0, metres):

- ``center_line`` and ``scaling_factor``: kuka_params_rt.yaml when omni_node is given its path
  (``~kuka_config``, read with ``kuka.config.load_config``), else omni's own parameters;
- ``ws_center`` (the target hole's mouth, T_KUKA^WS) and the mapping's ``anchor`` (the tool
  tip at the robot's home pose, where the handle's origin maps): with ``registration: topic``
  the running system's latched /kuka/ws_center and /kuka/home_pose, with ``params`` omni's
  ``ws_center`` and ``ws_center + home_offset`` straight up.
"""

from dataclasses import dataclass

import numpy as np

SOURCES = ("params", "topic")


class RegistrationError(ValueError):
    """The registration's inputs are missing or inconsistent."""


@dataclass(frozen=True)
class Registration:
    center_line: np.ndarray  # (3,) horizontal, iiwa_link_0
    scaling_factor: float
    ws_center: np.ndarray  # (3,) m, iiwa_link_0
    anchor: np.ndarray  # (3,) m, iiwa_link_0: tool tip at the home pose
    source: str  # one line for the log: where each number came from
    # the mapping: kuka.mapping.HapticToToolMapping(center_line, anchor, scaling_factor)


def resolve_registration(cfg, kuka=None, ws_center=None, home_tool_tip=None):
    """Registration of an OmniConfig ``cfg``; ``kuka``: a kuka.config.KukaConfig or None;
    ``ws_center``, ``home_tool_tip`` (3,) [m]: the topics' positions (needed when
    cfg.registration == "topic")."""
    if kuka is not None:
        center_line, scaling = np.asarray(kuka.center_line, float), float(kuka.scaling_factor)
        mapping_from = f"center_line, scaling_factor from {cfg.kuka_config}"
    else:
        center_line, scaling = np.asarray(cfg.center_line, float), float(cfg.scaling_factor)
        mapping_from = "center_line, scaling_factor from ~ (omni_params.yaml)"
    if cfg.registration == "topic":
        if ws_center is None or home_tool_tip is None:
            raise RegistrationError(
                "registration = topic needs /kuka/ws_center and /kuka/home_pose"
            )
        centre, anchor = np.asarray(ws_center, float), np.asarray(home_tool_tip, float)
        place_from = "ws_center from /kuka/ws_center, anchor from /kuka/home_pose"
        rise = anchor[2] - centre[2]
        if np.hypot(*(anchor - centre)[:2]) > 0.005 or not 0.0 <= rise <= 0.1:
            raise RegistrationError(
                f"/kuka/home_pose tool tip {np.round(anchor, 4).tolist()} m is not above "
                f"/kuka/ws_center {np.round(centre, 4).tolist()} m (allowed: within 5 mm of its "
                "vertical, 0..0.1 m higher)"
            )
    else:
        centre = np.asarray(cfg.ws_center, float)
        anchor = centre + np.array([0.0, 0.0, cfg.home_offset])
        place_from = "ws_center from ~ws_center, anchor = ws_center + ~home_offset up"
    return Registration(center_line, scaling, centre, anchor, f"{mapping_from}; {place_from}")
