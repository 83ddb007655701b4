"""Power of the two rotors at constant current: 1.0, 1.6 and 2.2 m/s from the default static start
(50/50), values after 300 s.

The seed paper gives per-generator powers of about 100 kW at 1.0 m/s, 314 kW at 1.6 m/s and about
900 kW at 2.2 m/s; `pytest -s` prints the model's for comparison. What is asserted here are the
model's own relations: power rises with the current, the total is the sum of the generators, each
rotor's power coefficient lies between 0.3 and Betz's 16/27, the counter-rotating pair is
symmetric, the generator torque law K w^2 holds the tip-speed ratio fixed, and each generator
delivers 0.98 of its shaft power."""

import math

import pytest
from fmpy import simulate_fmu

FLOWS = (1.0, 1.6, 2.2)
STOP_TIME = 300.0
BETZ = 16.0 / 27.0
EFFICIENCY = 0.98
PER_ROTOR = (
    "power",
    "cp",
    "ct",
    "tip_speed_ratio",
    "thrust",
    "rotor_speed",
    "generator_torque_actual",
    "rotor_torque",
)
OUTPUTS = ["power"] + [f"{name}_{i}" for name in PER_ROTOR for i in (1, 2)]


@pytest.fixture(scope="module")
def final(fmu_path):
    """{flow: {output: value at STOP_TIME}}, each flow simulated once for the module."""
    values = {}
    for flow in FLOWS:
        r = simulate_fmu(
            str(fmu_path),
            stop_time=STOP_TIME,
            output_interval=1.0,
            start_values={"flow_speed": flow},
            output=OUTPUTS,
        )
        values[flow] = {name: float(r[name][-1]) for name in OUTPUTS}
    print(f"\npower at constant current, t = {STOP_TIME:g} s (seed paper per generator: ~100, 314, ~900 kW):")
    for flow, v in values.items():
        rpm = 60.0 / (2.0 * math.pi)
        print(
            f"  {flow:.1f} m/s: power {v['power'] / 1e3:7.1f} kW = {v['power_1'] / 1e3:6.1f} + {v['power_2'] / 1e3:6.1f} kW, "
            f"cp {v['cp_1']:.4f}/{v['cp_2']:.4f}, ct {v['ct_1']:.4f}/{v['ct_2']:.4f}, "
            f"TSR {v['tip_speed_ratio_1']:.3f}/{v['tip_speed_ratio_2']:.3f}, "
            f"thrust {v['thrust_1'] / 1e3:.1f}/{v['thrust_2'] / 1e3:.1f} kN, "
            f"speed {v['rotor_speed_1'] * rpm:.2f}/{v['rotor_speed_2'] * rpm:.2f} rpm"
        )
    return values


def test_power_rises_with_the_current(final):
    powers = [final[flow]["power"] for flow in FLOWS]
    assert all(p > 0.0 for p in powers), powers
    assert all(a < b for a, b in zip(powers, powers[1:])), powers


@pytest.mark.parametrize("flow", FLOWS)
def test_total_is_the_sum_of_the_generators(final, flow):
    v = final[flow]
    assert v["power"] == pytest.approx(v["power_1"] + v["power_2"], rel=1e-9)


@pytest.mark.parametrize("flow", FLOWS)
@pytest.mark.parametrize("rotor", (1, 2))
def test_power_coefficient_below_betz(final, flow, rotor):
    cp = final[flow][f"cp_{rotor}"]
    assert 0.3 < cp < BETZ, cp


@pytest.mark.parametrize("flow", FLOWS)
def test_counter_rotating_pair_is_symmetric(final, flow):
    v = final[flow]
    assert v["power_1"] == pytest.approx(v["power_2"], rel=0.02)
    assert v["thrust_1"] == pytest.approx(v["thrust_2"], rel=0.02)
    assert v["rotor_speed_1"] == pytest.approx(v["rotor_speed_2"], rel=0.02)
    assert v["rotor_speed_1"] > 0.0 and v["rotor_speed_2"] > 0.0


def test_torque_law_holds_the_tip_speed_ratio(final):
    """The generator torque K w^2 balances the rotor's torque at one tip-speed ratio (about 9.7),
    whatever the current."""
    ratios = [final[flow][f"tip_speed_ratio_{rotor}"] for flow in FLOWS for rotor in (1, 2)]
    assert max(ratios) < 1.03 * min(ratios), ratios
    assert 9.0 < min(ratios) and max(ratios) < 10.5, ratios


@pytest.mark.parametrize("flow", FLOWS)
@pytest.mark.parametrize("rotor", (1, 2))
def test_generator_delivers_its_efficiency_of_the_shaft_power(final, flow, rotor):
    v = final[flow]
    shaft = v[f"generator_torque_actual_{rotor}"] * v[f"rotor_speed_{rotor}"]
    assert v[f"power_{rotor}"] == pytest.approx(EFFICIENCY * shaft, rel=1e-9)
