"""kuka_params_rt.yaml and its strict loader (thesis Table 3)."""

import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from kuka.config import CONFIG_FILE, KEYS, ConfigError, load_config, parse_config

PACKAGE = Path(__file__).resolve().parents[2]


def default_data():
    with open(CONFIG_FILE, encoding="utf-8") as f:
        return yaml.safe_load(f)


def test_default_file_loads_in_si_units():
    c = load_config()
    assert c.robot == "LBR7R800"
    assert c.tool_length == pytest.approx(0.2497)
    assert c.scaling_factor == pytest.approx(0.8)
    assert c.opening_angle == pytest.approx(np.radians(60.0))
    np.testing.assert_allclose(c.home_pos, np.radians([-18, 60, 0, -60, 0, 60, 0]))


def test_file_keys_are_exactly_the_loader_keys_and_each_is_documented_in_the_header():
    data = default_data()
    assert set(data) == set(KEYS)
    header = CONFIG_FILE.read_text().split("\nrobot:")[0]
    for key in KEYS:
        assert re.search(rf"^# {key}\s", header, re.M), f"{key} not documented in the header"


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("robot", "LBR5"),
        ("flange", "gripper"),
        ("ip", "not-an-ip"),
        ("ip", 3232235777),  # an integer is no address string (ipaddress would take it)
        ("robot", ["LBR7R800"]),
        ("flange", 3),
        ("center_line", "x"),
        ("z_limits", {"low": 0.04}),
        ("max_tool_speed", "fast"),
        ("port", 0),
        ("port", 30001.5),
        ("center_line", [1.0, 0.0, 0.2]),
        ("center_line", [0.0, 0.0, 0.0]),
        ("center_line", [1.0, 0.0]),
        ("opening_angle", 0.0),
        ("opening_angle", 200.0),
        ("opening_angle", "wide"),
        ("z_limits", [0.14, 0.04]),
        ("z_limits", [-0.01, 0.1]),
        ("sphere_limits", [0.8, 0.7]),
        ("sphere_limits", [0.1, 0.2]),  # outer below |z - d1|: an empty layer
        ("tool_length", 0.0),
        ("tool_length", float("nan")),
        ("tool_thickness", 1.0),
        ("velocity_ptp", 1.5),
        ("velocity_ptp", True),
        ("home_pos", [0, 0, 0, 0, 0, 0]),
        ("home_pos", [0, 130, 0, 0, 0, 0, 0]),
        ("use_home_pos", "yes"),
        ("time_out", -1.0),
        ("scaling_factor", 0.0),
    ],
)
def test_bad_value_names_key_and_value(key, value):
    data = default_data()
    data[key] = value
    with pytest.raises(ConfigError, match=re.escape(key)) as e:
        parse_config(data)
    assert repr(value)[:6] in str(e.value) or str(value)[:6] in str(e.value)


def test_unknown_and_missing_keys_are_rejected():
    data = default_data()
    data["tool_lenght"] = 0.2
    with pytest.raises(ConfigError, match="unknown key.*tool_lenght"):
        parse_config(data)
    data = default_data()
    del data["time_out"]
    with pytest.raises(ConfigError, match="missing key.*time_out"):
        parse_config(data)


def test_unreadable_file_names_the_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: [unclosed\n")
    with pytest.raises(ConfigError, match="bad.yaml"):
        load_config(bad)
    with pytest.raises(ConfigError, match="missing.yaml"):
        load_config(tmp_path / "missing.yaml")


def test_every_key_is_read_by_code_outside_the_loader():
    """STYLE: every YAML key is used. Each key must appear as `config.<key>` in the package."""
    sources = [
        p.read_text()
        for p in [*(PACKAGE / "src" / "kuka").glob("*.py"), *(PACKAGE / "nodes").glob("*.py")]
        if p.name != "config.py"
    ]
    text = "\n".join(sources)
    unused = [k for k in KEYS if not re.search(rf"config\.{k}\b", text)]
    assert unused == []
