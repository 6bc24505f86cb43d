"""lockstep_sweep.py: one operator.yaml per level that differs from the package's in that one
value only (and is accepted by the engine), the nominal run shared by every parameter."""

import csv
from pathlib import Path

import yaml
from load_file import load_file

from experiments.lockstep import LockstepEngine
from experiments.operator_params import CONFIG_FILE, OperatorConfig, OperatorParams

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "lockstep_sweep.py"


def load_script():
    return load_file("lockstep_sweep", SCRIPT)


def test_level_file_changes_only_its_parameter(tmp_path):
    sweep = load_script()
    path = tmp_path / "level.yaml"
    sweep.write_config(path, "reentry_sd", 0.0008)
    got, ref = yaml.safe_load(path.read_text()), yaml.safe_load(CONFIG_FILE.read_text())
    assert got["reentry_sd"]["value"] == 0.0008
    assert {k: v for k, v in got.items() if k != "reentry_sd"} == {
        k: v for k, v in ref.items() if k != "reentry_sd"
    }
    engine = LockstepEngine(operator_config_file=path)
    assert OperatorParams.nominal(engine.operator_config).reentry_sd == 0.0008
    assert OperatorParams.nominal(OperatorConfig.load()).reentry_sd == 0.0004


def test_runs_share_the_nominal_and_skip_its_level():
    sweep = load_script()
    runs = sweep.runs()
    assert runs[0] == (sweep.NOMINAL, None, None)
    assert len(runs) == 1 + sum(len(v) - 1 for v in sweep.LEVELS.values())
    for key in sweep.LEVELS:
        assert sweep.nominal_value(key) not in [v for _, k, v in runs if k == key]


def write_rows(path, rows):
    path.parent.mkdir(parents=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, ["status", "haptic_feedback", "error_global_mm", "diameter_error_mm"])
        w.writeheader()
        w.writerows(rows)


def test_summary_counts_the_nominal_run_at_every_parameter(tmp_path):
    sweep = load_script()
    row = {"status": "ok", "haptic_feedback": "True", "diameter_error_mm": "0.2"}
    write_rows(
        tmp_path / sweep.NOMINAL / "trials.csv",
        [dict(row, error_global_mm="0.4"), dict(row, error_global_mm="0.6")],
    )
    write_rows(
        tmp_path / "aim_sd=1.2mm" / "trials.csv",
        [dict(row, error_global_mm="1.0"), dict(row, status="no hole", error_global_mm="9")],
    )
    summary = sweep.summarise(sweep.read_sweep(tmp_path))
    for key in sweep.LEVELS:
        n, pos, pos_sd, dia, _ = summary[(key, sweep.nominal_value(key), True)]
        assert (n, round(pos, 9), round(pos_sd, 9), dia) == (2, 0.5, round(2**-0.5 * 0.2, 9), 0.2)
    assert summary[("aim_sd", 0.0012, True)][:2] == (1, 1.0)  # the trial without a hole is out
