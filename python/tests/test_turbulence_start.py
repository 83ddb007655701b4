"""How a turbulent run starts and what its record holds, through FMPy at TI 10 %, seeds 1-8.

The start: with the default 30 s run-in the turbine has met the field before t = 0, so the
power's change over the first 5 s is no larger than the 99th percentile of its 5 s changes later
in the run (the flow at t = 0 explains it; measured 0.06-0.79 of it); without the run-in, the
rotors balanced in the flow at t = 0 and the body in the mean flow's balance, it is 0.87-2.36
times that (the former start, which balanced the rotors for the mean flow too, up to 6.65).
The record: with `turbulence_record` equal to the run's length, the run-mean of the field at a
point fixed in the water is the mean current (to f32 rounding where only the slow part reaches;
where the rotors' fast part passes, it moves with them and adds a few mm/s)."""

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import LOG, expect_error

SEEDS = range(1, 9)
STEP = 0.25
FIVE_S = int(5 / STEP)


def run(fmu_path, stop_time, **start_values):
    return simulate_fmu(
        str(fmu_path), stop_time=stop_time, output_interval=STEP,
        start_values={"turbulence_intensity": 0.1, **start_values},
        output=["power", "x", "y", "depth", "probe_u_0", "probe_u_1", "hub_flow_speed_1"],
    )


def start_jump(power):
    """The first 5 s change of the power and the 99th percentile of 5 s changes after 60 s."""
    later = np.abs(power[240 + FIVE_S:] - power[240:-FIVE_S])
    return abs(power[FIVE_S] - power[0]), np.percentile(later, 99)


@pytest.mark.parametrize("seed", SEEDS)
def test_the_run_starts_in_motion_with_the_flow_it_meets(fmu_path, seed):
    first, p99 = start_jump(run(fmu_path, 1200.0, turbulence_seed=seed)["power"])
    print(f"seed {seed}: power change over the first 5 s {first / 1e3:.1f} kW, "
          f"99th percentile of later 5 s changes {p99 / 1e3:.1f} kW")
    assert first <= p99


def test_without_the_run_in_the_start_jumps(fmu_path):
    # Seed 6's start jumps most without the run-in (56 kW in 5 s, 2.36 times the later 99th
    # percentile); with it, 11.7 kW.
    first, p99 = start_jump(run(fmu_path, 1200.0, turbulence_seed=6, turbulence_run_in=0.0)["power"])
    print(f"no run-in, seed 6: first 5 s {first / 1e3:.1f} kW, later p99 {p99 / 1e3:.1f} kW")
    assert first > 1.5 * p99


def test_a_record_as_long_as_the_run_has_the_mean_current_as_its_mean(fmu_path):
    """Probe 0 150 m to the side of the start (the fast part, following the rotors, reaches no
    further than 35 m across from their midpoint), probe 1 where hub 1 was at the start (the
    fast part passes it too)."""
    ok = run(fmu_path, 0.0)
    x0, depth0 = float(ok["x"][0]), float(ok["depth"][0])
    probes = {
        "probe_x_0": x0, "probe_y_0": -150.0, "probe_depth_0": depth0,
        "probe_x_1": x0, "probe_y_1": 19.1, "probe_depth_1": depth0,
    }
    for seed in (1, 2):
        r = run(fmu_path, 1200.0, turbulence_seed=seed, turbulence_record=1200.0, **probes)
        # The record's mean over one period: the samples of [0, 1200) s.
        far, near = (float(np.mean(r[f"probe_u_{k}"][:-1])) for k in (0, 1))
        print(f"seed {seed}, 1200 s record: run-mean probe_u 150 m aside {far:.6f}, "
              f"at the start hub {near:.6f} m/s (flow_speed 1.6)")
        assert abs(far / 1.6 - 1) < 1e-5
        assert abs(near / 1.6 - 1) < 5e-3
        hour = run(fmu_path, 1200.0, turbulence_seed=seed, **probes)
        drift = float(np.mean(hour["probe_u_0"][:-1])) / 1.6 - 1
        print(f"seed {seed}, one-hour record: the same 20 minutes' mean 150 m aside {drift:+.4f} of flow_speed")


def test_a_record_that_is_not_whole_coarse_steps_is_refused(new_slave, vr, log_categories):
    slave = new_slave("odd_record")
    slave.setupExperiment(startTime=0.0)
    slave.setReal([vr["turbulence_intensity"], vr["turbulence_record"]], [0.1, 1205.0])
    slave.enterInitializationMode()
    before = len(LOG)
    expect_error(slave.exitInitializationMode, "odd_record", log_categories)
    assert any("turbulence_record" in r.message and "10 s" in r.message for r in LOG[before:])
