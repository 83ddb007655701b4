"""Whole runs through FMPy: the default scenario and independence of the communication step."""

import math

from fmpy import simulate_fmu

from conftest import advance, initialize


def test_default_scenario_outputs_finite(fmu_path, model_description, outputs):
    stop = model_description.defaultExperiment.stopTime
    assert float(stop) == 1200.0
    result = simulate_fmu(str(fmu_path), stop_time=1200.0, output_interval=1.0)
    assert result["time"][-1] == 1200.0
    assert len(result) >= 1201
    for name in outputs:
        bad = [(t, v) for t, v in zip(result["time"], result[name]) if not math.isfinite(v)]
        assert bad == [], f"{name} is not finite at (time, value) {bad[:5]}"


def test_result_independent_of_communication_step(new_slave, vr, outputs, output_vrs):
    """Each communication step is split into equal sub-steps no longer than solver_step, so
    0.05 s (3 sub-steps of 1/60 s) and 1 s (50 of 0.02 s) differ only by the sub-step's
    truncation error: RK4 for the body, first order for what is held over a sub-step (the
    cable's nodes, the rotors' loads). From the static start that stays below 1e-5."""
    final = {}
    for h in (0.05, 1.0):
        slave = new_slave(f"step_{h}")
        initialize(slave, vr)
        advance(slave, 0.0, 120.0, h)
        final[h] = dict(zip(outputs, slave.getReal(output_vrs)))
    for name in outputs:
        fine, coarse = final[0.05][name], final[1.0][name]
        assert math.isfinite(fine) and math.isfinite(coarse), name
        assert abs(fine - coarse) <= max(1e-5 * abs(fine), 1e-5), f"{name}: {fine} (0.05 s) vs {coarse} (1 s)"
