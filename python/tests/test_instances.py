"""Instance life cycle: independent instances in one process, refused instantiations, reset."""

import pathlib
from ctypes import byref

import pytest
from fmpy.fmi2 import fmi2False, fmi2ModelExchange, fmi2True

from conftest import LOG, advance, initialize, make_callbacks, run_alone

HALF = {"fill_fore": 0.5, "fill_aft": 0.5}
FULL = {"fill_fore": 1.0, "fill_aft": 1.0}


def test_two_instances_stepped_alternately_match_solo_runs(new_slave, vr, output_vrs):
    a, b = new_slave("half"), new_slave("full")
    assert a.dll._handle == b.dll._handle, "both instances should share one loaded library"
    initialize(a, vr, HALF)
    initialize(b, vr, FULL)
    rows_a, rows_b = [], []
    for i in range(120):
        rows_a += advance(a, float(i), float(i + 1), 1.0, output_vrs)
        rows_b += advance(b, float(i), float(i + 1), 1.0, output_vrs)
    assert rows_a != rows_b, "different fills should give different trajectories"
    assert rows_a == run_alone(new_slave, vr, output_vrs, "half_alone", HALF, 120.0)
    assert rows_b == run_alone(new_slave, vr, output_vrs, "full_alone", FULL, 120.0)


def test_wrong_guid_refused(new_slave):
    slave = new_slave("wrong_guid", instantiate=False)
    slave.guid = "{00000000-0000-0000-0000-000000000000}"
    before = len(LOG)
    with pytest.raises(Exception, match="Failed to instantiate"):
        slave.instantiate(loggingOn=True, callbacks=make_callbacks())
    assert slave.component is None
    reasons = [r for r in LOG[before:] if r.instance == "wrong_guid"]
    assert any("guid" in r.message.lower() for r in reasons), LOG[before:]


def test_model_exchange_refused(new_slave, unzipdir):
    slave = new_slave("as_me", instantiate=False)
    slave.callbacks = make_callbacks()
    before = len(LOG)
    component = slave.fmi2Instantiate(
        b"as_me",
        fmi2ModelExchange,
        slave.guid.encode(),
        pathlib.Path(unzipdir, "resources").as_uri().encode(),
        byref(slave.callbacks),
        fmi2False,
        fmi2True,
    )
    assert component is None
    assert any(r.instance == "as_me" for r in LOG[before:]), "the refusal should be logged"


def test_reset_then_rerun_matches_fresh_instance(new_slave, vr, output_vrs):
    expected = run_alone(new_slave, vr, output_vrs, "fresh", {}, 60.0)
    slave = new_slave("reused")
    # A first run with other parameters and inputs, which reset must forget.
    initialize(slave, vr, {"initial_depth": 120.0, "fill_fore": 0.9, "flow_speed": 2.5})
    advance(slave, 0.0, 30.0, 1.0)
    slave.reset()
    initialize(slave, vr)
    assert advance(slave, 0.0, 60.0, 1.0, output_vrs) == expected


def test_terminate_then_read_final_values(new_slave, vr, output_vrs):
    slave = new_slave("terminated")
    initialize(slave, vr)
    advance(slave, 0.0, 10.0, 1.0)
    last = slave.getReal(output_vrs)
    slave.terminate()
    assert slave.getReal(output_vrs) == last
