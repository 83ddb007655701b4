"""Hold both rotors of the DualRotorOCT FMU at a commanded tip-speed ratio from a Python master
loop, and show what the ratio does to the power.

FMPy's low-level FMU2Slave API drives the turbine with generator_control = 2 (external): before
each 0.1 s step the loop reads the rotor speeds and the current at the hubs and sets the two
generator torques of examples/tsr_law.py, which the FMU holds over the step. A run on the FMU's
own K w^2 law comes first for comparison. python/tests/test_tsr_controller.py checks the numbers.

At 1.6 m/s, 300 s from the static start, means over the last 100 s: the internal law runs at ratio
9.71 for 627.5 kW; held at 7, 8, 9.7 and 12 the rotors give 638.7, 672.5, 628.0 and 521.2 kW, each
ratio within 0.02 %. The peak is at 8, the Cp peak of the rotor's BEM (docs/physics.md), not at
the law's design ratio 10.14: K w^2 gives away 5 % (cp 0.483 against 0.509), and 7 is as good as
9.7 (cp 0.482). The ratio also sets the thrust, and the moored turbine takes tens of minutes to
find its new depth (75 -> 58 m in 300 s at ratio 7, -> 89 m at 12), moving against or with the
current on the way. That changes the rotors' inflow by up to 1 % and the power by up to 3 %, and
sets the FMU's tip_speed_ratio (over the inflow relative to the moving rotor) apart from the ratio
held (over the current at the hub); cp, taken over the relative inflow, does not carry it.

Run: .venv/bin/python examples/tsr_controller.py [--ratios 7 8 9.7 12] [--duration 300] [--fmu PATH]
"""

import argparse
import pathlib
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from tsr_law import TIP_RADIUS, TipSpeedRatioLaw

ROOT = pathlib.Path(__file__).resolve().parents[1]
FMU_PATH = ROOT / "target" / "fmu" / "DualRotorOCT.fmu"
# The communication step: the FMU's default solver_step, so at these currents one RK4 step each.
STEP = 0.1  # s
# The statistics cover the last 100 s; the law settles a change of ratio within 0.1 % in 20 s.
WINDOW = 100.0  # s
ROTORS = (1, 2)
EXTERNAL = 2  # generator_control: the generator_torque_<i> inputs set the torques
RECORDED = ["power", "depth"] + [
    f"{name}_{i}" for name in ("power", "rotor_speed", "hub_flow_speed", "tip_speed_ratio", "cp") for i in ROTORS
]


def simulate(fmu_path, ratio, duration, step=STEP):
    """Runs the turbine for `duration` seconds from its static start: with `ratio` None on its
    internal K w^2 law, else with both rotors held at that tip-speed ratio by the loop.

    Returns {name: array} of RECORDED after each step, with "time" the step's end.
    """
    model_description = read_model_description(str(fmu_path))
    vr = {v.name: v.valueReference for v in model_description.modelVariables}
    unzipdir = extract(str(fmu_path))
    slave = FMU2Slave(
        guid=model_description.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=model_description.coSimulation.modelIdentifier,
        instanceName="turbine",
    )
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0, stopTime=duration)
        if ratio is not None:
            slave.setInteger([vr["generator_control"]], [EXTERNAL])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        laws = [TipSpeedRatioLaw(ratio) for _ in ROTORS] if ratio is not None else []
        recorded = [vr[name] for name in RECORDED]
        torques = [vr[f"generator_torque_{i}"] for i in ROTORS]
        speeds = [RECORDED.index(f"rotor_speed_{i}") for i in ROTORS]
        flows = [RECORDED.index(f"hub_flow_speed_{i}") for i in ROTORS]
        row = slave.getReal(recorded)
        rows = []
        for k in range(round(duration / step)):
            if laws:
                slave.setReal(torques, [law.torque(row[w], row[u], step) for law, w, u in zip(laws, speeds, flows)])
            slave.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
            row = slave.getReal(recorded)
            rows.append(row)
        slave.terminate()
    finally:
        if slave.component:
            slave.freeInstance()
        else:
            slave.freeLibrary()
        shutil.rmtree(unzipdir, ignore_errors=True)
    values = np.array(rows)
    result = {name: values[:, j] for j, name in enumerate(RECORDED)}
    result["time"] = step * np.arange(1, len(rows) + 1)
    return result


def held_ratio(result, rotor):
    """The tip-speed ratio the law holds: rotor speed times R over the current at the hub."""
    return result[f"rotor_speed_{rotor}"] * TIP_RADIUS / result[f"hub_flow_speed_{rotor}"]


def summary(result, ratio=None, window=WINDOW):
    """Means over the last `window` seconds, and the worst relative deviation of either rotor's
    ratio from `ratio` (from its own mean when None)."""
    last = result["time"] > result["time"][-1] - window + 1e-9
    held = [held_ratio(result, i)[last] for i in ROTORS]
    return {
        "power": float(result["power"][last].mean()),
        "ratio": [float(r.mean()) for r in held],
        "ratio_deviation": max(
            float(np.abs(r / (ratio if ratio is not None else r.mean()) - 1.0).max()) for r in held
        ),
        "fmu_ratio": [float(result[f"tip_speed_ratio_{i}"][last].mean()) for i in ROTORS],
        "cp": [float(result[f"cp_{i}"][last].mean()) for i in ROTORS],
        "depth": float(result["depth"][-1]),
    }


HEADER = "  {:<16} {:>10} {:>17} {:>10} {:>17} {:>15} {:>9}".format(
    "", "power [kW]", "w R / U_hub 1, 2", "worst dev.", "tip_speed_ratio", "cp 1, 2", "depth [m]"
)


def pair(values, digits):
    return ", ".join(f"{v:.{digits}f}" for v in values)


def report(label, s):
    """One row of a summary under HEADER."""
    print(
        f"  {label:<16} {s['power'] / 1e3:10.1f} {pair(s['ratio'], 3):>17} {100.0 * s['ratio_deviation']:9.3f}% "
        f"{pair(s['fmu_ratio'], 3):>17} {pair(s['cp'], 4):>15} {s['depth']:9.1f}"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--ratios", type=float, nargs="+", default=[7.0, 8.0, 9.7, 12.0], help="commanded tip-speed ratios"
    )
    parser.add_argument("--duration", type=float, default=300.0, help="simulated time of each run [s]")
    parser.add_argument("--fmu", type=pathlib.Path, default=FMU_PATH)
    args = parser.parse_args()
    if not args.fmu.is_file():
        raise SystemExit(f"{args.fmu} is missing: run `cargo xtask fmu` first")
    print(f"{args.duration:g} s at the default 1.6 m/s, means over the last {WINDOW:g} s, depth at the end:")
    print(HEADER)
    report("internal K w^2", summary(simulate(args.fmu, None, args.duration)))
    for ratio in args.ratios:
        report(f"ratio {ratio:g}", summary(simulate(args.fmu, ratio, args.duration), ratio))


if __name__ == "__main__":
    main()
