"""The configurations: the thesis's four and their spellings, the fifth (SHML, markerless), the
calibration modes, and trials.csv rows of the four-configuration format."""

import csv

import pytest

from experiments.configurations import (
    CONFIGURATIONS,
    DEFAULT_CONFIGS,
    THESIS_ORDER,
    Configuration,
    ConfigurationError,
    parse_configurations,
)
from experiments.runner import Runner, read_rows
from experiments.trial import TrialRow


def test_the_default_run_is_the_thesis_four():
    configs = parse_configurations(DEFAULT_CONFIGS)
    assert [c.name for c in configs] == ["NCNH", "SCNH", "SHNC", "SHSC"]
    assert tuple(c.name for c in configs) == THESIS_ORDER
    assert [c.calibration for c in configs] == ["cad", "camera", "cad", "camera"]
    assert [c.haptic_feedback for c in configs] == [False, False, True, True]


def test_the_thesis_spellings_and_the_fifth_configuration_parse():
    configs = parse_configurations(" ncsh, SCSH ,SHML,mlsh,NCNH")
    assert [c.name for c in configs] == ["SHNC", "SHSC", "SHML", "NCNH"]  # MLSH = SHML, once
    shml = CONFIGURATIONS["SHML"]
    assert shml.haptic_feedback and shml.calibration == "markerless"
    assert shml.thesis_name is None


def test_an_unknown_name_is_refused_naming_it_and_the_allowed_ones():
    with pytest.raises(ConfigurationError, match=r"'SHXX' is not one of .*SHML.*MLSH"):
        parse_configurations("NCNH,SHXX")
    with pytest.raises(ConfigurationError, match="calibration = 'markers'"):
        Configuration("X", True, "markers", None)


def test_run_experiment_defaults_to_the_thesis_four():
    from test_operator_config_option import load_node

    assert load_node().parse_args(["--out", "x"]).configs == DEFAULT_CONFIGS


def test_rows_of_the_old_format_are_read_and_rewritten(tmp_path):
    """trials.csv written before the calibration modes (bool camera_calibration) resumes: its
    rows read as cad/camera and the file is rewritten with today's header."""
    old = [c if c != "calibration" else "camera_calibration" for c in TrialRow.columns()]
    path = tmp_path / "trials.csv"
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=old)
        w.writeheader()
        for name, cam in (("NCNH", "False"), ("SHSC", "True")):
            row = TrialRow.start(CONFIGURATIONS[name], 0, 1000, "lockstep").as_dict()
            row.pop("calibration")
            w.writerow({**row, "camera_calibration": cam})
    assert [r.calibration for r in read_rows(path)] == ["cad", "camera"]
    Runner(object(), [], 1, 1, tmp_path, log=lambda _: None)
    with open(path, newline="") as f:
        assert next(csv.reader(f)) == TrialRow.columns()
    assert [(r.configuration, r.calibration) for r in read_rows(path)] == [
        ("NCNH", "cad"),
        ("SHSC", "camera"),
    ]
