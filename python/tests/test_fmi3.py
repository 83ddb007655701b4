"""The FMI 3.0 FMU, target/fmu/fmi3/DualRotorOCT.fmu, through FMPy's FMI 3.0 support: it
validates, gives the FMI 2.0 FMU's results, reads its arrays in index order, saves and restores
its state bit for bit, refuses every call its state machine does not allow and every bad
argument with fmi3Error and a logged reason under the instance name, and a refused call changes
nothing (the serialized FMU state is the same byte for byte)."""

import ctypes
import os
import pathlib
import zipfile

import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave, fmi3Error, fmi3OK
from fmpy.validation import validate_fmu

from conftest import FMU_PATH
from test_documentation import DOCUMENTATION, REQUIRED_HEADINGS, link_problems, parse, repository_mentions

# `cargo xtask fmu` writes the FMI 3.0 FMU into fmi3/ beside the FMI 2.0 one.
FMU3_PATH = pathlib.Path(os.environ.get("DUAL_ROTOR_OCT_FMU3", FMU_PATH.parent / "fmi3" / "DualRotorOCT.fmu"))
# 20 minutes, the model description's default stop time and step.
STOP, STEP = 1200.0, 0.1
# A scalar of each kind of output the studies read, and an array.
COMPARED = ["depth", "pitch", "power", "cable_tension_top"]

# Every message an FMI 3.0 instance logged: (status, category, message).
LOG3: list[tuple[int, str, str]] = []


def _capture(_env, status, category, message):
    LOG3.append((status, (category or b"").decode(), (message or b"").decode()))


@pytest.fixture(scope="module")
def fmu3_path():
    if not FMU3_PATH.is_file():
        pytest.fail(f"{FMU3_PATH} is missing: run `cargo xtask fmu` first", pytrace=False)
    return FMU3_PATH


@pytest.fixture(scope="module")
def md3(fmu3_path):
    return read_model_description(str(fmu3_path))


@pytest.fixture(scope="module")
def vr3(md3):
    return {v.name: v.valueReference for v in md3.modelVariables}


@pytest.fixture(scope="module")
def unzip3(fmu3_path, tmp_path_factory):
    return extract(str(fmu3_path), unzipdir=tmp_path_factory.mktemp("fmu3"))


@pytest.fixture
def slave3(md3, unzip3):
    """A factory of instantiated FMU3Slaves logging into LOG3; all freed afterwards."""
    made = []

    def make(name="oct3"):
        s = FMU3Slave(
            guid=md3.guid,
            unzipDirectory=str(unzip3),
            modelIdentifier=md3.coSimulation.modelIdentifier,
            instanceName=name,
        )
        s.instantiate(loggingOn=True, logMessage=_capture)
        made.append(s)
        return s

    yield make
    for s in reversed(made):
        s.freeInstance()


def test_fmpy_validates_it(fmu3_path, md3):
    assert validate_fmu(str(fmu3_path)) == []
    assert md3.fmiVersion == "3.0"
    assert md3.guid == read_model_description(str(FMU_PATH)).guid


def test_it_holds_the_fmi2_binaries_under_fmi3_platform_tuples(fmu3_path):
    tuples = {"linux64": "x86_64-linux", "win64": "x86_64-windows"}
    with zipfile.ZipFile(FMU_PATH) as fmi2, zipfile.ZipFile(fmu3_path) as fmi3:
        expected = {
            n.replace(platform, tuples[platform], 1): fmi2.read(n)
            for n in fmi2.namelist()
            if n.startswith("binaries/") and (platform := n.split("/")[1])
        }
        got = {n: fmi3.read(n) for n in fmi3.namelist() if n.startswith("binaries/")}
        assert "binaries/x86_64-linux/DualRotorOCT.so" in got
        assert got == expected
        assert b"The FMI 3.0 interface" in fmi3.read("documentation/index.html")


