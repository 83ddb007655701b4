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

The water (`--water`). With `probes` (the default) MoorDyn's line sees the FMU's own water
through MoorDyn's external kinematics: each step, before either partner advances, the master
reads the points where MoorDyn wants the kinematics (the line's nodes where they are now, MoorDyn
axes), sets them as the FMU's flow probes (`probe_x_<k>`, `probe_y_<k>`, `probe_depth_<k>`, FMU
axes), reads the undisturbed water there at the present time (`probe_u_<k>`, `probe_v_<k>`,
`probe_w_<k>`: mean current, shear, turbulence and waves, direct feedthrough, so no step is
needed) and hands it to MoorDyn, which holds it over the step: the internal cable, too, samples
the water at its nodes once per step, at the step's start. Points that coincide are sampled once,
and more distinct points than the FMU's 21 probes are sampled in batches of 21 at the same
instant (the default line asks for 24 points, 22 distinct: two batches). The water's
acceleration (MoorDyn's Froude-Krylov term, which the internal cable does not have) is zero by
default, or with `--acceleration difference` the change of the sampled velocity over the last
step. With `uniform`, the earlier behaviour: MoorDyn's own steady current of 1.6 m/s along +x
(`moordyn/current_profile.txt`), without the FMU's turbulence, shear, direction or waves.

    .venv/bin/python examples/moordyn_coupling.py [--fmu PATH] [--stop 1200] [--step 0.1]
        [--ti 0.1] [--water probes|uniform] [--acceleration zero|difference]

prints depth, pitch and top tension after the run, next to the internal-cable run's, and the
agreement of the top tension over the run (`tension_agreement`).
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
WATER = ("probes", "uniform")
ACCELERATION = ("zero", "difference")
# MoorDyn's line starts from its own static solution, which leaves the current out (moordyn
# 2.7): held at the fairlead for this long [s] it settles under the current to 1e-6.
SETTLE = 120.0
# The start of the window of `tension_agreement` [s]: the first two minutes are left out.
AFTER = 120.0


class FlowProbes:
    """The FMU's flow probes as a sampler of its undisturbed water at any number of points at
    the FMU's present time: coincident points are sampled once, and more distinct points than
    probes are sampled in batches (the probes are direct feedthrough, so the batches see the
    same instant)."""

    def __init__(self, slave, vr):
        self.count = sum(1 for name in vr if name.startswith("probe_x_"))
        if self.count == 0 or "probe_u_0" not in vr:
            raise ValueError("this FMU has no flow probes (probe_x_0, probe_u_0): use --water uniform")
        self._slave = slave
        self._position = [vr[f"probe_{c}_{k}"] for k in range(self.count) for c in ("x", "y", "depth")]
        self._velocity = [vr[f"probe_{c}_{k}"] for k in range(self.count) for c in ("u", "v", "w")]
        self.batches = 0

    def sample(self, points) -> np.ndarray:
        """The water's velocity (x, y, down) [m/s] at `points` (rows of x, y, depth [m]), all
        in the FMU's earth frame."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        _, first, inverse = np.unique(
            np.round(points, 9), axis=0, return_index=True, return_inverse=True
        )
        distinct = points[first]
        velocity = np.empty_like(distinct)
        self.batches = 0
        for i in range(0, len(distinct), self.count):
            batch = distinct[i : i + self.count]
            n = 3 * len(batch)
            self._slave.setReal(self._position[:n], batch.ravel().tolist())
            velocity[i : i + len(batch)] = np.reshape(self._slave.getReal(self._velocity[:n]), (-1, 3))
            self.batches += 1
        return velocity[np.reshape(inverse, -1)]


def internal_run(fmu, stop, step, start_values):
    """The FMU with its own cable, from its static start: COMPARED and the time at every
    communication point (a NumPy structured array)."""
    return simulate_fmu(
        fmu,
        stop_time=stop,
        output_interval=step,
        output=COMPARED,
        start_values=start_values,
    )


def coupled_run(fmu, stop, step, start, start_values, water="probes", acceleration="zero"):
    """The FMU moored by MoorDyn, started at the internal run's start position `start` (x and
    depth) with `start_values`; returns a dict of arrays: "time" and COMPARED at every
    communication point, read with the line's force of that instant applied."""
    if water not in WATER:
        raise ValueError(f"water {water!r}: one of {WATER}")
    if acceleration not in ACCELERATION:
        raise ValueError(f"acceleration {acceleration!r}: one of {ACCELERATION}")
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
    try:
        slave.setupExperiment(startTime=0.0)
        slave.setBoolean([vr["internal_cable"]], [False])
        values = {"initial_x": start["x"], "initial_depth": start["depth"], **start_values}
        kind = {v.name: v.type for v in md.modelVariables}
        setters = {
            "Real": slave.setReal,
            "Integer": slave.setInteger,
            "Boolean": slave.setBoolean,
            "String": slave.setString,
        }
        for name, value in values.items():
            setters[kind[name]]([vr[name]], [value])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        external = water == "probes"
        probes = FlowProbes(slave, vr) if external else None
        cap = np.array(slave.getReal(refs(CAP)))
        rows = []
        with MoorDynLine(position=cap, external_water=external) as line:
            # Settled in the water of t = 0 (the FMU stays at t = 0 meanwhile), as the internal
            # cable's static start.
            force = line.settle(cap, SETTLE, step, water=probes.sample if external else None)
            steps = int(round(stop / step))
            previous = None
            for k in range(steps + 1):
                t = k * step
                slave.setReal(refs(FORCE), list(force))
                rows.append([t, *slave.getReal(refs(COMPARED))])
                if k == steps:
                    break
                cap = slave.getReal(refs(CAP))
                velocity = slave.getReal(refs(CAP_VELOCITY))
                if external:
                    # The water at the nodes' present positions at t, before the FMU steps on.
                    u = probes.sample(line.water_points())
                    a = None
                    if acceleration == "difference" and previous is not None:
                        a = (u - previous) / step
                    previous = u
                    line.set_water(u, a, SETTLE + t)
                slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
                force = line.step(cap, velocity, SETTLE + t, step)
        slave.terminate()
    finally:
        slave.freeInstance()
    rows = np.array(rows)
    return {name: rows[:, i] for i, name in enumerate(["time", *COMPARED])}


