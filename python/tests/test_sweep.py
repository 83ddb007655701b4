"""python/sweep.py: a 2-worker LocalCluster sweep gives what each case gives alone through FMPy's
simulate_fmu (end values and the statistics over the window), records a warning and a failing case
and goes on, a rerun skips the finished cases unless another build of the FMU is given, and Ctrl-C
keeps the finished cases for a rerun to resume from."""

import hashlib
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import zipfile

import numpy as np
import pyarrow.parquet as pq
import pytest
from fmpy import simulate_fmu

from conftest import ROOT

sys.path.insert(0, str(ROOT / "python"))
import sweep  # noqa: E402

# Short cases keep the module at seconds; 30 s is 300 doSteps, enough to leave the start.
DURATION = 30.0
# Without --stats-from the statistics' window is the second half of the run.
STATS_FROM = DURATION / 2
# 1.2 m/s has no static equilibrium: the FMU warns in fmi2ExitInitializationMode and starts at
# initial_depth; 1.6 m/s starts at its equilibrium without a word.
SPEEDS, SEEDS, WARNS_AT = (1.2, 1.6), (1, 2), 1.2
FILL, INTENSITY = 0.5, 0.1
# The sweep and simulate_fmu make the same FMI calls in the same order, so only the summary's
# arithmetic may differ (numpy against numpy, here), far inside this.
RELATIVE = 1e-9
# The command line of the 2-worker sweep, run twice.
TWO_WORKERS = [
    *("--workers", "2", "--speeds", ",".join(map(str, SPEEDS)), "--fills", f"{FILL}:{FILL}"),
    *("--seeds", ",".join(map(str, SEEDS)), "--ti", str(INTENSITY)),
]
RECORDED = ["depth", "pitch", "power", "cable_tension_top"]
# The statistics' columns: every (mean, std, min, max) of these.
QUANTITIES = {"depth": "m", "pitch_deg": "deg", "power": "W", "tension": "N"}
BINARY = "binaries/linux64/DualRotorOCT.so"


def command(fmu_path, out, *args):
    return [sys.executable, str(ROOT / "python/sweep.py"), "--fmu", str(fmu_path), "--out", str(out)] + [
        "--duration",
        str(DURATION),
        *args,
    ]


