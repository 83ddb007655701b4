"""Rated-power control (`generator_control` 3) through the packaged FMU.

Above the speed where the K w^2 law reaches `rated_power`, the generators hold that power and a
PI on the rotors' mean speed pitches both rotors' blades towards feather (src/physics/rotor/
rated_control.rs). The issue's case: 500 kW at 2.2 m/s, the last 10 minutes of 20 within 2 % of
500 kW with the blades pitched; below rated the law alone with the blades at the fine pitch (the
pitch of the most torque, 0.029 rad for the FAU blade); a slow ramp through rated without chatter;
no ringing near rated in turbulence; an FMU state resumed bit for bit; a rated power the rotor
cannot reach refused.
"""

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from conftest import LOG

RATED = 500e3
RECORD = ["power_1", "power_2", "blade_pitch_actual_1", "blade_pitch_actual_2", "rotor_speed_1", "thrust_1", "depth"]


def start(new_slave, vr, name, reals, mode=3, depth_control=False):
    slave = new_slave(name)
    slave.setupExperiment(startTime=0.0)
    slave.setInteger([vr["generator_control"]], [mode])
    slave.setBoolean([vr["depth_control"]], [depth_control])
    for key, value in reals.items():
        slave.setReal([vr[key]], [value])
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    return slave


def run(slave, vr, t0, t1, h=1.0, inputs=None):
    """Steps from t0 to t1; `inputs(t)` gives {name: value} set before the step from t."""
    refs = [vr[n] for n in RECORD]
    rows = []
    for i in range(round((t1 - t0) / h)):
        t = t0 + i * h
        for key, value in (inputs(t) if inputs else {}).items():
            slave.setReal([vr[key]], [value])
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        rows.append([t + h, *slave.getReal(refs)])
    return {name: np.array(column) for name, column in zip(["time", *RECORD], zip(*rows))}


@pytest.mark.parametrize("intensity", [0.0, 0.1])
def test_rated_power_holds_at_2_2_m_s_with_the_blades_pitched(new_slave, vr, intensity):
    slave = start(new_slave, vr, f"rated{intensity}", {"flow_speed": 2.2, "rated_power": RATED, "turbulence_intensity": intensity})
    r = run(slave, vr, 0.0, 1200.0)
    last = r["time"] > 600.0
    mean = r["power_1"][last].mean()
    assert abs(mean - RATED) < 0.02 * RATED, f"power_1 {mean / 1e3:.1f} kW over the last 10 minutes"
    assert r["power_1"].max() < RATED * (1 + 1e-9), "the generator's power never passes the rated"
    assert (r["blade_pitch_actual_1"][last] > 0.0).all() and r["blade_pitch_actual_1"][last].mean() > 0.05
    # Both rotors are pitched alike (their mean speed is the loop's).
    assert np.array_equal(r["blade_pitch_actual_1"], r["blade_pitch_actual_2"])
    # Without rated control the same flow gives far more power and thrust.
    law = run(start(new_slave, vr, f"law{intensity}", {"flow_speed": 2.2, "turbulence_intensity": intensity}, mode=1), vr, 0.0, 1200.0)
    assert law["power_1"][last].mean() > 1.3 * RATED
    assert r["thrust_1"][last].mean() < 0.85 * law["thrust_1"][last].mean()


def test_below_rated_it_is_the_law_at_the_fine_pitch(new_slave, vr):
    rated = run(start(new_slave, vr, "below3", {"flow_speed": 1.6, "rated_power": RATED}), vr, 0.0, 300.0)
    fine = rated["blade_pitch_actual_1"][0]
    # The FAU blade's torque at the rated point peaks between 0.02 and 0.03 rad (dQ/dtheta in
    # docs/physics.md, "Rated-power control"); the blades hold there below rated.
    assert 0.02 < fine < 0.03
    assert (rated["blade_pitch_actual_1"] == fine).all()
    assert rated["power_1"].max() < 0.7 * RATED
    pitched = {"flow_speed": 1.6, "blade_pitch_1": fine, "blade_pitch_2": fine}
    law = run(start(new_slave, vr, "below1", pitched, mode=1), vr, 0.0, 300.0)
    at_zero = run(start(new_slave, vr, "below0", {"flow_speed": 1.6}, mode=1), vr, 0.0, 300.0)
    # The fine pitch is the FAU blade's best: more power than at 0 (3.3 % for an isolated rotor).
    assert rated["power_1"][-60:].mean() > 1.02 * at_zero["power_1"][-60:].mean()
    np.testing.assert_allclose(rated["power_1"], law["power_1"], rtol=1e-9)
    np.testing.assert_allclose(rated["depth"], law["depth"], rtol=1e-9)


