"""The turbine as data (issue 18, "Tests that can fail"): the design file, the design parameters
and the precedence rule between them, through the packaged FMU.

1. The built-in design, designs/seed.toml and the FMU's own resources/designs/seed.toml give the
   reference results of tests/reference/ (compared as test_reference.py compares), and the FMU
   ships the repository's seed file and tables byte for byte.
2. trim_volume + 1 m3 raises net_buoyancy by rho*g*1 m3 at the same state.
3. generator_efficiency scales the electrical power and nothing else.
4. Every kind of error in a design file is fmi2Error at fmi2ExitInitializationMode with the file
   and the key in the message; a file:// URI works; a refused fmi2SetString changes nothing.
5. The precedence rule through FMPy, through libcosim and through an importer that writes every
   start value first.
6. Parts that no longer fit together are refused at fmi2ExitInitializationMode, the message
   naming what does not fit (both keys for the wing; for the tank, its volume and the bore).

Variants are the seed file's text with its table paths made absolute (so that they can live in
tmp_path) and one edit each; every edit checks that its anchor text is in the seed file, so a
reworded seed file fails here instead of silently testing the seed.
"""

import re
import sys

import pytest
from fmpy import simulate_fmu
from fmpy.fmi2 import FMU2Slave, fmi2Error
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from conftest import LOG, ROOT, _capture, advance, expect_error, make_callbacks

sys.path.insert(0, str(ROOT / "python"))
import scenarios  # noqa: E402
from test_reference import moved_outputs, unit_of  # noqa: E402

SEED_FILE = ROOT / "designs" / "seed.toml"
DATA_DIR = ROOT / "data"
SEED_TEXT = SEED_FILE.read_text()
G = 9.80665
STEP = 0.1


# --- helpers ---------------------------------------------------------------------------------


def swap(text, old, new):
    """`text` with its one occurrence of `old` replaced by `new`."""
    assert text.count(old) == 1, f"{old!r} occurs {text.count(old)} times in the seed file"
    return text.replace(old, new)


def absolute_tables(text=SEED_TEXT):
    """The seed file's text with its tables named by absolute path."""
    return text.replace('"../data/', f'"{DATA_DIR}/')


def write_variant(directory, *edits, name="variant.toml"):
    """A design file in `directory`: the seed's text, tables absolute, with (old, new) `edits`."""
    text = absolute_tables()
    for old, new in edits:
        text = swap(text, old, new)
    path = directory / name
    path.write_text(text)
    return path


def start(slave, vr, design_file=None, reals=None, booleans=None):
    """setupExperiment, the given parameters, enter and exit initialization mode."""
    slave.setupExperiment(startTime=0.0)
    if design_file is not None:
        slave.setString([vr["design_file"]], [str(design_file)])
    for name, value in (reals or {}).items():
        slave.setReal([vr[name]], [value])
    for name, value in (booleans or {}).items():
        slave.setBoolean([vr[name]], [value])
    slave.enterInitializationMode()
    slave.exitInitializationMode()


def initial_outputs(new_slave, vr, outputs, name, **kwargs):
    """Every Real output of a fresh instance right after fmi2ExitInitializationMode."""
    slave = new_slave(name)
    start(slave, vr, **kwargs)
    return dict(zip(outputs, slave.getReal([vr[n] for n in outputs])))


DESIGN_LINE = re.compile(r"(\w+) = ([^,;]+?) \((file|parameter|built-in)\)")


def design_report(records):
    """(the message, {design parameter: (value as logged, origin)}) of the one design message
    among `records`."""
    messages = [
        r.message
        for r in records
        if r.status == 0 and r.category == "logEvents" and "fmi2ExitInitializationMode: design " in r.message
    ]
    assert len(messages) == 1, f"expected one design message, got {messages}"
    return messages[0], {m[0]: (m[1], m[2]) for m in DESIGN_LINE.findall(messages[0])}


