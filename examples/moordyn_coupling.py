"""The DualRotorOCT FMU moored by MoorDyn instead of its internal cable: an FMPy master loop.

The FMU runs with `internal_cable` false: each communication step the master reads the cable
attachment point's position and velocity (`cap_*` outputs), advances a MoorDyn line with the
internal cable's properties (`moordyn/oct_cable.txt`) over the same step, and feeds the line's
force back through `cable_force_x`, `cable_force_y`, `cable_force_down`. Both partners advance
from the states at the step's start (a Jacobi, first-order explicit coupling): the body holds
the line's force at the start of the step over the step.

The communication step: the cable's axial stiffness EA/L of 6.4e5 N/m against the body's
2.4e5 kg (more with its added mass) gives a taut-line surge period of 3.8 s or more; an
explicit coupling needs steps well below it. 0.1 s, the FMU's default, resolves it 38 times.

    .venv/bin/python examples/moordyn_coupling.py [--fmu PATH] [--stop 1200] [--step 0.1]

prints depth, pitch and top tension after the run, next to the internal-cable run's.
"""

import argparse
import pathlib

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

from moordyn_line import MoorDynLine

ROOT = pathlib.Path(__file__).resolve().parents[1]
COMPARED = ["depth", "pitch", "x", "cable_tension_top", "power"]
CAP = ["cap_x", "cap_y", "cap_depth"]
CAP_VELOCITY = ["cap_vx", "cap_vy", "cap_vdown"]
FORCE = ["cable_force_x", "cable_force_y", "cable_force_down"]
# MoorDyn's line starts from its own static solution, which leaves the current out (moordyn
# 2.7): held at the fairlead for this long [s] it settles under the current to 1e-6.
SETTLE = 120.0


def internal_run(fmu, stop, step, intensity):
    """The FMU with its own cable, from its static start: the start and end rows."""
    result = simulate_fmu(
        fmu,
        stop_time=stop,
        output_interval=step,
        output=COMPARED,
        start_values={"turbulence_intensity": intensity},
    )
    return result[0], result[-1]


def coupled_run(fmu, stop, step, start, intensity):
    """The FMU moored by MoorDyn, started at the internal run's start position `start`; returns
    the outputs of COMPARED at the end."""
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    refs = lambda names: [vr[n] for n in names]  # noqa: E731
    slave = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(fmu),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="moordyn_coupled",
    )
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.setBoolean([vr["internal_cable"]], [False])
    slave.setReal(
        refs(["initial_x", "initial_depth", "turbulence_intensity"]),
        [start["x"], start["depth"], intensity],
    )
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    cap = np.array(slave.getReal(refs(CAP)))
    with MoorDynLine(position=cap) as line:
        force = line.settle(cap, SETTLE, step)
        steps = int(round(stop / step))
        for k in range(steps):
            t = k * step
            cap = slave.getReal(refs(CAP))
            velocity = slave.getReal(refs(CAP_VELOCITY))
            slave.setReal(refs(FORCE), list(force))
            slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            force = line.step(cap, velocity, SETTLE + t, step)
    end = dict(zip(COMPARED, slave.getReal(refs(COMPARED))))
    slave.terminate()
    slave.freeInstance()
    return end


def compare(fmu, stop=1200.0, step=0.1, intensity=0.0):
    """(internal, coupled) outputs of COMPARED after `stop` seconds at turbulence intensity
    `intensity` (MoorDyn's line sees the mean current only)."""
    start, internal = internal_run(str(fmu), stop, step, intensity)
    begin = {n: float(start[n]) for n in ("x", "depth")}
    coupled = coupled_run(str(fmu), stop, step, begin, intensity)
    return {n: float(internal[n]) for n in COMPARED}, coupled


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", type=pathlib.Path, default=ROOT / "target/fmu/DualRotorOCT.fmu")
    parser.add_argument("--stop", type=float, default=1200.0)
    parser.add_argument("--step", type=float, default=0.1)
    parser.add_argument("--ti", type=float, default=0.0, help="turbulence intensity")
    args = parser.parse_args()
    internal, coupled = compare(args.fmu, args.stop, args.step, args.ti)
    print(f"after {args.stop:.0f} s at 1.6 m/s, TI {args.ti}, communication step {args.step} s:")
    print(f"{'':>18} {'internal cable':>15} {'MoorDyn':>15} {'difference':>11}")
    for name in COMPARED:
        a, b = internal[name], coupled[name]
        print(f"{name:>18} {a:>15.6g} {b:>15.6g} {(b - a) / abs(a) * 100:>10.3f} %")


if __name__ == "__main__":
    main()