def test_a_slow_ramp_through_rated_does_not_chatter(new_slave, vr):
    """flow_speed 1.6 -> 2.2 m/s over 900 s, then held: the pitch leaves the fine pitch once,
    where the power reaches rated, rises with the flow without turning back, and the power then
    stays at rated."""
    ramp = lambda t: {"flow_speed": 1.6 + 0.6 * min(t, 900.0) / 900.0}  # noqa: E731
    slave = start(new_slave, vr, "ramp", {"flow_speed": 1.6, "rated_power": RATED})
    r = run(slave, vr, 0.0, 1200.0, inputs=ramp)
    pitch, power = r["blade_pitch_actual_1"], r["power_1"]
    fine = pitch[0]
    pitched = np.nonzero(pitch > fine)[0]
    first = pitched[0]
    assert (pitch[first:] > fine).all(), "the pitch went back to the fine pitch after leaving it"
    assert power[first - 1] > 0.98 * RATED, f"the pitch left the fine pitch at {power[first - 1] / 1e3:.1f} kW"
    # One overshoot as the rotor passes rated, then the pitch follows the rising flow: the
    # pitch's direction turns at most twice by more than 1e-4 rad a second, and never back by
    # more than 0.2 degrees.
    rate = np.diff(pitch[first:])
    moving = rate[np.abs(rate) > 1e-4]
    reversals = np.count_nonzero(np.diff(np.sign(moving)))
    assert reversals <= 2, f"the pitch turned {reversals} times"
    assert rate.min() > -np.radians(0.2), f"the pitch turned back by {-rate.min():.2e} rad"
    after = r["time"] > r["time"][first] + 30.0
    assert np.abs(power[after] - RATED).max() < 0.01 * RATED
    assert pitch[-1] > 0.1


def fast_part(x, h, cutoff=1.0 / 30.0):
    """x without its content below `cutoff` [Hz]: the band the pitch loop rang in (13-15 s)."""
    spectrum = np.fft.rfft(x - x.mean())
    spectrum[np.fft.rfftfreq(len(x), h) < cutoff] = 0.0
    return np.fft.irfft(spectrum, len(x))


@pytest.mark.parametrize("flow, window, bound", [(1.8, (0.0, 120.0), 0.2), (2.0, (120.0, 600.0), 0.2)])
def test_the_pitch_loop_does_not_ring_near_rated_in_turbulence(new_slave, vr, flow, window, bound):
    """Fig. 4's closed loop (depth control to 75 m, TI 10 %, seed 1) near rated. Pitching from
    0, where the FAU blade's torque still rises with pitch, the loop rang with a 13-15 s period:
    1.43 deg standard deviation above 1/30 Hz at 1.8 m/s in the first 2 minutes, 0.54 deg at
    2.0 m/s over 120-600 s. From the fine pitch 0.02 and 0.08 deg."""
    reals = {"flow_speed": flow, "rated_power": RATED, "turbulence_intensity": 0.1, "depth_ref": 75.0}
    slave = start(new_slave, vr, f"ring{flow}", reals, depth_control=True)
    h = 0.5
    r = run(slave, vr, 0.0, window[1], h=h)
    inside = r["time"] > window[0]
    pitch = np.degrees(r["blade_pitch_actual_1"][inside])
    # The rotor passed rated in the window: the loop pitched the blades.
    assert pitch.max() > pitch.min() + 0.05, f"pitch {pitch.min():.2f}-{pitch.max():.2f} deg"
    ringing = fast_part(pitch, h).std()
    assert ringing < bound, f"{ringing:.2f} deg above 1/30 Hz"


def test_an_fmu_state_resumes_the_rated_control_bit_for_bit(new_slave, vr):
    slave = start(new_slave, vr, "state", {"flow_speed": 2.2, "rated_power": RATED, "turbulence_intensity": 0.1})
    run(slave, vr, 0.0, 60.0)
    saved = slave.getFMUstate()
    first = run(slave, vr, 60.0, 120.0)
    slave.setFMUstate(saved)
    again = run(slave, vr, 60.0, 120.0)
    slave.freeFMUstate(saved)
    for name in RECORD:
        assert np.array_equal(first[name], again[name]), name
    assert first["blade_pitch_actual_1"].max() > 0.05


def test_a_rated_power_beyond_the_rotor_is_refused_with_its_reason(new_slave, vr):
    slave = new_slave("beyond")
    slave.setupExperiment(startTime=0.0)
    slave.setInteger([vr["generator_control"]], [3])
    slave.setReal([vr["rated_power"]], [5e7])
    slave.enterInitializationMode()
    before = len(LOG)
    with pytest.raises(FMICallException):
        slave.exitInitializationMode()
    text = " ".join(r.message for r in LOG[before:])
    assert "rated control" in text and "50000 kW" in text, text