def error_messages(records, instance):
    return [r.message for r in records if r.instance == instance and r.status == fmi2Error]


def close(a, b, relative):
    return abs(a - b) <= relative * max(1.0, abs(a), abs(b))


def assert_same(expected, actual, relative, what):
    """Every output of `expected` (name -> value) equals `actual`'s to `relative`."""
    off = {n: (expected[n], actual[n]) for n in expected if not close(expected[n], actual[n], relative)}
    assert not off, f"{what}: {len(off)} outputs differ: {dict(list(off.items())[:8])}"


# --- 1. the seed design three ways gives the reference results --------------------------------


@pytest.fixture
def scenarios_with_strings(monkeypatch):
    """scenarios.run, whose instances log into conftest's LOG; the master loop stays
    scenarios.py's, which sets design_file as a scenario's String start value."""
    # (FMPy picks the FMI version's functions by the class name's prefix: it must start "FMU2".)
    class FMU2LoggedSlave(FMU2Slave):
        def instantiate(self, visible=False, callbacks=None, loggingOn=False):
            # logEvents, where the design is reported, follows loggingOn.
            super().instantiate(visible=visible, callbacks=make_callbacks(), loggingOn=True)

    monkeypatch.setattr(scenarios, "FMU2Slave", FMU2LoggedSlave)
    return scenarios


@pytest.mark.parametrize("scenario", list(scenarios.load()))
@pytest.mark.parametrize("source", ["empty", "repository", "fmu_resources"])
def test_the_seed_design_gives_the_reference_results(
    fmu_path, model_description, unzipdir, scenarios_with_strings, source, scenario
):
    design_file = {
        "empty": "",
        "repository": str(SEED_FILE),
        # The copy a user starts a variant from; its tables are read from resources/data/.
        "fmu_resources": str(unzipdir / "resources" / "designs" / "seed.toml"),
    }[source]
    table = dict(scenarios.load()[scenario])
    table["start"] = dict(table.get("start", {}), design_file=design_file)
    names, reference = scenarios.read_csv(scenarios.csv_path(scenario))
    before = len(LOG)
    fresh_names, fresh = scenarios_with_strings.run(fmu_path, table, instance_name="seed_" + source)
    # The file was read, and every design parameter taken from it: a design_file ignored would
    # give the reference results too, so the log must say the file was the design.
    message, origins = design_report([r for r in LOG[before:] if r.instance == "seed_" + source])
    if design_file:
        assert f'design "seed" from design file "{design_file}"' in message, message
        assert len(origins) == 15 and {o for _, o in origins.values()} == {"file"}, message
    else:
        assert 'design "seed" from the built-in design' in message, message
    assert fresh_names == names
    assert len(fresh) == len(reference)
    moved = moved_outputs(names, reference, fresh, unit_of(model_description))
    assert not moved, f"{scenario} with design_file {design_file!r}: moved " + ", ".join(
        f"{n} ({d:.3e} at t = {t:g} s)" for n, d, t in moved
    )


def test_the_fmu_ships_the_repository_seed_design_and_tables(unzipdir):
    resources = unzipdir / "resources"
    assert (resources / "designs" / "seed.toml").read_bytes() == SEED_FILE.read_bytes()
    shipped = sorted(p.name for p in (resources / "data").iterdir())
    assert shipped == sorted(p.name for p in DATA_DIR.iterdir()), "resources/data/ is not data/"
    for name in shipped:
        assert (resources / "data" / name).read_bytes() == (DATA_DIR / name).read_bytes(), name


# --- 2. trim_volume: rho*g per cubic metre -----------------------------------------------------


