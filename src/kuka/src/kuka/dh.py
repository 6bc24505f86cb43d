"""Forward kinematics from the modified DH table, in plain numpy.

An implementation independent of KDL and of the URDF: the simulated iiwa answers `Eef_pos`
with it, and the tests check the KDL chain against it.
"""

import numpy as np


def dh_link(alpha, d, theta):
    """Modified DH (Craig) link transform (4, 4), a = 0: RotX(alpha) @ RotZ(theta) @ TransZ(d)."""
    ca, sa, ct, st = np.cos(alpha), np.sin(alpha), np.cos(theta), np.sin(theta)
    return np.array(
        [
            [ct, -st, 0.0, 0.0],
            [st * ca, ct * ca, -sa, -sa * d],
            [st * sa, ct * sa, ca, ca * d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def dh_fkine(model, q, tool=None):
    """Pose (4, 4) of iiwa_link_ee (or of `tool`, a (4, 4) in the flange) in iiwa_link_0.

    model: kuka.robot_model.RobotModel; q: joint positions (7,) [rad].
    """
    T = np.eye(4)
    for alpha, d, theta in zip(model.dh_alpha, model.dh_d, np.asarray(q, dtype=float), strict=True):
        T = T @ dh_link(alpha, d, theta)
    return T if tool is None else T @ tool