def test_its_manual_stands_alone_and_leads_with_fmi3(fmu3_path):
    with zipfile.ZipFile(fmu3_path) as z:
        archive = {name: z.read(name) for name in z.namelist()}
    pages = {
        n: parse(d.decode("utf-8")) for n, d in archive.items() if n.startswith(DOCUMENTATION) and n.endswith(".html")
    }
    assert link_problems(pages, set(archive)) == []
    assert {n: h for n, p in pages.items() if (h := repository_mentions(" ".join(p.text)))} == {}
    index = pages["documentation/index.html"]
    headings = [text for tag, text in index.headings if tag in ("h2", "h3")]
    assert headings[0] == "The FMI 3.0 interface"
    assert [h for h in REQUIRED_HEADINGS if h not in headings] == []


def test_arrays_are_the_count_rows(md3):
    v = {x.name: x for x in md3.modelVariables}
    assert [d.start for d in v["cable_x"].dimensions] == [11]
    assert [d.start for d in v["probe_u"].dimensions] == [21]
    assert "cable_x_3" not in v and "depth" in v and not v["depth"].dimensions
    assert v["time"].causality == "independent"
    assert v["depth"].type == "Float64" and v["depth_control"].type == "Boolean"


@pytest.mark.parametrize("inputs", [{}, {"turbulence_intensity": 0.1}], ids=["laminar", "turbulent"])
def test_simulate_fmu_gives_the_fmi2_results(fmu3_path, inputs):
    runs = [
        simulate_fmu(str(path), stop_time=STOP, output_interval=STEP, start_values=inputs, output=COMPARED)
        for path in (FMU_PATH, fmu3_path)
    ]
    fmi2, fmi3 = runs
    assert len(fmi2) == len(fmi3) and fmi3["time"][-1] == pytest.approx(STOP)
    for name in COMPARED:
        a, b = fmi2[name], fmi3[name]
        scale = max(abs(a).max(), 1e-300)
        worst = abs(a - b).max() / scale
        print(f"{name}: max |FMI3 - FMI2| / max |FMI2| = {worst:.3g}")
        assert worst <= 1e-12, name


def test_an_array_reads_its_elements_in_index_order(new_slave, vr, slave3, vr3):
    s2, s3 = new_slave("fmi2"), slave3()
    s2.setupExperiment(startTime=0.0)
    for s in (s2, s3):
        s.enterInitializationMode()
        s.exitInitializationMode()
    for i in range(60):
        s2.doStep(float(i), 1.0)
        s3.doStep(float(i), 1.0)
    scalars = s2.getReal([vr[f"cable_x_{k}"] for k in range(11)])
    array = s3.getFloat64([vr3["cable_x"]], nValues=11)
    assert array == scalars
    assert array[0] != array[-1], "anchor and top differ"


def test_time_and_the_do_step_results(slave3, vr3):
    s = slave3()
    s.enterInitializationMode(startTime=5.0)
    s.exitInitializationMode()
    assert s.getFloat64([vr3["time"]]) == [5.0]
    event, terminate, early, last = s.doStep(5.0, 0.5)
    assert (event, terminate, early, last) == (False, False, False, 5.5)
    assert s.getFloat64([vr3["time"]]) == [5.5]


def test_fmu_state_round_trip_continues_bit_for_bit(slave3, vr3):
    s = slave3("state")
    s.enterInitializationMode()
    s.setFloat64([vr3["flow_speed"]], [1.8])
    s.exitInitializationMode()
    watched = [vr3["depth"], vr3["pitch"], vr3["power"], vr3["cable_x"]]
    n = 3 + 11
    for i in range(30):
        s.doStep(float(i), 1.0)
    state = s.getFMUState()
    blob = s.serializeFMUState(state)

    def go():
        rows = []
        for i in range(30, 60):
            s.doStep(float(i), 1.0)
            rows.append(s.getFloat64(watched, nValues=n))
        return rows

    first = go()
    s.setFMUState(state)
    again = go()
    restored = s.deserializeFMUState(blob)
    s.setFMUState(restored)
    third = go()
    s.freeFMUState(state)
    s.freeFMUState(restored)
    assert again == first and third == first