@pytest.mark.parametrize("density", [None, 1000.0])
def test_trim_volume_raises_net_buoyancy_by_rho_g(new_slave, vr, outputs, density):
    # start_at_equilibrium false: both runs start at initial_depth (75 m), level, with the cable
    # in its static shape, so the state is the same and only the buoyancy differs (from the
    # equilibrium the extra buoyancy would move the body). A second density catches a trim
    # buoyancy computed with a hard-coded 1030 kg/m3; 1e-6 catches a wrong g or volume.
    rho = 1030.0 if density is None else density
    reals = {} if density is None else {"water_density": density}
    still = {"start_at_equilibrium": False}
    base = initial_outputs(new_slave, vr, outputs, "trim", reals=reals, booleans=still)
    more = initial_outputs(new_slave, vr, outputs, "trim_plus", reals=dict(reals, trim_volume=20.6), booleans=still)
    for name in ("depth", "x", "y", "pitch", "roll", "yaw", "velocity_x", "depth_rate"):
        assert more[name] == base[name], f"{name}: the two runs do not start in the same state"
    rise = more["net_buoyancy"] - base["net_buoyancy"]
    assert abs(rise / (rho * G * 1.0) - 1.0) <= 1e-6, (rise, rho * G)


# --- 3. generator_efficiency scales the electrical power only ----------------------------------


def test_generator_efficiency_scales_power_at_the_same_rotor_speed(new_slave, vr, outputs):
    # power = eta * tau * omega and eta feeds back into nothing: every other output stays the
    # same to the bit at every step of 10 s, and the powers halve with eta 0.98 -> 0.49. Catches
    # an efficiency that reaches the torque law or the rotor's dynamics (the rotor speed would
    # move), one applied twice or not at all, and a power_1 that is not eta * tau * omega.
    runs = {}
    for eta in (0.98, 0.49):
        slave = new_slave(f"eta_{eta}")
        start(slave, vr, reals={"generator_efficiency": eta})
        rows = [slave.getReal([vr[n] for n in outputs])]
        rows += advance(slave, 0.0, 10.0, STEP, [vr[n] for n in outputs])
        runs[eta] = [dict(zip(outputs, row)) for row in rows]
    powers = {"power", "power_1", "power_2"}
    for k, (full, half) in enumerate(zip(runs[0.98], runs[0.49])):
        t = k * STEP
        changed = [n for n in outputs if n not in powers and half[n] != full[n]]
        assert not changed, f"t = {t:g} s: the efficiency moved {changed}"
        assert full["power_1"] > 1e5, full["power_1"]
        for n in powers:
            assert abs(half[n] / full[n] - 0.5) <= 1e-12, (t, n, half[n], full[n])
        for run, eta in ((full, 0.98), (half, 0.49)):
            shaft = run["generator_torque_actual_1"] * run["rotor_speed_1"]
            assert abs(run["power_1"] - eta * shaft) <= 1e-12 * abs(run["power_1"]), (t, eta)


# --- 4. a design file's errors, a file URI, a refused fmi2SetString ----------------------------


def _line_of(text, what):
    return text.splitlines().index(what) + 1


def _missing_chord(text):
    out, n = re.subn(r'(?m)^chord = "5 m"\n', "", text)
    assert n == 1
    return out


# (case, edit of the seed text, what the message says after "design file <path>: ")
ERRORS = [
    ("unknown_key", lambda t: swap(t, 'span = "15 m"', 'span = "15 m"\nspna = "15 m"'), "wing.spna: unknown key"),
    ("unknown_section", lambda t: t + "\n[pump]\nrate = 1\n", "pump: unknown key"),
    ("missing_key", _missing_chord, "wing.chord: missing"),
    ("wrong_unit", lambda t: swap(t, 'volume = "40 m3"', 'volume = "40 m"'), 'tank.volume: unit "m" is not "m3"'),
    ("no_unit", lambda t: swap(t, 'span = "15 m"', "span = 15"), 'wing.span: 15 has no unit: write "15 m"'),
    (
        "unit_on_a_number",
        lambda t: swap(t, "efficiency = 0.98", 'efficiency = "0.98 W"'),
        'generator.efficiency: "0.98 W": this quantity is dimensionless',
    ),
    (
        "wrong_shape",
        lambda t: swap(t, '["2.72 m", "0 m", "2 m"]', '["2.72 m", "2 m"]'),
        "body.cable_attachment: expected three values, got 2",
    ),
    (
        "negative_mass",
        lambda t: swap(t, 'mass = "218680 kg"', 'mass = "-218680 kg"'),
        "body.mass: -218680 is not physical: it must be positive",
    ),
    (
        "not_finite",
        lambda t: swap(t, 'mass = "218680 kg"', 'mass = "nan kg"'),
        'body.mass: "nan" is not a finite number',
    ),
    (
        "efficiency_above_one",
        lambda t: swap(t, "efficiency = 0.98", "efficiency = 1.2"),
        "generator.efficiency: 1.2 is not physical: it must be in (0, 1]",
    ),
    ("wrong_format", lambda t: swap(t, "format = 1", "format = 2"), "format: 2 is not a format this build reads (1)"),
]


