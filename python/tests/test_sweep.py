"""python/sweep.py: a 2-worker LocalCluster sweep gives what each case gives alone through FMPy's
simulate_fmu, records a failing case and goes on, and a rerun skips the finished cases."""

import os
import subprocess
import sys

import pyarrow.parquet as pq
import pytest
from fmpy import simulate_fmu

from conftest import ROOT

# Short cases keep the module at a few seconds; 30 s is 300 doSteps, enough to leave the start.
DURATION = 30.0
SPEEDS, SEEDS = (1.0, 1.6), (1, 2)
FILL, INTENSITY = 0.5, 0.1
# The sweep and simulate_fmu make the same FMI calls in the same order, so only the summary's
# arithmetic may differ (numpy against numpy, here), far inside this.
RELATIVE = 1e-9
# The command line of the 2-worker sweep, run twice.
TWO_WORKERS = [
    *("--workers", "2", "--speeds", ",".join(map(str, SPEEDS)), "--fills", f"{FILL}:{FILL}"),
    *("--seeds", ",".join(map(str, SEEDS)), "--ti", str(INTENSITY)),
]


def sweep(fmu_path, out, *args):
    """Runs python/sweep.py as `cargo xtask sweep` does; returns its standard output."""
    done = subprocess.run(
        [sys.executable, str(ROOT / "python/sweep.py"), "--fmu", str(fmu_path), "--out", str(out)]
        + ["--duration", str(DURATION), *args],
        capture_output=True,
        text=True,
        env=os.environ | {"MPLBACKEND": "Agg"},
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


@pytest.fixture(scope="module")
def swept(fmu_path, tmp_path_factory):
    """(out directory, standard output) of 2 speeds × 1 fill × 2 seeds on 2 workers."""
    out = tmp_path_factory.mktemp("sweep")
    stdout = sweep(fmu_path, out, *TWO_WORKERS)
    return out, stdout


def test_sweep_matches_each_case_alone(swept, unzipdir):
    out, stdout = swept
    assert "ran 4 cases (0 failed)" in stdout
    # Every worker extracted and instantiated once, then reset between its cases.
    assert "FMU extractions per worker: [1, 1]" in stdout
    rows = pq.read_table(out / "results.parquet").to_pylist()
    series = pq.read_table(out / "timeseries.parquet").to_pylist()
    assert sorted((r["flow_speed"], r["seed"]) for r in rows) == [(s, n) for s in SPEEDS for n in SEEDS]
    for row in rows:
        assert row["status"] == "ok" and row["message"] == ""
        start_values = {
            "flow_speed": row["flow_speed"],
            "fill_fore": FILL,
            "fill_aft": FILL,
            "turbulence_seed": row["seed"],
            "turbulence_intensity": INTENSITY,
        }
        alone = simulate_fmu(
            str(unzipdir),
            stop_time=DURATION,
            output_interval=0.1,
            start_values=start_values,
            output=["depth", "pitch", "power", "cable_tension_top"],
        )
        expected = {
            "final_depth": alone["depth"][-1],
            "final_pitch": alone["pitch"][-1],
            "mean_power": alone["power"].mean(),
            "std_power": alone["power"].std(),
            "max_tension": alone["cable_tension_top"].max(),
        }
        for name, value in expected.items():
            assert row[name] == pytest.approx(value, rel=RELATIVE), f"{name} of {start_values}"
        # The time series at the 1 s output interval: every tenth 0.1 s sample.
        mine = [s for s in series if s["case_id"] == row["case_id"]]
        assert [s["time"] for s in mine] == pytest.approx(alone["time"][::10], abs=1e-9)
        for name in ("depth", "pitch", "power", "cable_tension_top"):
            assert [s[name] for s in mine] == pytest.approx(alone[name][::10], rel=RELATIVE), name
    for plot in ("final_depth.png", "power_curve.png"):
        assert (out / plot).stat().st_size > 0


def test_rerun_skips_finished_cases(swept, fmu_path):
    out, _ = swept
    cases = sorted((out / "cases").iterdir())
    before = {path: path.stat().st_mtime_ns for path in cases}
    stdout = sweep(fmu_path, out, *TWO_WORKERS)
    assert "ran 0 cases" in stdout and "skipped 4 finished" in stdout
    assert {path: path.stat().st_mtime_ns for path in sorted((out / "cases").iterdir())} == before
    assert len(pq.read_table(out / "results.parquet")) == 4


def test_failed_case_is_recorded_and_the_sweep_goes_on(fmu_path, tmp_path):
    # cable_segments' range is [4, 200]: the FMU refuses 2 in fmi2SetInteger with fmi2Error.
    stdout = sweep(fmu_path, tmp_path, "--workers", "1", "--speeds", "1.6", "--set", "cable_segments=2,20")
    assert "ran 2 cases (1 failed)" in stdout
    rows = {r["cable_segments"]: r for r in pq.read_table(tmp_path / "results.parquet").to_pylist()}
    assert rows[2]["status"] == "fmi2Error"
    assert "cable_segments" in rows[2]["message"] and "outside [4, 200]" in rows[2]["message"]
    assert rows[2]["final_depth"] is None
    # The same worker goes on with a new instance and the next case runs normally.
    assert rows[20]["status"] == "ok" and rows[20]["final_depth"] > 0
