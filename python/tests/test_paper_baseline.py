"""The seed paper's baseline and closed loop as regression tests. Calibrated constants: the trim volume and the rotors' depth
(docs/validation.md).

- Open loop, 50/50 fills, 1.6 m/s, no turbulence: settles at 75 +/- 5 m, |pitch| <= 1 deg, power
  per generator 314 kW +/- 10 % (Table 3, power read per generator), for the whole 20 minutes.
- Closed loop (PI depth controller, seed eq. 3 gains) at 1.6 m/s and TI 10 %: holds 75 +/- 5 m
  over the last 10 of 20 minutes, its fills moving."""

import math

import numpy as np
from fmpy import simulate_fmu

NAMES = ["depth", "pitch", "power_1", "power_2", "fill_fore_actual", "control_command"]


def test_open_loop_baseline_is_the_papers(fmu_path):
    r = simulate_fmu(str(fmu_path), stop_time=1200.0, output_interval=1.0, output=NAMES)
    depth, pitch = r["depth"], np.degrees(r["pitch"])
    print(f"baseline: depth {depth[0]:.2f} .. {depth[-1]:.2f} m, pitch {pitch[-1]:+.2f} deg, power_1 {r['power_1'][-1] / 1e3:.1f} kW")
    assert np.all(np.abs(depth - 75.0) <= 5.0)
    assert np.all(np.abs(pitch) <= 1.0)
    assert np.all(np.abs(r["power_1"] - 314e3) <= 0.1 * 314e3)
    assert np.allclose(r["power_1"], r["power_2"], rtol=1e-6)


def test_closed_loop_holds_75_m_in_turbulence(fmu_path):
    r = simulate_fmu(
        str(fmu_path),
        stop_time=1200.0,
        output_interval=1.0,
        start_values={"depth_control": True, "turbulence_intensity": 0.10},
        output=NAMES,
    )
    late = r["time"] >= 600.0
    depth, fill = r["depth"][late], r["fill_fore_actual"][late]
    print(
        f"closed loop, TI 10 %: depth {depth.mean():.2f} m (range {depth.min():.2f}..{depth.max():.2f}), "
        f"fill {fill.min():.3f}..{fill.max():.3f}, pitch {math.degrees(r['pitch'][late].mean()):+.2f} deg"
    )
    assert np.all(np.abs(depth - 75.0) <= 5.0)
    # The controller works for it: the fills move, and (pump_rate 0) they are its command at
    # every communication point, t = 0 included. Without the turbulence run-in (which the
    # controller spends at work too), t = 0 is the static start, whose 0.15 m below depth_ref
    # already asks for air (the static start itself is solved with the start fills, 0.5).
    assert fill.max() - fill.min() > 0.05
    assert np.array_equal(r["fill_fore_actual"], r["control_command"])
    at_start = simulate_fmu(
        str(fmu_path),
        stop_time=0.0,
        start_values={"depth_control": True, "turbulence_intensity": 0.10, "turbulence_run_in": 0.0},
        output=["fill_fore_actual"],
    )
    assert at_start["fill_fore_actual"][0] < 0.5
    # Open loop in the same turbulence, the turbine leaves the band.
    open_loop = simulate_fmu(
        str(fmu_path),
        stop_time=1200.0,
        output_interval=1.0,
        start_values={"turbulence_intensity": 0.10},
        output=["depth"],
    )
    drift = np.abs(open_loop["depth"][late] - 75.0).max()
    print(f"open loop, TI 10 %: largest |depth - 75| over the last 10 min {drift:.1f} m")
    assert drift > 5.0