@pytest.mark.parametrize("case,edit,expected", ERRORS, ids=[e[0] for e in ERRORS])
def test_a_design_file_error_names_the_key(new_slave, vr, log_categories, tmp_path, case, edit, expected):
    path = tmp_path / "variant.toml"
    path.write_text(edit(absolute_tables()))
    _assert_refused(new_slave, vr, log_categories, path, f"design file {path}: {expected}")


def _assert_refused(new_slave, vr, log_categories, design_file, expected, reals=None):
    """design_file (and `reals`) are accepted by the setters and refused, with `expected` in the
    message, by fmi2ExitInitializationMode."""
    slave = new_slave("bad_design")
    slave.setupExperiment(startTime=0.0)
    slave.setString([vr["design_file"]], [str(design_file)])
    for name, value in (reals or {}).items():
        slave.setReal([vr[name]], [value])
    slave.enterInitializationMode()
    before = len(LOG)
    expect_error(slave.exitInitializationMode, "bad_design", log_categories)
    errors = error_messages(LOG[before:], "bad_design")
    assert any(expected in m for m in errors), f"expected {expected!r} in {errors}"
    return errors


def test_an_unreadable_table_names_the_key_and_the_table(new_slave, vr, log_categories, tmp_path):
    path = write_variant(tmp_path, (f'"{DATA_DIR}/wing_polar.csv"', '"no_such_polar.csv"'))
    # Named relative to the design file: the message gives where it was looked for.
    table = tmp_path / "no_such_polar.csv"
    _assert_refused(
        new_slave, vr, log_categories, path, f"design file {path}: wing.polar: {table}: No such file or directory"
    )


@pytest.mark.parametrize("key", ["wing.polar", "rotor.blade", "rotor.polars"])
def test_a_malformed_table_names_the_key(new_slave, vr, log_categories, tmp_path, key):
    file = {
        "wing.polar": "wing_polar.csv",
        "rotor.blade": "fau_20m_rotor_blade.csv",
        "rotor.polars": "fau_20m_rotor_polars.csv",
    }
    good = (DATA_DIR / file[key]).read_text().splitlines()
    if key == "wing.polar":
        bad, reason = "alpha,cl\n0,1\n", "polar line 1: expected the header"
    else:
        # The table cut after its first data rows, and a last row with a field short.
        data = [n for n, line in enumerate(good) if line and not line.startswith("#")]
        cut = data[3]
        bad = "\n".join(good[: cut + 1]) + "\n" + ",".join(good[cut + 1].split(",")[:-1]) + "\n"
        table = "blade table" if key == "rotor.blade" else "polar table"
        reason = f"{table} line {cut + 2}: expected {5 if key == 'rotor.blade' else 4} fields"
    (tmp_path / "bad.csv").write_text(bad)
    path = write_variant(tmp_path, (f'"{DATA_DIR}/{file[key]}"', '"bad.csv"'))
    _assert_refused(new_slave, vr, log_categories, path, f"design file {path}: {key}: {reason}")


