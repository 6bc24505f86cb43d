"""Where the registration's numbers come from: omni's params, kuka_params_rt.yaml, the topics."""

from pathlib import Path

import numpy as np
import pytest

from kuka.config import CONFIG_FILE, load_config
from kuka.mapping import HapticToToolMapping
from omni.config import ConfigError, OmniConfig
from omni.registration import RegistrationError, resolve_registration

PACKAGE = Path(__file__).resolve().parents[2]


def mapping(reg):
    return HapticToToolMapping(reg.center_line, reg.anchor, reg.scaling_factor)


def test_params_anchor_is_ws_center_plus_home_offset_and_mapping_from_params():
    cfg = OmniConfig.from_dict({}, PACKAGE)
    reg = resolve_registration(cfg)
    np.testing.assert_allclose(reg.anchor, np.asarray(cfg.ws_center) + [0, 0, cfg.home_offset])
    np.testing.assert_allclose(reg.center_line, cfg.center_line)
    np.testing.assert_allclose(mapping(reg).haptic_to_robot(np.zeros(3)), reg.anchor)
    assert "omni_params.yaml" in reg.source


def test_kuka_config_is_the_one_source_of_center_line_and_scaling():
    cfg = OmniConfig.from_dict(
        {"kuka_config": str(CONFIG_FILE), "scaling_factor": 2.0, "center_line": [1.0, 0, 0]},
        PACKAGE,
    )
    kuka = load_config(CONFIG_FILE)
    reg = resolve_registration(cfg, kuka)
    np.testing.assert_allclose(reg.center_line, kuka.center_line)
    assert reg.scaling_factor == kuka.scaling_factor
    assert str(CONFIG_FILE) in reg.source


def test_topic_registration_uses_the_robots_home_tool_tip_as_anchor():
    cfg = OmniConfig.from_dict({"registration": "topic"}, PACKAGE)
    centre = np.array([0.66, -0.22, 0.09])
    home = centre + [0.0002, -0.0001, 0.015]  # the home pose's tool tip (IK, FK)
    reg = resolve_registration(cfg, None, centre, home)
    np.testing.assert_allclose(reg.anchor, home)
    np.testing.assert_allclose(reg.ws_center, centre)
    np.testing.assert_allclose(mapping(reg).haptic_to_robot(np.zeros(3)), home)
    with pytest.raises(RegistrationError, match="needs /kuka/ws_center"):
        resolve_registration(cfg)
    with pytest.raises(RegistrationError, match="not above"):
        resolve_registration(cfg, None, centre, centre + [0.02, 0.0, 0.015])


def test_bad_registration_params_are_named():
    with pytest.raises(ConfigError, match="~registration = 'camera'"):
        OmniConfig.from_dict({"registration": "camera"}, PACKAGE)
    with pytest.raises(ConfigError, match="~kuka_config"):
        OmniConfig.from_dict({"kuka_config": "/nowhere/kuka_params_rt.yaml"}, PACKAGE)
    with pytest.raises(ConfigError, match="~registration_timeout"):
        OmniConfig.from_dict({"registration_timeout": 0.0}, PACKAGE)
