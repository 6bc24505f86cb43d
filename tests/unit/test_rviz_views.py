"""The three rviz views (launch/*.rviz) show only what the system publishes, in the right frames.

The views replace the thesis's OpenGL windows; a topic renamed in a node, or a typo in a view,
would leave an empty display without any error, so this test ties every display's topic to the
interface contract (docs: /work/shared/ARCHITECTURE.md) and to the node that publishes it.
"""

import re
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
LAUNCH = ROOT / "launch"

# Topics the running system publishes that a view may show: topic -> message type.
PUBLISHED = {
    "/kuka/workspace_markers": "visualization_msgs/MarkerArray",  # listener.py, latched
    "/kuka/target_markers": "visualization_msgs/MarkerArray",  # listener.py, raw + constrained
    "/omni/scene_markers": "visualization_msgs/MarkerArray",  # omni_node.py, latched
    "/omni/markers": "visualization_msgs/MarkerArray",  # omni_node.py: drill, proxy, force
    "/camera/rgb/image_raw": "sensor_msgs/Image",  # camera_node.py
    "/camera/rgb/debug_image": "sensor_msgs/Image",  # RGB_reader.py: detected markers drawn
    "/camera/cloud": "sensor_msgs/PointCloud2",  # camera_node.py
}
# Frames of the contract's tf tree (Appendix A, URDF links); each TF display lists them all.
FRAMES = {
    "iiwa_link_0",
    *(f"iiwa_link_{i}" for i in range(1, 8)),
    "iiwa_link_ee",
    "tool_tip",
    "camera_link",
    "camera_rgb_optical_frame",
    "camera_depth_optical_frame",
    "qr_divot",
    "qr_divot_corrected",
    "qr_cut",
    "ws_center",
    "sigma7_base",
    "sigma7_handle",
    "chai3d_world",
    "marker_0",
    "marker_1",
}
# rviz display class -> the message type it subscribes to.
DISPLAY_TYPES = {
    "rviz/MarkerArray": "visualization_msgs/MarkerArray",
    "rviz/Image": "sensor_msgs/Image",
    "rviz/PointCloud2": "sensor_msgs/PointCloud2",
}
TOPIC_KEYS = ("Topic", "Marker Topic", "Image Topic")

VIEWS = {
    # file: (fixed frame, view target frame, display classes it must have, topics it must show)
    "workspace_inspection.rviz": (
        "iiwa_link_0",
        "iiwa_link_0",
        {"rviz/RobotModel", "rviz/TF", "rviz/MarkerArray", "rviz/Image", "rviz/PointCloud2"},
        {
            "/kuka/workspace_markers",
            "/kuka/target_markers",
            "/camera/rgb/debug_image",
            "/camera/cloud",
        },
    ),
    "virtual_environment.rviz": (
        "chai3d_world",
        "<Fixed Frame>",
        {"rviz/TF", "rviz/MarkerArray"},
        {"/omni/scene_markers", "/omni/markers"},
    ),
    "tool_tip_view.rviz": (
        "iiwa_link_0",
        "tool_tip",
        {"rviz/TF", "rviz/MarkerArray", "rviz/Image", "rviz/PointCloud2"},
        {"/kuka/target_markers", "/camera/rgb/image_raw", "/camera/cloud"},
    ),
}


def load(name):
    return yaml.safe_load((LAUNCH / name).read_text())


def displays(config):
    return config["Visualization Manager"]["Displays"]


def topic_of(display):
    keys = [k for k in TOPIC_KEYS if k in display]
    assert len(keys) <= 1, f"display {display['Name']!r} has several topic keys {keys}"
    return display[keys[0]] if keys else None


@pytest.mark.parametrize("name", sorted(VIEWS))
def test_every_display_topic_is_published_with_the_displayed_type(name):
    for d in displays(load(name)):
        topic = topic_of(d)
        if d["Class"] in DISPLAY_TYPES:
            assert topic is not None, f"{name}: display {d['Name']!r} has no topic"
        if topic is None:
            continue
        assert topic in PUBLISHED, f"{name}: {d['Name']!r} shows {topic}, which nothing publishes"
        assert (
            DISPLAY_TYPES[d["Class"]] == PUBLISHED[topic]
        ), f"{name}: {d['Name']!r} is a {d['Class']} on {topic} ({PUBLISHED[topic]})"


@pytest.mark.parametrize("name", sorted(VIEWS))
def test_view_has_its_displays_frames_and_target(name):
    fixed, target, classes, topics = VIEWS[name]
    config = load(name)
    vm = config["Visualization Manager"]
    assert vm["Global Options"]["Fixed Frame"] == fixed
    assert vm["Views"]["Current"]["Target Frame"] == target
    assert classes <= {d["Class"] for d in displays(config)}
    shown = {topic_of(d) for d in displays(config) if d.get("Enabled", True)}
    assert topics <= shown, f"{name}: missing {sorted(topics - shown)}"


@pytest.mark.parametrize("name", sorted(VIEWS))
def test_tf_displays_list_only_contract_frames(name):
    for d in displays(load(name)):
        if d["Class"] != "rviz/TF":
            continue
        # rviz enables a frame it has no entry for, so each view lists every frame of the tree
        listed = {k: v["Value"] for k, v in d["Frames"].items() if k != "All Enabled"}
        assert set(listed) == FRAMES, f"{name}: frames differ by {sorted(set(listed) ^ FRAMES)}"
        assert any(listed.values()), f"{name}: TF display {d['Name']!r} shows no frame"
    for d in displays(load(name)):
        if "Reference Frame" in d:
            assert d["Reference Frame"] in FRAMES


@pytest.mark.parametrize("name", sorted(VIEWS))
def test_window_is_1600_by_1000_with_every_image_panel_docked(name):
    config = load(name)
    geometry = config["Window Geometry"]
    assert (geometry["Width"], geometry["Height"]) == (1600, 1000)
    # The Qt dock state names each dock (UTF-16 big-endian); an image display whose name is
    # not in it would open as a floating or hidden panel.
    state = bytes.fromhex(geometry["QMainWindow State"]).decode("utf-16-be", errors="replace")
    for d in displays(config):
        if d["Class"] == "rviz/Image":
            assert d["Name"] in state, f"{name}: image panel {d['Name']!r} not in the dock state"


def test_nodes_publish_the_displayed_topics_with_those_types():
    """The PUBLISHED table above is what the nodes really create (catches a renamed topic)."""
    found = {}
    for node in (ROOT / "src").glob("*/nodes/*.py"):
        for topic, kind in re.findall(r'Publisher\(\s*"([^"]+)",\s*(\w+)', node.read_text()):
            found[topic] = kind
    for topic, kind in PUBLISHED.items():
        assert found.get(topic) == kind.split("/")[1], f"{topic}: published as {found.get(topic)}"


def test_full_system_launch_opens_the_three_views():
    text = (LAUNCH / "full_system.launch").read_text()
    opened = set(re.findall(r"-d \$\(dirname\)/(\w+\.rviz)", text))
    assert opened == set(VIEWS)