def test_a_toml_syntax_error_gives_the_line(new_slave, vr, log_categories, tmp_path):
    path = write_variant(tmp_path, ("[wing]", "[wing"))
    line = _line_of(absolute_tables(), "[wing]")
    _assert_refused(new_slave, vr, log_categories, path, f"design file {path}: TOML parse error at line {line}")


def test_a_nonexistent_design_file_is_named(new_slave, vr, log_categories, tmp_path):
    path = tmp_path / "no_such_design.toml"
    _assert_refused(new_slave, vr, log_categories, path, f"design file {path}: No such file or directory")


def test_a_design_file_not_utf8_is_refused(new_slave, vr, log_categories, tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(absolute_tables().encode().replace(b"# The seed", b"# Th\xe9 seed", 1))
    _assert_refused(new_slave, vr, log_categories, path, f"design file {path}: stream did not contain valid UTF-8")


def test_a_uri_that_is_not_a_file_uri_is_refused(new_slave, vr, log_categories):
    uri = "file:///tmp/%zz"
    _assert_refused(new_slave, vr, log_categories, uri, f'design_file "{uri}" is not a file URI this FMU can read')


@pytest.mark.parametrize("form", ["file:///", "file://localhost/"])
def test_a_file_uri_names_a_design_file(new_slave, vr, outputs, tmp_path, form):
    # A directory and a file name with spaces, percent-encoded in the URI; the variant has a
    # larger trim volume, so that the URI's run differs from the built-in one and must equal
    # the plain path's.
    directory = tmp_path / "with space"
    directory.mkdir()
    path = write_variant(directory, ('trim_volume = "19.6 m3"', 'trim_volume = "20 m3"'), name="my variant.toml")
    uri = form + path.as_uri()[len("file:///") :]
    assert "%20" in uri
    before = len(LOG)
    by_uri = initial_outputs(new_slave, vr, outputs, "uri", design_file=uri)
    message, origins = design_report(LOG[before:])
    assert f'from design file "{uri}"' in message
    assert origins["trim_volume"] == ("20 m3", "file")
    by_path = initial_outputs(new_slave, vr, outputs, "path", design_file=path)
    built_in = initial_outputs(new_slave, vr, outputs, "built_in")
    assert by_uri == by_path
    assert by_uri["depth"] != built_in["depth"]


def test_a_refused_set_string_changes_nothing(new_slave, vr, output_vrs, log_categories, tmp_path):
    ref = vr["design_file"]
    other = write_variant(tmp_path, ('span = "15 m"', 'span = "17 m"'))
    # Before initialization: the same reference twice is refused, all or none (a setter that
    # wrote as it went would leave the second value).
    early = new_slave("string_twice")
    early.setupExperiment(startTime=0.0)
    expect_error(lambda: early.setString([ref, ref], [str(SEED_FILE), str(other)]), "string_twice", log_categories)
    # A String setter given a Real's reference.
    expect_error(lambda: early.setString([vr["wing_span"]], ["20"]), "string_twice", log_categories)
    # (Getters are not allowed before initialization mode.)
    early.enterInitializationMode()
    assert early.getString([ref]) == [b""]
    assert early.getReal([vr["wing_span"]]) == [15.0]
    # The refusals left the built-in design: the run is the seed's.
    before = len(LOG)
    early.exitInitializationMode()
    assert 'design "seed" from the built-in design' in design_report(LOG[before:])[0]
    # After initialization design_file (fixed) is refused, and the value and the model stay.
    slave = new_slave("late_design")
    start(slave, vr, design_file=SEED_FILE)
    outputs_before = slave.getReal(output_vrs)
    expect_error(lambda: slave.setString([ref], [str(other)]), "late_design", log_categories)
    assert slave.getString([ref]) == [str(SEED_FILE).encode()]
    assert slave.getReal(output_vrs) == outputs_before


# --- 5. the precedence rule through FMPy, libcosim and an importer writing every start ---------

STOP = 60.0
# With the 17 m span the seed's equilibrium moves from 75 m to about 32 m deep (more wing
# volume: buoyancy), so a run that did not take the span differs by tens of metres.
SPAN_FILE = 17.0
SPAN_PARAMETER = 16.0


@pytest.fixture(scope="module")
def span_variants(tmp_path_factory):
    directory = tmp_path_factory.mktemp("span")
    return {
        span: write_variant(directory, ('span = "15 m"', f'span = "{span:g} m"'), name=f"span_{span:g}.toml")
        for span in (SPAN_FILE, SPAN_PARAMETER)
    }


def every_start_value(model_description):
    """Every parameter's and input's start value, as an importer that writes them all (Simulink,
    OMSimulator; FMPy's apply_default_start_values before it was deprecated) sets them."""
    return {
        v.name: v.start
        for v in model_description.modelVariables
        if v.start is not None and v.causality in ("parameter", "input")
    }


def fmpy_run(unzipdir, outputs, start_values, **kwargs):
    """simulate_fmu for STOP s in steps of STEP; (the rows as dicts, what the FMU logged)."""
    before = len(LOG)
    result = simulate_fmu(
        str(unzipdir),
        start_values=start_values,
        stop_time=STOP,
        step_size=STEP,
        output_interval=STEP,
        output=outputs,
        logger=_capture,
        # logEvents, where the design is reported, follows loggingOn.
        debug_logging=True,
        **kwargs,
    )
    rows = [{n: float(row[n]) for n in outputs} for row in result]
    return rows, LOG[before:]


def libcosim_run(fmu_path, model_description, outputs, initial):
    """libcosim for STOP s in steps of STEP with `initial` values; the outputs at STOP."""
    log_output_level(CosimLogLevel.WARNING)
    variables = {v.name: v for v in model_description.modelVariables}
    execution = CosimExecution.from_step_size(step_size=int(round(STEP * 1e9)))
    index = execution.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(fmu_path), instance_name="design"))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    for name, value in initial.items():
        v = variables[name]
        set_initial = {
            "Real": lambda r, x: execution.real_initial_value(index, r, float(x)),
            "Integer": lambda r, x: execution.integer_initial_value(index, r, int(x)),
            "Boolean": lambda r, x: execution.boolean_initial_value(index, r, str(x).lower() == "true"),
            "String": lambda r, x: execution.string_initial_value(index, r, str(x)),
        }[v.type]
        assert set_initial(v.valueReference, value), name
    assert execution.simulate_until(target_time=int(round(STOP * 1e9)))
    values = observer.last_real_values(
        slave_index=index, variable_references=[variables[n].valueReference for n in outputs]
    )
    return dict(zip(outputs, values))


