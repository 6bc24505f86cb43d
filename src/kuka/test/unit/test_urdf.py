"""The generated URDF parses (urdfdom's check_urdf) and agrees with the DH kinematics."""

import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from kuka.dh import dh_fkine
from kuka.kinematics import tool_in_flange
from kuka.robot_model import load_robot_model
from kuka.rotations import abc_to_rotation
from kuka.urdf import make_urdf

NODES = Path(__file__).resolve().parents[2] / "nodes"
FRAMES = [
    *(f"iiwa_link_{i}" for i in range(8)),
    "iiwa_link_ee",
    "tool_tip",
    "camera_link",
    "camera_rgb_optical_frame",
    "camera_depth_optical_frame",
]


def urdf_fk(root, q, target):
    """Pose (4, 4) of link `target` in iiwa_link_0 from the URDF's joints (numpy)."""
    joints = {j.find("child").get("link"): j for j in root.iter("joint")}
    chain = []
    link = target
    while link in joints:
        chain.append(joints[link])
        link = joints[link].find("parent").get("link")
    T = np.eye(4)
    for j in reversed(chain):
        o = j.find("origin")
        step = np.eye(4)
        step[:3, 3] = [float(x) for x in o.get("xyz").split()]
        r, p, y = (float(x) for x in o.get("rpy").split())
        step[:3, :3] = abc_to_rotation([y, p, r])
        if j.get("type") == "revolute":
            axis = np.array([float(x) for x in j.find("axis").get("xyz").split()])
            i = int(j.get("name").rsplit("_", 1)[1]) - 1
            K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
            rot = np.eye(4)
            rot[:3, :3] = np.eye(3) + np.sin(q[i]) * K + (1 - np.cos(q[i])) * K @ K
            step = step @ rot
        T = T @ step
    return T


@pytest.mark.parametrize("robot", ["LBR7R800", "LBR14R820"])
def test_urdf_frames_limits_and_kinematics(robot):
    model = load_robot_model(robot)
    root = ET.fromstring(make_urdf(model, 0.2497, 0.005))
    assert sorted(link.get("name") for link in root.iter("link")) == sorted(FRAMES)
    for i in range(7):
        limit = root.find(f"joint[@name='iiwa_joint_{i + 1}']/limit")
        assert float(limit.get("upper")) == pytest.approx(model.position_limits[i], abs=1e-6)
        assert float(limit.get("velocity")) == pytest.approx(model.velocity_limits[i], abs=1e-6)
    rng = np.random.default_rng(5)
    for _ in range(20):
        q = rng.uniform(-1, 1, 7) * model.position_limits
        np.testing.assert_allclose(urdf_fk(root, q, "iiwa_link_ee"), dh_fkine(model, q), atol=1e-9)
        np.testing.assert_allclose(
            urdf_fk(root, q, "tool_tip"), dh_fkine(model, q, tool_in_flange(0.2497)), atol=1e-9
        )
    optical = urdf_fk(root, np.zeros(7), "camera_rgb_optical_frame")
    flange = dh_fkine(model, np.zeros(7))
    np.testing.assert_allclose(optical[:3, :3], flange[:3, :3], atol=1e-9)  # looks along the burr


@pytest.mark.skipif(shutil.which("check_urdf") is None, reason="liburdfdom-tools not installed")
def test_cli_output_passes_check_urdf(tmp_path):
    out = subprocess.run(
        [sys.executable, str(NODES / "make_urdf.py"), "--robot", "LBR14R820"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    path = tmp_path / "iiwa.urdf"
    path.write_text(out)
    result = subprocess.run(["check_urdf", str(path)], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "robot name is: lbr14r820" in result.stdout


def test_cli_rejects_an_unknown_robot():
    result = subprocess.run(
        [sys.executable, str(NODES / "make_urdf.py"), "--robot", "LBR5"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 1
    assert "LBR5" in result.stderr