def _blob(s):
    state = s.getFMUState()
    blob = s.serializeFMUState(state)
    s.freeFMUState(state)
    return blob


def _refused(s, name, call, expect_in_message=None):
    """call() gives fmi3Error, logs one error naming the instance and the function, and leaves
    the serialized FMU state as it was."""
    before_blob = _blob(s)
    before = len(LOG3)
    with pytest.raises(FMICallException) as failure:
        call()
    assert failure.value.status == fmi3Error
    new = [m for m in LOG3[before:] if m[0] == fmi3Error]
    assert len(new) == 1, new
    assert new[0][2].startswith(f"[{s.instanceName}] {name}: "), new[0]
    if expect_in_message:
        assert expect_in_message in new[0][2], new[0]
    assert _blob(s) == before_blob, f"{name} changed the FMU state"
    return new[0][2]


def _in(state, s):
    """Drives a fresh instance s into `state`."""
    if state in ("initialization", "step", "terminated"):
        s.enterInitializationMode()
    if state in ("step", "terminated"):
        s.exitInitializationMode()
    if state == "terminated":
        s.terminate()


ONE = (ctypes.c_uint32 * 1)(0)
# The FMI 3.0 state table (§4.2, Co-Simulation without event mode), written down here apart
# from src/fmi3/state.rs: the states a call is allowed in.
ALLOWED = {
    "fmi3EnterInitializationMode": {"instantiated"},
    "fmi3ExitInitializationMode": {"initialization"},
    "fmi3DoStep": {"step"},
    "fmi3Terminate": {"step"},
    "fmi3GetFloat64": {"instantiated", "initialization", "step", "terminated"},
    "fmi3SetFloat64": {"instantiated", "initialization", "step"},
}
STATES = ["instantiated", "initialization", "step", "terminated"]


def _calls(s, vr3):
    flow = vr3["flow_speed"]
    return {
        "fmi3EnterInitializationMode": lambda: s.enterInitializationMode(),
        "fmi3ExitInitializationMode": lambda: s.exitInitializationMode(),
        "fmi3DoStep": lambda: s.doStep(0.0, 0.1),
        "fmi3Terminate": lambda: s.terminate(),
        "fmi3GetFloat64": lambda: s.getFloat64([flow]),
        "fmi3SetFloat64": lambda: s.setFloat64([flow], [1.7]),
    }


@pytest.mark.parametrize("state", STATES)
def test_call_sequence_table(slave3, vr3, state):
    for name in ALLOWED:
        s = slave3(f"seq-{state}-{name}")
        _in(state, s)
        call = _calls(s, vr3)[name]
        if state in ALLOWED[name]:
            call()
        else:
            _refused(s, name, call, "illegal call sequence")


@pytest.mark.parametrize(
    "name, call",
    [
        ("fmi3EnterEventMode", lambda s: s.enterEventMode()),
        ("fmi3EnterStepMode", lambda s: s.enterStepMode()),
        ("fmi3EnterConfigurationMode", lambda s: s.enterConfigurationMode()),
        ("fmi3GetFloat32", lambda s: s.getFloat32([0])),
        ("fmi3SetInt64", lambda s: s.setInt64([0], [1])),
        ("fmi3GetNumberOfContinuousStates", lambda s: s.fmi3GetNumberOfContinuousStates(s.component, ctypes.byref(ctypes.c_size_t()))),
        ("fmi3UpdateDiscreteStates", lambda s: s.updateDiscreteStates()),
    ],
)
def test_unsupported_functions_say_why(slave3, name, call):
    s = slave3(f"unsupported-{name}")
    _in("step", s)
    message = _refused(s, name, lambda: call(s))
    assert "this FMU" in message or "is false" in message


def _set_boolean_byte(s, vr, byte):
    """fmi3SetBoolean with a C bool's byte that is neither true (1) nor false (0)."""
    refs, values = (ctypes.c_uint32 * 1)(vr), (ctypes.c_uint8 * 1)(byte)
    return s.fmi3SetBoolean(s.component, refs, 1, ctypes.cast(values, ctypes.POINTER(ctypes.c_bool)), 1)


