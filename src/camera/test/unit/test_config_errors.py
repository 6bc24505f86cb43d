"""Every camera config loader turns a bad value, wrong types included, into its own error
naming the file and the key (no ValueError traceback from int('zero'))."""

import subprocess
import sys
from pathlib import Path

import pytest

from camera.chain import CadConfig, ChainError
from camera.markers import MarkerConfig, MarkerConfigError
from camera.sim_world import SimWorld, SimWorldError

CONFIG = Path(__file__).resolve().parents[2] / "config"


def edited(tmp_path, name, old, new):
    text = (CONFIG / name).read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


@pytest.mark.parametrize(
    "old, new, key",
    [
        ("id: 0", "id: zero", "markers.divot.id"),
        ("id: 0", "id: true", "markers.divot.id"),
        ("id: 0", "id: 0.5", "markers.divot.id"),
        ("side_mm: 40.0", "side_mm: forty", "markers.divot.side_mm"),
        ("side_mm: 40.0", "side_mm: .nan", "markers.divot.side_mm"),
    ],
)
def test_a_bad_marker_value_is_a_marker_config_error_naming_the_key(tmp_path, old, new, key):
    path = edited(tmp_path, "markers.yaml", old, new)
    with pytest.raises(MarkerConfigError, match=key.replace(".", r"\.")) as info:
        MarkerConfig.load(path)
    assert str(path) in str(info.value)


def test_a_wrong_type_in_the_cad_and_sim_world_files_is_their_error(tmp_path):
    cad = (CONFIG / "cad.yaml").read_text(encoding="utf-8")
    key = next(ln.split(":")[0] for ln in cad.splitlines() if ln and ln[0].isalpha())
    path = tmp_path / "cad.yaml"
    path.write_text(
        "\n".join(f"{key}: [oops]" if ln.startswith(f"{key}:") else ln for ln in cad.splitlines()),
        encoding="utf-8",
    )
    with pytest.raises(ChainError, match=str(path)):
        CadConfig.load(path)
    world = (CONFIG / "sim_world.yaml").read_text(encoding="utf-8")
    path = tmp_path / "sim_world.yaml"
    path.write_text(world.replace("ground_z_mm:", "ground_z_mm: low #", 1), encoding="utf-8")
    with pytest.raises(SimWorldError, match=str(path)):
        SimWorld.load(path, MarkerConfig.load(CONFIG / "markers.yaml"))


def test_create_markers_reports_a_bad_markers_file_in_one_line(tmp_path):
    path = edited(tmp_path, "markers.yaml", "id: 0", "id: zero")
    script = Path(__file__).resolve().parents[2] / "nodes" / "create_markers.py"
    result = subprocess.run(
        [sys.executable, str(script), "--config", str(path), "--out-dir", str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert result.returncode != 0
    assert "Traceback" not in result.stderr
    assert "markers.divot.id = 'zero'" in result.stdout + result.stderr
