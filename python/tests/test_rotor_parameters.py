"""The rotors' parameters: a spin sense of 0 (inside the declared range -1..1) refused when the
model is built at fmi2ExitInitializationMode, blade element counts outside 5..40 refused at the
call with the old value kept, and the default 15 elements converged in total power."""

import pytest
from fmpy import simulate_fmu

from conftest import LOG, expect_error


@pytest.mark.parametrize("name", ["rotor_sense_1", "rotor_sense_2"])
def test_zero_rotor_sense_refused_at_initialization(new_slave, vr, log_categories, name):
    slave = new_slave("no_sense")
    slave.setupExperiment(startTime=0.0)
    # 0 lies within [min, max] = [-1, 1], so the call itself accepts it ...
    slave.setInteger([vr[name]], [0])
    slave.enterInitializationMode()
    # ... reads back as set (parameters need no model) ...
    assert slave.getInteger([vr[name]]) == [0]
    # ... and building the model refuses it, saying why: reading an output, and leaving
    # Initialization Mode.
    before = len(LOG)
    expect_error(lambda: slave.getReal([vr["depth"]]), "no_sense", log_categories)
    expect_error(slave.exitInitializationMode, "no_sense", log_categories)
    errors = [r for r in LOG[before:] if r.instance == "no_sense" and r.status == 3]
    assert any("sense" in r.message for r in errors), errors


@pytest.mark.parametrize("name", ["rotor_sense_1", "rotor_sense_2"])
def test_rotor_sense_outside_range_refused(new_slave, vr, log_categories, name):
    slave = new_slave("far_sense")
    slave.setupExperiment(startTime=0.0)
    for bad in (2, -2):
        expect_error(lambda: slave.setInteger([vr[name]], [bad]), "far_sense", log_categories)
    slave.enterInitializationMode()
    assert slave.getInteger([vr["rotor_sense_1"], vr["rotor_sense_2"]]) == [1, -1]


def test_blade_elements_outside_range_refused_and_value_kept(new_slave, vr, log_categories):
    slave = new_slave("elements")
    slave.setupExperiment(startTime=0.0)
    for bad in (4, 41):
        expect_error(lambda: slave.setInteger([vr["blade_elements"]], [bad]), "elements", log_categories)
    slave.enterInitializationMode()
    assert slave.getInteger([vr["blade_elements"]]) == [15]
    slave.exitInitializationMode()


def test_blade_elements_outside_range_keep_an_accepted_value(new_slave, vr, log_categories):
    slave = new_slave("elements_set")
    slave.setupExperiment(startTime=0.0)
    slave.setInteger([vr["blade_elements"]], [30])
    expect_error(lambda: slave.setInteger([vr["blade_elements"]], [41]), "elements_set", log_categories)
    slave.enterInitializationMode()
    assert slave.getInteger([vr["blade_elements"]]) == [30]


def test_rotor_parameters_fixed_after_initialization(new_slave, vr, log_categories):
    slave = new_slave("late_rotor")
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    for name, value in (("blade_elements", 20), ("rotor_sense_1", -1)):
        expect_error(lambda: slave.setInteger([vr[name]], [value]), "late_rotor", log_categories)
    assert slave.getInteger([vr["blade_elements"], vr["rotor_sense_1"]]) == [15, 1]


def test_blade_element_count_converged(fmu_path):
    """Doubling the blade elements from the default 15 to 30 changes the total power over the
    first minute at 1.6 m/s by well under 2 % (measured: about 0.2 %)."""
    power = {}
    for elements in (15, 30):
        r = simulate_fmu(
            str(fmu_path),
            stop_time=60.0,
            output_interval=1.0,
            start_values={"blade_elements": elements},
            output=["power"],
        )
        power[elements] = r["power"]
    print(f"\npower after 60 s: 15 elements {power[15][-1] / 1e3:.2f} kW, 30 elements {power[30][-1] / 1e3:.2f} kW")
    assert power[30][-1] == pytest.approx(power[15][-1], rel=0.02)
    assert max(abs(power[30] - power[15]) / power[15]) < 0.02