def runs(fmu, stop=1200.0, step=0.1, intensity=0.0, water="probes", acceleration="zero", start_values=None):
    """(internal, coupled) runs of `stop` seconds at turbulence intensity `intensity` (default
    seed) and further `start_values` (e.g. waves, another seed), the coupled one from the internal one's
    start: dicts of arrays, "time" and COMPARED."""
    # No turbulence run-in: the coupled turbine, whose cable is MoorDyn's, cannot have one, and
    # the two must start alike.
    start_values = {"turbulence_intensity": intensity, "turbulence_run_in": 0.0, **(start_values or {})}
    result = internal_run(str(fmu), stop, step, start_values)
    internal = {name: np.asarray(result[name], dtype=float) for name in ["time", *COMPARED]}
    begin = {n: float(internal[n][0]) for n in ("x", "depth")}
    coupled = coupled_run(str(fmu), stop, step, begin, start_values, water, acceleration)
    if len(internal["time"]) != len(coupled["time"]) or np.max(
        np.abs(internal["time"] - coupled["time"])
    ) > 1e-6 * step:
        raise RuntimeError("the internal and the coupled run have different communication points")
    return internal, coupled


def compare(fmu, stop=1200.0, step=0.1, intensity=0.0, water="probes"):
    """(internal, coupled) outputs of COMPARED after `stop` seconds at turbulence intensity
    `intensity`, MoorDyn's line in the water `water` (see the module's docstring)."""
    internal, coupled = runs(fmu, stop, step, intensity, water)
    return ({n: float(internal[n][-1]) for n in COMPARED}, {n: float(coupled[n][-1]) for n in COMPARED})


def tension_agreement(internal, coupled, after=AFTER):
    """How the coupled run's top tension T_md follows the internal cable's T_int at the same
    communication points t > `after`, each relative to mean(T_int):

    rms: sqrt(mean((T_md - T_int)^2)), the measure of agreement;
    offset: mean(T_md - T_int), its steady part;
    scatter: std(T_md - T_int), its fluctuating part (rms^2 = offset^2 + scatter^2);
    variation: std(T_int), how much the tension itself moves, for scale."""
    window = internal["time"] > after
    ti = internal["cable_tension_top"][window]
    tm = coupled["cable_tension_top"][window]
    d = tm - ti
    mean = float(np.mean(ti))
    return {
        "rms": float(np.sqrt(np.mean(d**2))) / mean,
        "offset": float(np.mean(d)) / mean,
        "scatter": float(np.std(d)) / mean,
        "variation": float(np.std(ti)) / mean,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", type=pathlib.Path, default=ROOT / "target/fmu/DualRotorOCT.fmu")
    parser.add_argument("--stop", type=float, default=1200.0)
    parser.add_argument("--step", type=float, default=0.1)
    parser.add_argument("--ti", type=float, default=0.0, help="turbulence intensity")
    parser.add_argument("--water", choices=WATER, default="probes", help="the water MoorDyn's line sees")
    parser.add_argument(
        "--acceleration", choices=ACCELERATION, default="zero", help="the water's acceleration given to MoorDyn"
    )
    args = parser.parse_args()
    internal, coupled = runs(args.fmu, args.stop, args.step, args.ti, args.water, args.acceleration)
    print(
        f"after {args.stop:.0f} s at 1.6 m/s, TI {args.ti}, communication step {args.step} s, "
        f"MoorDyn's water: {args.water}:"
    )
    print(f"{'':>18} {'internal cable':>15} {'MoorDyn':>15} {'difference':>11}")
    for name in COMPARED:
        a, b = internal[name][-1], coupled[name][-1]
        print(f"{name:>18} {a:>15.6g} {b:>15.6g} {(b - a) / abs(a) * 100:>10.3f} %")
    g = tension_agreement(internal, coupled)
    print(
        f"top tension over t > {AFTER:.0f} s, of the internal run's mean: RMS difference "
        f"{g['rms'] * 100:.3f} % (offset {g['offset'] * 100:+.3f} %, scatter {g['scatter'] * 100:.3f} %; "
        f"the tension's own standard deviation {g['variation'] * 100:.2f} %)"
    )


if __name__ == "__main__":
    main()