@pytest.fixture(scope="module")
def file_run(unzipdir, outputs, span_variants):
    """(a): FMPy given only design_file, the 17 m variant."""
    return fmpy_run(unzipdir, outputs, {"design_file": str(span_variants[SPAN_FILE])})


def test_a_file_value_is_taken_and_logged_as_the_files(unzipdir, outputs, file_run):
    # Catches a parameter at its start overriding the file (the span would be 15 m) and a log
    # that says "file" for a value the file did not give.
    rows, log = file_run
    message, origins = design_report(log)
    assert origins["wing_span"] == (f"{SPAN_FILE:g} m", "file"), message
    assert len(origins) == 15 and {o for _, o in origins.values()} == {"file"}, message
    seed_rows, _ = fmpy_run(unzipdir, outputs, {})
    assert abs(rows[-1]["depth"] - seed_rows[-1]["depth"]) > 10.0, (rows[-1]["depth"], seed_rows[-1]["depth"])


def test_a_parameter_away_from_its_start_overrides_the_file(unzipdir, outputs, span_variants, file_run):
    """(b): design_file (17 m) with wing_span = 16 m: the parameter wins, logged so, and the run
    is the one of a file that says 16 m (nothing derived from the span keeps the file's)."""
    rows, log = fmpy_run(
        unzipdir, outputs, {"design_file": str(span_variants[SPAN_FILE]), "wing_span": SPAN_PARAMETER}
    )
    message, origins = design_report(log)
    assert origins["wing_span"] == (f"{SPAN_PARAMETER:g} m", "parameter"), message
    assert sum(o == "file" for _, o in origins.values()) == 14, message
    as_file, _ = fmpy_run(unzipdir, outputs, {"design_file": str(span_variants[SPAN_PARAMETER])})
    for k in (0, -1):
        assert_same(as_file[k], rows[k], 1e-12, "parameter 16 m against a file with 16 m")
    assert abs(rows[-1]["depth"] - file_run[0][-1]["depth"]) > 5.0
    # Without a file the parameter changes the built-in design the same way.
    built_in, log = fmpy_run(unzipdir, outputs, {"wing_span": SPAN_PARAMETER})
    message, origins = design_report(log)
    assert origins["wing_span"] == (f"{SPAN_PARAMETER:g} m", "parameter"), message
    assert sum(o == "built-in" for _, o in origins.values()) == 14, message
    assert_same(as_file[-1], built_in[-1], 1e-12, "parameter 16 m on the built-in design")


