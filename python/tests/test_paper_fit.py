"""designs/paper_fit.toml meets the seed paper's Table 3 targets through FMPy, is a complete design
with its fitted constants labelled, and ships in the FMU; and the calibration machinery of
python/calibrate.py: its residuals, its design variants, and a one-constant fit that must find the
seed design's trim volume from a wrong start.
"""

import concurrent.futures
import hashlib
import math
import multiprocessing
import pathlib
import re
import subprocess
import sys
import tomllib
import zipfile

import pytest

from conftest import ROOT, initialize

sys.path.insert(0, str(ROOT / "python"))
import calibrate  # noqa: E402
import paper  # noqa: E402

PAPER_FIT = ROOT / "designs" / "paper_fit.toml"
SEED = ROOT / "designs" / "seed.toml"
CONFIG = ROOT / "designs" / "paper_fit.calibration.toml"
STEP = 0.1  # s: the FMU's default experiment step, paper.py's communication step
G = 9.80665  # m/s2: the model's gravity (src/physics/constants.rs)

# Table 3's targets of the paper fit, written here rather than read from the calibration's configuration so
# that loosening the configuration cannot loosen the test: case -> [(output, lower, upper)] at
# 1200 s, in the FMU's units (depth m, pitch rad, power W).
TARGETS = {
    "table3_fill_0_0": [("depth", 13.5, 18.7)],
    "table3_fill_100_100": [("depth", 136.0, 168.0)],
    "table3_fill_0_100": [("pitch", math.radians(15.0), math.inf)],
    "table3_fill_50_50": [("depth", 70.0, 80.0), ("power_1", 314e3 * 0.9, 314e3 * 1.1)],
}


def flatten(table, prefix=""):
    out = {}
    for key, value in table.items():
        if isinstance(value, dict):
            out |= flatten(value, f"{prefix}{key}.")
        else:
            out[f"{prefix}{key}"] = value
    return out


@pytest.fixture(scope="module")
def fmu_digest(fmu_path):
    return hashlib.sha256(fmu_path.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def table3_runs(fmu_path, fmu_digest):
    """The four cases of 1200 s with design_file = designs/paper_fit.toml, two at a time."""
    spawn = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=2, mp_context=spawn) as pool:
        futures = {
            case: pool.submit(
                calibrate.run_case, fmu_path, fmu_digest, STEP, case, str(PAPER_FIT),
                sorted({o for o, _, _ in targets}), paper.STOP_TIME,
            )
            for case, targets in TARGETS.items()
        }
        return {case: future.result() for case, future in futures.items()}


@pytest.mark.parametrize("case", TARGETS)
def test_paper_fit_meets_the_table3_targets(table3_runs, case):
    samples, logged, error, _ = table3_runs[case]
    assert error is None, f"{case}: {error}; the FMU said {logged}"
    assert samples["time"][-1] == paper.STOP_TIME
    for output, lower, upper in TARGETS[case]:
        value = samples[output][-1]
        assert lower <= value <= upper, f"{case}: {output} {value:g} at 1200 s outside [{lower:g}, {upper:g}]"


def test_paper_fit_is_a_complete_design_with_its_fitted_constants_labelled():
    seed = flatten(tomllib.loads(SEED.read_text(encoding="utf-8")))
    fit = flatten(tomllib.loads(PAPER_FIT.read_text(encoding="utf-8")))
    config = tomllib.loads(CONFIG.read_text(encoding="utf-8"))
    assert fit.keys() == seed.keys()
    # Tables relative to the file, so that it works in the repository and in the FMU's resources.
    for key in ("wing.polar", "rotor.blade", "rotor.polars"):
        assert fit[key] == seed[key] and fit[key].startswith("../data/"), key
        assert (PAPER_FIT.parent / fit[key]).is_file(), key
    fitted = {c["key"]: c for c in config["constant"]}
    changed = {k for k in seed if fit[k] != seed[k]} - {"name", "description"}
    assert changed == set(fitted), "exactly the calibration's constants differ from the seed design"
    assert fit["name"] == "paper_fit"
    lines = PAPER_FIT.read_text(encoding="utf-8").splitlines()
    assert any(not c["physical"] for c in fitted.values()), "the end-plate factor leaves physical ground"
    for key, constant in fitted.items():
        section, name = key.split(".")
        start = lines.index(f"[{section}]")
        i = next(j for j in range(start, len(lines)) if re.match(rf"{name}\s*=", lines[j]))
        # The comment lines right above the key, from the last that starts with FITTED.
        comment = []
        while lines[i - 1 - len(comment)].startswith("#"):
            comment.insert(0, lines[i - 1 - len(comment)])
        starts = [j for j, line in enumerate(comment) if line.startswith("# FITTED")]
        assert starts, f"{key}: no FITTED comment above it"
        text = " ".join(line.removeprefix("#").strip() for line in comment[starts[-1]:])
        label = "FITTED (physical)" if constant["physical"] else "FITTED (LEAVES PHYSICAL GROUND)"
        assert text.startswith(label), f"{key}: {text!r}"
        assert "# FITTED" in lines[i], f"{key}: its line says it was fitted"
        assert " ".join(constant["note"].split())[:60] in text, f"{key}: the note says why"


def test_the_fmu_ships_paper_fit_and_it_loads_from_there(fmu_path, unzipdir, new_slave, vr):
    with zipfile.ZipFile(fmu_path) as archive:
        shipped = archive.read("resources/designs/paper_fit.toml")
    assert shipped == PAPER_FIT.read_bytes(), "the FMU is older than designs/paper_fit.toml: cargo xtask fmu"
    values = {}
    for name, path in (("repository", PAPER_FIT), ("resources", pathlib.Path(unzipdir) / "resources/designs/paper_fit.toml")):
        slave = new_slave(name)
        slave.setupExperiment(startTime=0.0)
        slave.setString([vr["design_file"]], [str(path)])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        values[name] = slave.getReal([vr["net_buoyancy"], vr["depth"]])
    assert values["resources"] == values["repository"]


