"""Turbulence through the FMU (FAU three-component TI, f^-5/3 spectrum, Veers coherence): the
power fluctuates at TI 10 %, its mean follows the cube of the hub speed and of the cosine of the yaw the run met, a run
at TI 37 % stays finite for 20 minutes, and a serialized turbulent state resumes bit for bit."""

import math

import numpy as np
import pytest
from fmpy.fmi2 import fmi2Warning

from conftest import LOG, advance


def start(new_slave, vr, name, intensity, seed=1):
    slave = new_slave(name)
    slave.setupExperiment(startTime=0.0)
    slave.setReal([vr["turbulence_intensity"]], [intensity])
    slave.setInteger([vr["turbulence_seed"]], [seed])
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    return slave


@pytest.fixture
def laminar_power(new_slave, vr):
    slave = start(new_slave, vr, "laminar", 0.0)
    return slave.getReal([vr["power"]])[0]


@pytest.mark.parametrize("intensity", [0.10, 0.20])
def test_power_fluctuates_and_its_mean_follows_the_mean_hub_speed(new_slave, vr, laminar_power, intensity):
    slave = start(new_slave, vr, f"ti{intensity}", intensity)
    names = ["power", "power_1", "hub_flow_speed_1", "hub_flow_speed_2", "yaw"]
    rows = np.array(advance(slave, 0.0, 1200.0, 1.0, [vr[n] for n in names]))[120:]
    power, hub, yaw = rows[:, 0], 0.5 * (rows[:, 2] + rows[:, 3]), rows[:, 4]
    ratio = power.std() / power.mean()
    # The rotors turn what the flow brings: the laminar power scaled by the mean cube of the
    # speed they met and of the cosine of the yaw they meet it at. The hubs' flows, 38 m apart,
    # are as uncorrelated as Veers' coherence makes them (0.68, against 0.83 with the former
    # mirrored grid), so their thrusts differ and the single-point mooring lets the turbine yaw
    # under the difference: at TI 20 % by −16 ± 5° for seed 1 (−5 ± 2° before).
    expected = laminar_power * np.mean((hub / 1.6) ** 3 * np.cos(yaw) ** 3)
    print(
        f"TI {intensity:.0%}: power {power.mean() / 1e3:.1f} ± {power.std() / 1e3:.1f} kW "
        f"(std/mean {ratio:.3f}), laminar {laminar_power / 1e3:.1f} kW, cube of the hub speed "
        f"and of cos(yaw) {expected / 1e3:.1f} kW (ratio {power.mean() / expected:.3f}), hub speed "
        f"{hub.mean():.3f} ± {hub.std():.3f} m/s, yaw {np.degrees(yaw.mean()):.1f} ± {np.degrees(yaw.std()):.1f}°"
    )
    assert ratio > 0.3 * intensity, f"std/mean {ratio}"
    # Less what the rotors lose off their design point in the gusts (their inertia lags the
    # torque law; the body pitches; the disc's elements meet uneven water), a loss that grows
    # with the intensity (measured for seed 1: 5.4 % at TI 10 %, 19.5 % at 20 %).
    assert expected * (1 - 1.2 * intensity) < power.mean() < expected * 1.01


def test_strong_turbulence_stays_finite_for_twenty_minutes(new_slave, vr, outputs, output_vrs):
    slave = start(new_slave, vr, "ti37", 0.37)
    rows = advance(slave, 0.0, 1200.0, 1.0, output_vrs)
    for name, column in zip(outputs, zip(*rows)):
        assert all(math.isfinite(v) for v in column), name
    power = np.array([r[outputs.index("power")] for r in rows])[120:]
    print(f"TI 37%: power {power.mean() / 1e3:.1f} ± {power.std() / 1e3:.1f} kW (std/mean {power.std() / power.mean():.3f})")


def test_serialized_turbulent_state_resumes_bit_for_bit(new_slave, vr, output_vrs):
    slave = start(new_slave, vr, "resume", 0.10, seed=5)
    advance(slave, 0.0, 60.0, 1.0)
    blob = slave.serializeFMUstate(slave.getFMUstate())
    first = advance(slave, 60.0, 120.0, 0.5, output_vrs)
    # Into another instance: the field is regenerated from the stored spec.
    other = start(new_slave, vr, "resumed", 0.0)
    other.setFMUstate(other.deSerializeFMUstate(blob))
    second = advance(other, 60.0, 120.0, 0.5, output_vrs)
    assert second == first
    assert len(blob) < 100_000


def test_turbulence_without_a_current_is_refused_with_a_warning(new_slave, vr):
    slave = new_slave("still_turbulent")
    slave.setupExperiment(startTime=0.0)
    slave.setReal([vr["turbulence_intensity"], vr["flow_speed"]], [0.1, 0.0])
    slave.enterInitializationMode()
    before = len(LOG)
    status = slave.exitInitializationMode()
    assert status == fmi2Warning
    warnings = [r for r in LOG[before:] if r.instance == "still_turbulent" and r.status == fmi2Warning]
    assert any("turbulence_intensity" in r.message for r in warnings), warnings