def test_an_importer_writing_every_start_value_runs_the_file(
    unzipdir, model_description, outputs, span_variants, file_run
):
    """(d): every parameter at its start (wing_span = 15 m among them) and design_file: the file's
    17 m stands. FMPy 0.3.32 accepts apply_default_start_values but ignores it (deprecated; no
    line of simulateCS reads it), so the start values are given explicitly as it used to."""
    starts = dict(every_start_value(model_description), design_file=str(span_variants[SPAN_FILE]))
    assert float(starts["wing_span"]) == 15.0
    rows, log = fmpy_run(unzipdir, outputs, starts, apply_default_start_values=True)
    message, origins = design_report(log)
    assert origins["wing_span"] == (f"{SPAN_FILE:g} m", "file"), message
    assert len(rows) == len(file_run[0])
    for k in (0, len(rows) // 2, -1):
        assert_same(file_run[0][k], rows[k], 1e-12, f"every start value against design_file only, row {k}")


def fmpy_on_libcosims_grid(new_slave, vr, outputs, design_file, reals=None):
    """An FMPy run of design_file on libcosim's communication grid: libcosim keeps time in
    integer nanoseconds and hands the FMU t_i = i*N/1e9 and h_i = t_(i+1) - t_i, so its steps
    differ from FMPy's (n+1)*h - n*h in the last bit. That alone moves the outputs after 60 s by
    up to about 1e-12 of their size (and the lateral y, itself 3e-4 m, by 1e-10 m), so a
    comparison to 1e-12 runs both on one grid. The outputs at STOP."""
    slave = new_slave("libcosim_grid")
    start(slave, vr, design_file=design_file, reals=reals)
    n = int(round(STEP * 1e9))
    for i in range(int(round(STOP / STEP))):
        slave.doStep(currentCommunicationPoint=i * n / 1e9, communicationStepSize=(i + 1) * n / 1e9 - i * n / 1e9)
    return dict(zip(outputs, slave.getReal([vr[name] for name in outputs])))


@pytest.fixture(scope="module")
def file_run_on_libcosims_grid(new_slave_module, vr, outputs, span_variants):
    return fmpy_on_libcosims_grid(new_slave_module, vr, outputs, span_variants[SPAN_FILE])


@pytest.mark.parametrize("starts", ["design_file_only", "every_start_value"])
def test_libcosim_runs_the_file_as_fmpy_does(
    fmu_path, model_description, outputs, span_variants, file_run, file_run_on_libcosims_grid, starts
):
    """(c): libcosim (libcosimpy 0.0.6) writes only the initial values it is given: the FMU's
    logCalls show fmi2SetString for design_file and no fmi2SetReal. So it is run both ways: with
    design_file alone, and with every start value given as libcosim initial values too, as an
    OSP system structure listing them all would."""
    initial = {"design_file": str(span_variants[SPAN_FILE])}
    if starts == "every_start_value":
        initial = dict(every_start_value(model_description), **initial)
    osp = libcosim_run(fmu_path, model_description, outputs, initial)
    assert_same(file_run_on_libcosims_grid, osp, 1e-12, f"libcosim ({starts}) against FMPy at {STOP:g} s")
    # The run is (a)'s: the grid's last bits aside, FMPy's simulate_fmu run of the file.
    assert_same(file_run[0][-1], osp, 1e-9, f"libcosim ({starts}) against (a)")


def test_libcosim_takes_a_parameter_away_from_its_start(
    fmu_path, model_description, outputs, new_slave, vr, span_variants, file_run_on_libcosims_grid
):
    initial = dict(
        every_start_value(model_description), design_file=str(span_variants[SPAN_FILE]), wing_span=SPAN_PARAMETER
    )
    osp = libcosim_run(fmu_path, model_description, outputs, initial)
    as_file = fmpy_on_libcosims_grid(new_slave, vr, outputs, span_variants[SPAN_PARAMETER])
    assert_same(as_file, osp, 1e-12, "libcosim, parameter 16 m, against FMPy, file 16 m")
    assert abs(osp["depth"] - file_run_on_libcosims_grid["depth"]) > 5.0


# --- 6. parts that no longer fit ----------------------------------------------------------------


def test_a_tank_volume_larger_than_the_bore_is_refused(new_slave, vr, log_categories, tmp_path):
    # The bore of the seed's tank: pi/4 * 2.2^2 * 15 = 57.02 m3.
    path = write_variant(tmp_path, ('volume = "40 m3"', 'volume = "60 m3"'))
    errors = _assert_refused(new_slave, vr, log_categories, path, f"design file {path}: tank.volume 60 m3")
    assert any(
        "does not fit in the bore of 57.02 m3 that tank.diameter 2.2 m and tank.length 15 m give" in m for m in errors
    ), errors


def test_a_wing_as_thick_as_its_chord_is_refused(new_slave, vr, log_categories, tmp_path):
    # Equal, not only greater: the check is strict.
    path = write_variant(tmp_path, ('thickness = "0.6 m"', 'thickness = "5 m"'))
    _assert_refused(
        new_slave, vr, log_categories, path, f"design file {path}: wing.thickness 5 m must be less than wing.chord 5 m"
    )


@pytest.mark.parametrize(
    "edit,reals,expected",
    [
        # A thicker wing in the file, a chord parameter (within its range, 0.7..20 m) below it.
        (
            ('thickness = "0.6 m"', 'thickness = "1.5 m"'),
            {"wing_chord": 1.2},
            "with the parameters wing_chord = 1.2: wing.thickness 1.5 m must be less than wing.chord 1.2 m",
        ),
        # A narrower tank in the file (bore 47.12 m3), a tank_volume parameter (range 1..55 m3)
        # that no longer fits in it.
        (
            ('diameter = "2.2 m"', 'diameter = "2 m"'),
            {"tank_volume": 50.0},
            "with the parameters tank_volume = 50: tank.volume 50 m3 does not fit in the bore of 47.12 m3",
        ),
    ],
    ids=["wing_chord", "tank_volume"],
)
def test_a_parameter_that_makes_the_parts_not_fit_is_refused(
    new_slave, vr, log_categories, tmp_path, edit, reals, expected
):
    path = write_variant(tmp_path, edit)
    # Each part fits in the file alone: the file's run is accepted ...
    slave = new_slave("fits")
    start(slave, vr, design_file=path)
    # ... and the parameter's is refused when the model is built.
    _assert_refused(new_slave, vr, log_categories, path, f"the design file's design \"seed\" {expected}", reals=reals)