@pytest.mark.parametrize(
    "case, name, call, why",
    [
        ("unknown-vr", "fmi3GetFloat64", lambda s, v: s.getFloat64([99999]), "unknown value reference 99999"),
        ("element", "fmi3GetFloat64", lambda s, v: s.getFloat64([v["cable_x"] + 2]), "element 2 of the array cable_x"),
        ("n-values", "fmi3GetFloat64", lambda s, v: s.getFloat64([v["cable_x"]], nValues=10), "nValues is 10"),
        ("type", "fmi3GetInt32", lambda s, v: s.getInt32([v["depth"]]), "not a Integer"),
        ("range", "fmi3SetFloat64", lambda s, v: s.setFloat64([v["flow_speed"]], [1e6]), "is outside"),
        ("nan", "fmi3SetFloat64", lambda s, v: s.setFloat64([v["flow_speed"]], [float("nan")]), "not a finite"),
        ("output", "fmi3SetFloat64", lambda s, v: s.setFloat64([v["depth"]], [70.0]), "is an output"),
        ("time", "fmi3SetFloat64", lambda s, v: s.setFloat64([v["time"]], [1.0]), "independent variable"),
        ("step-size", "fmi3DoStep", lambda s, v: s.doStep(1.0, -1.0), "must be positive"),
        ("step-time", "fmi3DoStep", lambda s, v: s.doStep(3.0, 1.0), "does not match the instance time"),
        ("category", "fmi3SetDebugLogging", lambda s, v: s.setDebugLogging(True, ["none"]), "not a log category"),
    ],
)
def test_bad_inputs_are_refused_and_change_nothing(slave3, vr3, case, name, call, why):
    s = slave3(f"bad-{case}")
    _in("step", s)
    s.doStep(0.0, 1.0)
    _refused(s, name, lambda: call(s, vr3), why)


def test_instantiated_reads_start_values_but_no_outputs(slave3, vr3):
    s = slave3("start-values")
    assert s.getFloat64([vr3["flow_speed"]]) == [1.6]
    _refused(s, "fmi3GetFloat64", lambda: s.getFloat64([vr3["depth"]]), "no value before fmi3EnterInitializationMode")


def test_a_boolean_byte_other_than_0_or_1_is_refused(slave3, vr3):
    # Before initialization: the FMU's Booleans are all fixed parameters.
    s = slave3("bad-bool")
    _refused(s, "fmi3SetBoolean", lambda: _set_boolean_byte(s, vr3["depth_control"], 7), "neither")


def test_wrong_token_and_other_interfaces_are_refused(md3, unzip3):
    s = FMU3Slave(guid="{not-this-one}", unzipDirectory=str(unzip3), modelIdentifier="DualRotorOCT", instanceName="token")
    before = len(LOG3)
    with pytest.raises(Exception, match="Failed to instantiate"):
        s.instantiate(loggingOn=True, logMessage=_capture)
    assert any("[token] fmi3InstantiateCoSimulation: instantiationToken" in m[2] for m in LOG3[before:])
    s.freeLibrary()
    s = FMU3Slave(guid=md3.guid, unzipDirectory=str(unzip3), modelIdentifier="DualRotorOCT", instanceName="events")
    with pytest.raises(Exception, match="Failed to instantiate"):
        s.instantiate(loggingOn=True, eventModeUsed=True, logMessage=_capture)
    assert any("[events] fmi3InstantiateCoSimulation: eventModeUsed" in m[2] for m in LOG3[before:])
    s.freeLibrary()


def test_ok_status_is_fmi3ok(slave3, vr3):
    s = slave3()
    _in("step", s)
    status = s.fmi3GetFloat64(s.component, (ctypes.c_uint32 * 1)(vr3["depth"]), 1, (ctypes.c_double * 1)(), 1)
    assert status == fmi3OK
