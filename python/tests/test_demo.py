"""The main job, python/demo.py: its arguments, its default scenario and what it writes."""

import subprocess
import sys

import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "python"))
import demo  # noqa: E402

DEMO = [sys.executable, str(ROOT / "python" / "demo.py")]


@pytest.fixture(scope="module")
def variables(model_description):
    return {v.name: v for v in model_description.modelVariables}


def test_the_default_scenario_steps_the_depth_reference_in_turbulence(variables):
    s = demo.scenario_of([], variables, 1200.0, 0.1)
    assert s["start"] == {"depth_control": True, "turbulence_intensity": 0.1, "depth_ref": 75.0}
    assert s["steps"] == [{"time": 400.0, "set": {"depth_ref": 65.0}}]


def test_a_shorter_run_drops_the_default_step_it_would_never_reach(variables):
    s = demo.scenario_of([], variables, 300.0, 0.1)
    assert s["start"]["depth_ref"] == 75.0 and s["steps"] == []


def test_arguments_are_typed_and_replace_the_defaults(variables):
    s = demo.scenario_of(
        ["depth_control=false", "cable_segments=10", "flow_speed=0:1.4,600:2.0", "depth_ref=70"],
        variables,
        1200.0,
        0.1,
    )
    assert s["start"]["depth_control"] is False
    assert s["start"]["cable_segments"] == 10 and isinstance(s["start"]["cable_segments"], int)
    assert s["start"]["flow_speed"] == 1.4 and s["start"]["depth_ref"] == 70.0
    assert s["steps"] == [{"time": 600.0, "set": {"flow_speed": 2.0}}]


def test_a_design_file_is_named_absolutely(variables, tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    s = demo.scenario_of(["design_file=designs/seed.toml"], variables, 60.0, 0.1)
    assert s["start"]["design_file"] == str(ROOT / "designs" / "seed.toml")
    s = demo.scenario_of(["design_file=", "wing_span=20"], variables, 60.0, 0.1)
    assert s["start"]["design_file"] == "" and s["start"]["wing_span"] == 20.0


@pytest.mark.parametrize(
    "argument, words",
    [
        ("fill_fore=2", "outside its range"),
        ("depth_control=maybe", "give true or false"),
        ("cable_segments=20.5", "whole number"),
        ("nosuch=1", "no variable nosuch"),
        ("depth=3", "is an output"),
        ("kp=0:1,10:2", "is a parameter"),
        ("depth_ref=0:75,123.45:70", "not a multiple of the step"),
        ("depth_ref=0:75,5000:70", "outside the run"),
        ("fill_fore", "is not NAME=VALUE"),
        ("--stop-time=0", "must be a positive multiple"),
        ("--stop-time=0.05", "must be a positive multiple"),
    ],
)
def test_a_bad_argument_gets_the_usage_and_the_reason_not_a_traceback(fmu_path, argument, words):
    done = subprocess.run(DEMO + ["--fmu", str(fmu_path), argument], capture_output=True, text=True)
    assert done.returncode == 2
    assert done.stderr.startswith("usage: cargo xtask demo") and words in done.stderr, done.stderr
    assert "Traceback" not in done.stderr


def test_a_run_of_a_design_file_writes_its_summary(fmu_path, tmp_path):
    done = subprocess.run(
        DEMO + ["--fmu", str(fmu_path), "--out", str(tmp_path), "--stop-time", "10"]
        + ["design_file=" + str(ROOT / "designs" / "seed.toml")],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr
    assert "design_file=seed.toml" in done.stdout and (tmp_path / "demo.png").is_file()


def test_a_design_the_fmu_refuses_ends_the_run_with_its_reason(fmu_path):
    done = subprocess.run(
        DEMO + ["--fmu", str(fmu_path), "--stop-time", "10", "design_file=/no/such/design.toml"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 1 and "Traceback" not in done.stderr, done.stderr
    assert "the FMU refused the run" in done.stderr
    assert "design file /no/such/design.toml: No such file" in done.stdout + done.stderr


def test_a_short_run_writes_its_csv_plot_and_summary(fmu_path, tmp_path):
    done = subprocess.run(
        DEMO + ["--fmu", str(fmu_path), "--out", str(tmp_path), "--stop-time", "60", "depth_ref=0:75,30:70"],
        capture_output=True,
        text=True,
        env={"MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin"},
    )
    assert done.returncode == 0, done.stderr
    assert "at 30 s: depth_ref=70" in done.stdout and "depth" in done.stdout
    header = (tmp_path / "demo.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time" and "depth" in header and "control_command" in header
    assert (tmp_path / "demo.png").stat().st_size > 10_000
