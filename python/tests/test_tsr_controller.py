"""examples/tsr_controller.py: a Python master loop holds both rotors at a commanded tip-speed ratio
through the external generator ports, and the power follows the rotor's Cp curve.

The example's own runs, 300 s at 1.6 m/s from the static start with statistics over the last
100 s; `pytest -s` prints its table. The power peaks at ratio 8, the Cp peak of the rotor's BEM
(0.507, docs/physics.md), not near the internal law's 9.71: 7 % more power there (5 % in cp).
Ratio 7 gives about what 9.71 gives (cp 0.482 against 0.483), so that pair is not ordered here.
"""

import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "examples"))

import tsr_controller as example  # noqa: E402

DURATION = 300.0
RATIOS = (7.0, 8.0, 12.0)
# Worst deviation of either rotor's ratio from the command over the last 100 s: 0.015 % at ratio 7,
# the farthest from the start's 9.71, where the turbine's slow rise still changes the load.
HELD = 1e-3
# At the internal run's own ratio the loop's torque is K w^2 to within its integral, so the power
# is the internal run's: 2e-9 apart.
SAME_POWER = 1e-6


@pytest.fixture(scope="module")
def runs(fmu_path):
    """{commanded ratio: summary}, None for the internal law; and the internal run's ratio."""
    internal = example.summary(example.simulate(fmu_path, None, DURATION))
    own = sum(internal["ratio"]) / len(internal["ratio"])
    summaries = {None: internal}
    for ratio in RATIOS + (own,):
        summaries[ratio] = example.summary(example.simulate(fmu_path, ratio, DURATION), ratio)
    print(f"\n{DURATION:g} s at 1.6 m/s, means over the last {example.WINDOW:g} s, depth at the end:")
    print(example.HEADER)
    for ratio, s in summaries.items():
        example.report("internal K w^2" if ratio is None else f"ratio {ratio:.4g}", s)
    return summaries, own


def test_the_commanded_ratio_is_held(runs):
    summaries, _ = runs
    for ratio, s in summaries.items():
        if ratio is not None:
            assert s["ratio_deviation"] < HELD, (ratio, s)


def test_the_power_peaks_at_the_rotor_cp_peak(runs):
    summaries, own = runs
    peak = summaries[8.0]
    for ratio in (7.0, own, 12.0):
        assert peak["power"] > summaries[ratio]["power"], (ratio, summaries[ratio]["power"], peak["power"])
        assert peak["cp"][0] > summaries[ratio]["cp"][0], (ratio, summaries[ratio]["cp"], peak["cp"])
    assert summaries[own]["power"] > summaries[12.0]["power"]


def test_at_the_internal_ratio_the_loop_gives_the_internal_power(runs):
    summaries, own = runs
    assert own == pytest.approx(9.711, abs=1e-3)  # the law's ratio in docs/physics.md
    assert summaries[own]["power"] == pytest.approx(summaries[None]["power"], rel=SAME_POWER)
