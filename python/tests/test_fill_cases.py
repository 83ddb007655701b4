"""The open-loop ballast cases of the seed paper's Table 3 (Mokari, VanZwieten, Tang, Sninsky):
at 1.6 m/s the turbine starts from the static equilibrium at 50/50 (fore/aft fill), the fill
commands step at 120 s (pump_rate 0: the chambers follow at once) and the run lasts 15 min.

Against the 50/50 run, the directions of Table 3:
- both chambers full, (100, 100): heavier, the turbine sinks (ends deeper);
- both empty, (0, 0): lighter, it rises (ends shallower);
- fore-heavy, (75, 25): it noses down (ends with a lower pitch);
- aft-heavy, (25, 75): it noses up (ends with a higher pitch).

The margins, 10 m of depth and 3 degrees of pitch, are far above what the 50/50 run drifts (it
must stay within 0.5 m and 0.5 degrees of its static start) and well below the differences the
model gives (`pytest -s` prints them: 70–100 m of depth, 7 to 10 degrees of pitch)."""

import math

import numpy as np
import pytest
from fmpy import simulate_fmu

FLOW = 1.6
STEP_TIME = 120.0
STOP_TIME = 900.0
CASES = [(0.5, 0.5), (1.0, 1.0), (0.0, 0.0), (0.75, 0.25), (0.25, 0.75)]
OUTPUTS = ["depth", "pitch", "fill_fore_actual", "fill_aft_actual"]
DEPTH_MARGIN = 10.0  # m
PITCH_MARGIN = math.radians(3.0)


def fill_step(fore, aft):
    """The inputs: FLOW throughout, fills 50/50 until STEP_TIME, then (fore, aft). The repeated
    time point makes FMPy apply a step there instead of interpolating from t = 0."""
    rows = [(0.0, FLOW, 0.5, 0.5), (STEP_TIME, FLOW, 0.5, 0.5), (STEP_TIME, FLOW, fore, aft)]
    names = ("time", "flow_speed", "fill_fore", "fill_aft")
    return np.array(rows, dtype=[(name, np.float64) for name in names])


@pytest.fixture(scope="module")
def runs(fmu_path):
    """Each case simulated once for the whole module: {(fore, aft): result}."""
    results = {}
    for fore, aft in CASES:
        results[(fore, aft)] = simulate_fmu(
            str(fmu_path),
            stop_time=STOP_TIME,
            output_interval=1.0,
            input=fill_step(fore, aft),
            output=OUTPUTS,
        )
    print(f"\nfill cases at {FLOW} m/s, fills stepped at {STEP_TIME:g} s, values at {STOP_TIME:g} s:")
    for (fore, aft), r in results.items():
        print(
            f"  ({fore * 100:3.0f}, {aft * 100:3.0f}): depth {r['depth'][-1]:7.2f} m, "
            f"pitch {math.degrees(r['pitch'][-1]):+7.2f} deg"
        )
    return results


def final(result, name):
    return float(result[name][-1])


@pytest.mark.parametrize("fore, aft", CASES[1:], ids=lambda v: f"{v * 100:.0f}")
def test_fills_step_at_120_s(runs, fore, aft):
    r = runs[(fore, aft)]
    before = r["time"] < STEP_TIME
    assert np.all(r["fill_fore_actual"][before] == 0.5) and np.all(r["fill_aft_actual"][before] == 0.5)
    assert final(r, "fill_fore_actual") == pytest.approx(fore, abs=1e-12)
    assert final(r, "fill_aft_actual") == pytest.approx(aft, abs=1e-12)


def test_50_50_stays_at_its_static_start(runs):
    r = runs[(0.5, 0.5)]
    assert np.max(np.abs(r["depth"] - r["depth"][0])) < 0.5
    assert np.max(np.abs(r["pitch"] - r["pitch"][0])) < math.radians(0.5)


def test_both_full_sinks(runs):
    base, full = runs[(0.5, 0.5)], runs[(1.0, 1.0)]
    assert final(full, "depth") > final(base, "depth") + DEPTH_MARGIN


def test_both_empty_rises(runs):
    base, empty = runs[(0.5, 0.5)], runs[(0.0, 0.0)]
    assert final(empty, "depth") < final(base, "depth") - DEPTH_MARGIN


def test_fore_heavy_noses_down(runs):
    base, fore_heavy = runs[(0.5, 0.5)], runs[(0.75, 0.25)]
    assert final(fore_heavy, "pitch") < final(base, "pitch") - PITCH_MARGIN


def test_aft_heavy_noses_up(runs):
    base, aft_heavy = runs[(0.5, 0.5)], runs[(0.25, 0.75)]
    assert final(aft_heavy, "pitch") > final(base, "pitch") + PITCH_MARGIN
