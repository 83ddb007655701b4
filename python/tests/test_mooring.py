"""The moored turbine through FMPy: a steady equilibrium at 1.6 m/s, and cable parameters that
cannot describe a mooring refused with fmi2Error at the call or at exitInitializationMode."""

import math

import numpy as np
from fmpy import simulate_fmu

from conftest import LOG, expect_error, initialize


def test_moored_body_reaches_steady_depth_and_tension(fmu_path):
    result = simulate_fmu(
        str(fmu_path),
        stop_time=600.0,
        output_interval=1.0,
        start_values={"flow_speed": 1.6, "fill_fore": 0.5, "fill_aft": 0.5},
        output=["depth", "cable_tension_top", "anchor_distance", "cable_depth_0", "cable_depth_10"],
    )
    last_minute = result[result["time"] >= 540.0]
    for name in ("depth", "cable_tension_top", "anchor_distance"):
        values = last_minute[name]
        assert np.all(np.isfinite(values))
        # Steady: the last minute varies by less than a thousandth of its mean.
        assert np.ptp(values) < 1e-3 * abs(np.mean(values)), (name, np.ptp(values))
    # Held by the cable: the anchor end lies on the seabed, the body well above it.
    assert abs(result["cable_depth_0"][-1] - 325.0) < 1e-9
    assert result["depth"][-1] < 300.0
    assert result["cable_tension_top"][-1] > 1e4


def test_cable_segments_outside_range_refused(new_slave, vr, log_categories):
    slave = new_slave("segments")
    slave.setupExperiment(startTime=0.0)
    for bad in (3, 201, -1):
        expect_error(lambda: slave.setInteger([vr["cable_segments"]], [bad]), "segments", log_categories)
    slave.enterInitializationMode()
    assert slave.getInteger([vr["cable_segments"]]) == [20]


def test_cable_shorter_than_the_water_depth_refused_at_initialization(new_slave, vr, log_categories):
    # Each in its range, together impossible: 500 m of cable from a seabed at 600 m cannot
    # reach the body at 75 m.
    slave = new_slave("short")
    slave.setupExperiment(startTime=0.0)
    slave.setReal([vr["cable_length"], vr["seabed_depth"]], [500.0, 600.0])
    slave.enterInitializationMode()
    before = len(LOG)
    expect_error(slave.exitInitializationMode, "short", log_categories)
    assert any("cable_length" in r.message for r in LOG[before:])


def test_non_finite_lengths_refused(new_slave, vr, log_categories):
    slave = new_slave("nan_length")
    slave.setupExperiment(startTime=0.0)
    for name in ("cable_length", "seabed_depth"):
        for bad in (math.nan, math.inf):
            expect_error(lambda: slave.setReal([vr[name]], [bad]), "nan_length", log_categories)
    slave.enterInitializationMode()
    assert slave.getReal([vr["cable_length"], vr["seabed_depth"]]) == [607.0, 325.0]


def test_no_equilibrium_falls_back_with_a_warning(new_slave, vr):
    # In still water nothing pulls the turbine downstream, and even with both tanks full it is
    # buoyant (+117 kN): it would float to the surface, the 607 m cable slack in 325 m of water.
    # No moored equilibrium below the surface exists, so the FMU says so and starts at
    # initial_depth.
    slave = new_slave("heavy")
    before = len(LOG)
    slave.setupExperiment(startTime=0.0)
    slave.setReal([vr["fill_fore"], vr["fill_aft"], vr["flow_speed"]], [1.0, 1.0, 0.0])
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    warnings = [r for r in LOG[before:] if r.instance == "heavy" and r.status == 1]
    assert warnings and "equilibrium" in warnings[0].message
    assert slave.getReal([vr["depth"]]) == [75.0]