def sweep_run(fmu_path, out, *args):
    """Runs python/sweep.py as `cargo xtask sweep` does; returns its standard output. A later
    --duration in args replaces DURATION."""
    done = subprocess.run(
        command(fmu_path, out, *args),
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
    stdout = sweep_run(fmu_path, out, *TWO_WORKERS)
    return out, stdout


@pytest.fixture(scope="module")
def alone(unzipdir):
    """simulate_fmu's run of each case, (speed, seed) -> its outputs at every 0.1 s step."""
    runs = {}
    for speed in SPEEDS:
        for seed in SEEDS:
            runs[speed, seed] = simulate_fmu(
                str(unzipdir),
                stop_time=DURATION,
                output_interval=0.1,
                start_values={
                    "flow_speed": speed,
                    "fill_fore": FILL,
                    "fill_aft": FILL,
                    "turbulence_seed": seed,
                    "turbulence_intensity": INTENSITY,
                },
                output=[*RECORDED, "hub_flow_speed_1", "hub_flow_speed_2"],
            )
    return runs


def test_sweep_matches_each_case_alone(swept, alone):
    out, stdout = swept
    assert "ran 4 cases (0 failed, 2 with warnings)" in stdout and "on 2 workers" in stdout
    # Every worker extracted and instantiated once, then reset between its cases.
    assert "FMU extractions per worker: [1, 1]" in stdout
    rows = pq.read_table(out / "results.parquet").to_pylist()
    series = pq.read_table(out / "timeseries.parquet").to_pylist()
    assert sorted((r["flow_speed"], r["seed"]) for r in rows) == [(s, n) for s in SPEEDS for n in SEEDS]
    for row in rows:
        run = alone[row["flow_speed"], row["seed"]]
        expected = {"final_depth": run["depth"][-1], "final_pitch_deg": np.degrees(run["pitch"][-1])}
        for name, value in expected.items():
            assert row[name] == pytest.approx(value, rel=RELATIVE), f"{name} of {row}"
        # The time series at the 1 s output interval: every tenth 0.1 s sample, pitch in radians.
        mine = [s for s in series if s["case_id"] == row["case_id"]]
        assert [s["time"] for s in mine] == pytest.approx(run["time"][::10], abs=1e-9)
        for name in RECORDED:
            assert [s[name] for s in mine] == pytest.approx(run[name][::10], rel=RELATIVE), name
    for plot in ("final_depth.png", "power_curve.png"):
        assert (out / plot).stat().st_size > 0


def test_statistics_over_the_window(swept, alone):
    out, _ = swept
    table = pq.read_table(out / "results.parquet")
    units = {f.name: f.metadata[b"unit"].decode() for f in table.schema if f.metadata and b"unit" in f.metadata}
    columns = {f"{stat}_{name}": unit for name, unit in QUANTITIES.items() for stat in ("mean", "std", "min", "max")}
    columns |= {"mean_hub_flow_speed": "m/s", "stats_from": "s", "final_depth": "m", "final_pitch_deg": "deg"}
    assert {name: units.get(name) for name in columns} == columns
    for row in table.to_pylist():
        assert row["stats_from"] == STATS_FROM
        for name in QUANTITIES:
            low, mean, high = row[f"min_{name}"], row[f"mean_{name}"], row[f"max_{name}"]
            assert row[f"std_{name}"] >= 0 and low <= mean <= high, f"{name} of {row}"
        # The window: every 0.1 s step from stats_from to the end, both included.
        run = alone[row["flow_speed"], row["seed"]]
        window = run[run["time"] >= STATS_FROM - 1e-9]
        assert len(window) == round((DURATION - STATS_FROM) / 0.1) + 1
        values = {
            "depth": window["depth"],
            "pitch_deg": np.degrees(window["pitch"]),
            "power": window["power"],
            "tension": window["cable_tension_top"],
        }
        for name, series in values.items():
            expected = {"mean": series.mean(), "std": series.std(), "min": series.min(), "max": series.max()}
            for stat, value in expected.items():
                assert row[f"{stat}_{name}"] == pytest.approx(value, rel=RELATIVE, abs=1e-12), f"{stat}_{name}"
        hub = (window["hub_flow_speed_1"] + window["hub_flow_speed_2"]) / 2
        assert row["mean_hub_flow_speed"] == pytest.approx(hub.mean(), rel=RELATIVE)
        # What the rotors met: the mean speed give or take the turbulence and the body's motion.
        assert row["mean_hub_flow_speed"] == pytest.approx(row["flow_speed"], rel=0.15)


def test_warning_is_recorded(swept):
    out, _ = swept
    for row in pq.read_table(out / "results.parquet").to_pylist():
        if row["flow_speed"] == WARNS_AT:
            assert row["status"] == "warning", row
            assert "fmi2ExitInitializationMode" in row["message"] and "equilibrium" in row["message"]
            # The run went on from initial_depth: its results stand.
            assert row["final_depth"] > 0 and row["mean_power"] > 0
        else:
            assert row["status"] == "ok" and row["message"] == "", row


def test_rerun_skips_finished_cases(swept, fmu_path):
    out, _ = swept
    cases = sorted((out / "cases").iterdir())
    before = {path: path.stat().st_mtime_ns for path in cases}
    stdout = sweep_run(fmu_path, out, *TWO_WORKERS)
    assert "ran 0 cases" in stdout and "skipped 4 finished" in stdout
    assert {path: path.stat().st_mtime_ns for path in sorted((out / "cases").iterdir())} == before
    assert len(pq.read_table(out / "results.parquet")) == 4


def rebuilt(fmu_path, path, binary=lambda data: data, guid=lambda text: text):
    """A copy of the FMU at path with its binary and model description passed through the given
    functions (stored uncompressed, which is quicker)."""
    with zipfile.ZipFile(fmu_path) as source, zipfile.ZipFile(path, "w") as target:
        for info in source.infolist():
            data = source.read(info)
            info.compress_type = zipfile.ZIP_STORED
            if info.filename == BINARY:
                data = binary(data)
            elif info.filename == "modelDescription.xml":
                data = guid(data.decode()).encode()
            target.writestr(info, data)
    return path


def test_another_build_of_the_fmu_reruns_the_cases(swept, fmu_path, tmp_path):
    out, _ = swept
    shutil.copytree(out / "cases", tmp_path / "cases")
    original = {(r["flow_speed"], r["seed"]): r for r in pq.read_table(out / "results.parquet").to_pylist()}
    # A rebuild that changed the model's equations but not its variables: the GUID stays, the
    # binary differs (here by bytes after its end, which the loader ignores, so it runs the same).
    other = rebuilt(fmu_path, tmp_path / "DualRotorOCT.fmu", binary=lambda data: data + b"\0" * 64)
    with zipfile.ZipFile(other) as archive:
        digest = hashlib.sha256(archive.read(BINARY)).hexdigest()
    case = ["--speeds", "1.6", "--fills", f"{FILL}:{FILL}", "--seeds", "1", "--ti", str(INTENSITY)]
    stdout = sweep_run(other, tmp_path, "--workers", "1", *case)
    assert "1 cases: 0 finished before, 1 to run" in stdout and "ran 1 cases (0 failed" in stdout
    (row,) = pq.read_table(tmp_path / "results.parquet").to_pylist()
    before = original[1.6, 1]
    assert row["case_id"] != before["case_id"] and row["status"] == "ok"
    assert row["fmu_guid"] == before["fmu_guid"]
    assert row["fmu_binary_sha256"] == digest != before["fmu_binary_sha256"]
    assert row["final_depth"] == before["final_depth"] and row["mean_power"] == before["mean_power"]
    # The GUID is the other half of the key: a model description that names another one gives
    # every case another key too (checked without a run: this binary would refuse that GUID).
    renamed = rebuilt(fmu_path, tmp_path / "renamed.fmu", guid=lambda text: re.sub(r'guid="\{[^}]*', 'guid="{0', text))
    identities = [sweep.fmu_identity(path, sweep.read_model_description(str(path))) for path in (fmu_path, renamed)]
    assert identities[0]["fmu_guid"] != identities[1]["fmu_guid"]
    assert identities[0]["fmu_binary_sha256"] == identities[1]["fmu_binary_sha256"]
    values = {"flow_speed": 1.6}
    assert sweep.case_id(values, identities[0]) != sweep.case_id(values, identities[1])


def test_failed_case_is_recorded_and_the_sweep_goes_on(fmu_path, tmp_path):
    # cable_segments' range is [4, 200]: the FMU refuses 2 in fmi2SetInteger with fmi2Error.
    stdout = sweep_run(fmu_path, tmp_path, "--workers", "1", "--speeds", "1.6", "--set", "cable_segments=2,20")
    assert "ran 2 cases (1 failed, 0 with warnings)" in stdout
    rows = {r["cable_segments"]: r for r in pq.read_table(tmp_path / "results.parquet").to_pylist()}
    assert rows[2]["status"] == "fmi2Error"
    assert "cable_segments" in rows[2]["message"] and "outside [4, 200]" in rows[2]["message"]
    assert rows[2]["final_depth"] is None and rows[2]["mean_power"] is None
    # The same worker goes on with a new instance and the next case runs normally.
    assert rows[20]["status"] == "ok" and rows[20]["final_depth"] > 0


def test_ctrl_c_keeps_the_finished_cases_and_a_rerun_resumes(fmu_path, tmp_path):
    # Three cases on one worker, each long enough (600 s, about half a second) that the other two
    # are still to come when the first is saved and the Ctrl-C arrives.
    args = ["--workers", "1", "--speeds", "1.5,1.6,1.7", "--duration", "600"]
    # As a terminal's Ctrl-C: SIGINT to the whole process group, the Dask workers included.
    process = subprocess.Popen(
        command(fmu_path, tmp_path, *args),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=os.environ | {"MPLBACKEND": "Agg"},
        start_new_session=True,
        # A shell's background job inherits SIGINT ignored, and Python then keeps ignoring it:
        # give the sweep the disposition of a terminal's foreground job.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        deadline = time.monotonic() + 60
        while not list(tmp_path.glob("cases/*.json")):
            assert process.poll() is None and time.monotonic() < deadline, "no case was saved"
            time.sleep(0.01)
        os.killpg(process.pid, signal.SIGINT)
        _, stderr = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    assert process.returncode == sweep.INTERRUPTED, stderr
    saved = len(list(tmp_path.glob("cases/*.json")))
    assert 1 <= saved < 3
    assert sweep.interrupted_message(saved, 3, tmp_path / "cases") in stderr
    # Neither this process nor a worker printed a traceback.
    assert "Traceback" not in stderr and "KeyboardInterrupt" not in stderr, stderr
    stdout = sweep_run(fmu_path, tmp_path, *args)
    assert f"3 cases: {saved} finished before, {3 - saved} to run" in stdout
    assert f"ran {3 - saved} cases (0 failed" in stdout
    assert len(pq.read_table(tmp_path / "results.parquet")) == 3


def test_help_shows_the_defaults(fmu_path, model_description, capsys):
    with pytest.raises(SystemExit):
        sweep.parse_args(["--fmu", str(fmu_path), "--help"])
    text = " ".join(capsys.readouterr().out.split())
    # The whole first paragraph of the docstring, not a line of it.
    assert " ".join(sweep.__doc__.split("\n\n")[0].split()) in text
    starts = {v.name: v.start for v in model_description.modelVariables}
    assert f"(default: the FMU's start value, {starts['turbulence_intensity']})" in text
    assert f"(default: the FMU's start value, {starts['flow_speed']})" in text
    assert "(default: 1200.0)" in text and "(default: half the duration)" in text
    args = sweep.parse_args(["--fmu", str(fmu_path), "--duration", "300"])
    assert float(args.ti) == float(starts["turbulence_intensity"]) == 0 and args.stats_from == 150.0
