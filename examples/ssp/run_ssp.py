"""Run the SSP of examples/ssp/build_ssp.py with two SSP importers from PyPI and print what the
controller held, next to the master loop of examples/tsr_controller.py.

- libcosim (the Open Simulation Platform's, through libcosimpy) reads the whole SSP: components,
  connections, the parameter bindings and the OSP annotation's fixed step. Before the first step
  it passes the turbine's start outputs to the controller, so the torque is right from t = 0.
- FMPy's simulate_ssp reads the structure and the connections, but it parses the SSD's parameter
  bindings without applying them (only its parameter_set argument reaches the FMUs), so the
  bindings are handed back to it here; it starts every connector at 0 and reads no output before
  the first step, so the turbine's first two steps run at zero generator torque (the rotors speed
  up to a ratio of 11 before the law brings them back); and it steps while its summed time is
  below stop_time, which rounding makes one step more than stop_time / step.

Both step the FMUs as a fixed-step Jacobi master: all FMUs step, then the outputs move to the
inputs, so the controller's torque reaches the turbine one step later than in the master loop.

Run: .venv/bin/python examples/ssp/run_ssp.py [--ratio 8] [--stop-time 120] [--fmu PATH]
"""

import argparse
import pathlib

import numpy as np
from build_ssp import SSP_PATH, STOP_TIME, build
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from tsr_controller import FMU_PATH, HEADER, RECORDED, STEP, report, simulate, summary
from tsr_law import PEAK_RATIO


def bound_parameters(ssp):
    """The SSD's parameter bindings as the one ParameterSet FMPy applies, each name prefixed with
    its component's, as simulate_ssp matches them."""
    bound = ParameterSet(name="bindings")
    for element in read_ssd(str(ssp)).system.elements:
        for binding in element.parameterBindings:
            for parameter_set in binding.parameterValues:
                for p in parameter_set.parameters:
                    bound.parameters.append(Parameter(name=f"{element.name}.{p.name}", type=p.type, value=p.value))
    return bound


def as_result(names, rows):
    """{name: array after each step} with "time" the step's end, as the master loop returns."""
    values = np.array(rows)
    result = {name: values[:, j] for j, name in enumerate(names)}
    result["time"] = STEP * np.arange(1, len(rows) + 1)
    return result


def run_fmpy(ssp, stop_time=STOP_TIME):
    """The turbine's RECORDED outputs after each step of FMPy's SSP run."""
    # Half a step short: simulate_ssp steps while its summed time is below stop_time.
    r = simulate_ssp(str(ssp), stop_time=stop_time - 0.5 * STEP, step_size=STEP, parameter_set=bound_parameters(ssp))
    # Each row holds the values after its step, under the step's start time: as_result retimes it.
    return as_result(RECORDED, np.column_stack([r[f"turbine.{name}"] for name in RECORDED]))


def run_libcosim(ssp, stop_time=STOP_TIME):
    """The same from libcosim, which takes the step from the SSD's OSP annotation."""
    execution = CosimExecution.from_ssp_file(str(ssp))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    turbine = execution.slave_index_from_instance_name("turbine")
    references = {v.name.decode(): v.reference for v in execution.slave_variables(turbine)}
    recorded = [references[name] for name in RECORDED]
    rows = []
    for _ in range(round(stop_time / STEP)):
        assert execution.step(), "libcosim failed a step"
        rows.append(observer.last_real_values(slave_index=turbine, variable_references=recorded))
    return as_result(RECORDED, rows)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ratio", type=float, default=PEAK_RATIO, help="commanded tip-speed ratio")
    parser.add_argument("--stop-time", type=float, default=STOP_TIME)
    parser.add_argument("--fmu", type=pathlib.Path, default=FMU_PATH)
    args = parser.parse_args()
    if not args.fmu.is_file():
        raise SystemExit(f"{args.fmu} is missing: run `cargo xtask fmu` first")
    log_output_level(CosimLogLevel.WARNING)
    ssp = build(args.ratio, args.fmu, SSP_PATH)
    window = args.stop_time / 2.0
    print(f"{ssp}: ratio {args.ratio:g}, {args.stop_time:g} s, means over the last {window:g} s, depth at the end:")
    print(HEADER)
    report("master loop", summary(simulate(args.fmu, args.ratio, args.stop_time), args.ratio, window))
    report("SSP, libcosim", summary(run_libcosim(ssp, args.stop_time), args.ratio, window))
    report("SSP, FMPy", summary(run_fmpy(ssp, args.stop_time), args.ratio, window))


if __name__ == "__main__":
    main()