# ------------------------------------------------------------------------------------------------
# The machinery
# ------------------------------------------------------------------------------------------------
def target(**fields):
    lower, upper, scale = calibrate.interval("test", fields, 1.0)
    return dict(lower=lower, upper=upper, scale=scale, weight=fields.get("weight", 1.0))


def test_an_interval_target_is_zero_inside_and_the_scaled_distance_outside():
    t = target(min=13.5, max=18.7)
    assert t["scale"] == pytest.approx(2.6)
    assert calibrate.residual(t, 13.5) == calibrate.residual(t, 16.0) == calibrate.residual(t, 18.7) == 0.0
    assert calibrate.residual(t, 3.7) == pytest.approx((3.7 - 13.5) / 2.6)
    assert calibrate.residual(t, 20.0) == pytest.approx((20.0 - 18.7) / 2.6)
    # The margin narrows the interval by margin·scale at each end.
    assert calibrate.residual(t, 13.5, margin=0.25) == pytest.approx(-0.25)
    assert calibrate.residual(t, 16.0, margin=0.25) == 0.0
    one_sided = target(min=15.0, scale=5.0, weight=2.0)
    assert calibrate.residual(one_sided, 90.0) == 0.0
    assert calibrate.residual(one_sided, 12.5) == pytest.approx(2.0 * -0.5)
    relative = target(value=314.0, relative_tolerance=0.1)
    assert (relative["lower"], relative["upper"]) == pytest.approx((282.6, 345.4))
    assert calibrate.residual(relative, 360.0) == pytest.approx((360.0 - 345.4) / 31.4)
    with pytest.raises(SystemExit, match="needs a scale"):
        target(min=15.0)
    with pytest.raises(SystemExit, match="exactly one of tolerance"):
        target(value=1.0, min=0.0, tolerance=1.0)


def test_a_variant_changes_only_the_fitted_values_and_the_fmu_reads_it(tmp_path, new_slave, vr):
    design = calibrate.Design(SEED)
    assert design.value("tank.trim_volume") == (19.6, "m3")
    text = design.render({"tank.trim_volume": (25.0, "m3"), "wing.end_plate_factor": (2.5, "")}, tables_from=None)
    seed, variant = flatten(design.data), flatten(tomllib.loads(text))
    tables = {"wing.polar", "rotor.blade", "rotor.polars"}
    assert {k for k in seed if variant[k] != seed[k]} == {"tank.trim_volume", "wing.end_plate_factor"} | tables
    assert variant["tank.trim_volume"] == "25.0 m3" and variant["wing.end_plate_factor"] == 2.5
    for key in tables:
        assert pathlib.Path(variant[key]).is_absolute() and pathlib.Path(variant[key]).is_file()
    # Elsewhere than the design's directory: the tables are found by their absolute names.
    path = tmp_path / "variant.toml"
    path.write_text(text, encoding="utf-8")
    buoyancy = {}
    for name, file in (("seed", ""), ("variant", str(path))):
        slave = new_slave(name)
        slave.setupExperiment(startTime=0.0)
        slave.setString([vr["design_file"]], [file])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        buoyancy[name] = slave.getReal([vr["net_buoyancy"]])[0]
    assert buoyancy["variant"] - buoyancy["seed"] == pytest.approx(1030.0 * G * 5.4, rel=1e-9)
    with pytest.raises(SystemExit, match="no key tank.nonsense"):
        design.value("tank.nonsense")


def test_a_one_constant_fit_finds_the_seed_trim_volume_from_a_wrong_start(fmu_path, tmp_path):
    """The seed design's baseline stands at 75.15 m with its 19.6 m3 of trim volume (its static
    start, so 10 s of the case suffice): fitted from 10 m3 to a depth of 75.15 ± 0.05 m, the trim
    volume must come back to 19.6 m3 within what that depth band allows (about 6 m per m3)."""
    config = tmp_path / "trim.calibration.toml"
    config.write_text(
        f"""
design = {str(SEED)!r}
output = "trim.toml"
name = "trim"
description = "one-constant test fit"

[fit]
max_evaluations = 15

[[constant]]
key = "tank.trim_volume"
start = 10.0
lower = 0.0
upper = 40.0
physical = true
note = "test"

[[target]]
case = "table3_fill_50_50"
output = "depth"
at = 10
value = 75.15
tolerance = 0.05
""",
        encoding="utf-8",
    )
    done = subprocess.run(
        [sys.executable, str(ROOT / "python/calibrate.py"), "--fmu", str(fmu_path), "--config", str(config),
         "--report", str(tmp_path / "report"), "--workers", "1"],
        capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    fitted = tomllib.loads((tmp_path / "trim.toml").read_text(encoding="utf-8"))
    volume, unit = calibrate.quantity(fitted["tank"]["trim_volume"])
    assert unit == "m3"
    assert volume == pytest.approx(19.6, abs=0.03), done.stdout
    # The output names its tables relative to itself, wherever it is written.
    assert not pathlib.Path(fitted["wing"]["polar"]).is_absolute()
    assert (tmp_path / fitted["wing"]["polar"]).resolve() == (ROOT / "data/wing_polar.csv").resolve()
    report = (tmp_path / "report/report.md").read_text(encoding="utf-8")
    assert "| yes |" in report and "**no**" not in report.split("## Targets")[1].split("## Designs")[0]
