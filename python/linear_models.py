"""The linear models of `cargo xtask linearize` read and checked: modes, the depth loop, steps.

Run by `cargo xtask linearize --report` (or `.venv/bin/python python/linear_models.py --fmu
target/fmu/DualRotorOCT.fmu`): makes the two linear models of the default start (generator
torques external, and the internal torque law), and prints the Markdown of
docs/linear_models.md's tables:

- the modes, by participation, with their periods and damping ratios;
- the paper's PI depth controller (Kp 150 %/m, Ki 1e-6 %/(m s) on the air fill of both
  chambers) closed on the model from both fills to depth: gain and phase margins, crossover,
  closed-loop poles (python-control);
- a small step of each input, the linear model's response against the FMU's from the same
  equilibrium (FMPy).

The test (python/tests/test_linearize.py) uses the same functions.
"""

import argparse
import json
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import scipy.io
import scipy.linalg

ROOT = pathlib.Path(__file__).resolve().parents[1]

# The steps of each input: small against the operating point, large against the FMU's rounding.
# The rotors leave the linear range soon (docs/linear_models.md): a blade pitch step of 1e-3 rad
# already ends 14 % off the linear depth change at 600 s, one of 1e-2 rad reverses it, and a
# torque step of 1 % ends 22 % off; the steps here are where the model holds.
STEPS = {
    "flow_speed": 0.01,
    "fill_fore": 0.02,
    "fill_aft": 0.02,
    "fills": 0.02,  # both fills at once: the depth controller's input
    "generator_torque_1": 0.001,  # times the operating torque
    "generator_torque_2": 0.001,
    "blade_pitch_1": 1e-4,
    "blade_pitch_2": 1e-4,
}
WATCHED = ["depth", "pitch", "power", "cable_tension_top", "x", "rotor_speed_1"]


def linearize(out_dir, *start_values):
    """Runs `cargo xtask linearize` with the start values into out_dir; returns the model."""
    cargo = os.environ.get("CARGO") or shutil.which("cargo")
    if cargo is None:
        raise RuntimeError("cargo is needed to run `cargo xtask linearize`")
    subprocess.run(
        [cargo, "xtask", "linearize", *start_values, "--out", str(out_dir)],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
        timeout=1800,
    )
    return load(pathlib.Path(out_dir) / "linear_model.json")


def load(path):
    with open(path) as f:
        m = json.load(f)
    for k in "ABCD":
        m[k] = np.array(m[k], dtype=float).reshape(len(m["states" if k in "AB" else "outputs"]), -1)
    m["eigenvalues"] = np.array([complex(re, im) for re, im in m["eigenvalues"]])
    return m


def load_mat(path):
    return scipy.io.loadmat(path, simplify_cells=True)


def input_step(model, name):
    """The deviation of the inputs for the step `name` (see STEPS)."""
    du = np.zeros(len(model["inputs"]))
    size = STEPS[name]
    if name == "fills":
        du[model["inputs"].index("fill_fore")] = size
        du[model["inputs"].index("fill_aft")] = size
    elif name.startswith("generator_torque"):
        du[model["inputs"].index(name)] = size * model["operating_point"]["inputs"][name]
    else:
        du[model["inputs"].index(name)] = size
    return du


def linear_step(model, du, times):
    """The outputs' deviations at `times` (equally spaced from 0) after the input step du.

    Exact for a step held from t = 0: x(t + h) = e^{Ah} x(t) + ∫_0^h e^{As} ds B du, from the
    exponential of the augmented matrix."""
    a, b, c, d = model["A"], model["B"], model["C"], model["D"]
    n = a.shape[0]
    h = times[1] - times[0]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n] = a
    aug[:n, n] = b @ du
    e = scipy.linalg.expm(aug * h)
    x = np.zeros(n + 1)
    x[n] = 1.0
    rows = [c @ x[:n] + d @ du]
    for _ in times[1:]:
        x = e @ x
        rows.append(c @ x[:n] + d @ du)
    return np.array(rows)


def fmu_start_values(model):
    """The start values that give the model's operating point in the FMU."""
    values = {name: value for name, value in model["parameters"].items() if value == value}
    values.update(model["operating_point"]["inputs"])
    return values


def fmu_step(fmu_path, model, du, times, names):
    """The FMU's outputs `names` at `times` (from 0, equally spaced) after the step du at t = 0,
    from the static start of the model's start values, as deviations from their start values."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    kind = {v.name: v.type for v in md.modelVariables}
    unzipdir = extract(str(fmu_path))
    slave = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="linear_check",
    )
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        for name, value in fmu_start_values(model).items():
            if kind[name] == "Real":
                slave.setReal([vr[name]], [value])
            elif kind[name] == "Integer":
                slave.setInteger([vr[name]], [int(value)])
            else:
                slave.setBoolean([vr[name]], [bool(value)])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        out = [vr[n] for n in names]
        start = np.array(slave.getReal(out))
        u0 = np.array([model["operating_point"]["inputs"][n] for n in model["inputs"]])
        slave.setReal([vr[n] for n in model["inputs"]], list(u0 + du))
        rows = [np.array(slave.getReal(out)) - start]
        h = times[1] - times[0]
        for i in range(1, len(times)):
            slave.doStep(currentCommunicationPoint=times[0] + (i - 1) * h, communicationStepSize=h)
            rows.append(np.array(slave.getReal(out)) - start)
        slave.terminate()
    finally:
        slave.freeInstance()
        shutil.rmtree(unzipdir, ignore_errors=True)
    return np.array(rows)


def depth_loop(model, kp=1.5, ki=1e-8):
    """The paper's PI depth controller closed on the model from both fills to depth.

    The controller sets both chambers' water fill to 1 − (Kp·e + Ki·∫e dt), e = depth − depth_ref
    (src/physics/controller.rs), so on deviations δfill = −(Kp + Ki/s)·δdepth: with the plant
    G(s) from the common fill to depth (positive: water sinks the turbine), the loop gain is
    L(s) = (Kp + Ki/s)·G(s) under negative feedback. Returns margins and closed-loop poles."""
    import control

    i_depth = model["outputs"].index("depth")
    b = model["B"][:, model["inputs"].index("fill_fore")] + model["B"][:, model["inputs"].index("fill_aft")]
    d = model["D"][i_depth, model["inputs"].index("fill_fore")] + model["D"][i_depth, model["inputs"].index("fill_aft")]
    plant = control.ss(model["A"], b[:, None], model["C"][i_depth : i_depth + 1, :], [[d]])
    pi = control.ss([[0.0]], [[1.0]], [[ki]], [[kp]])
    loop = control.series(pi, plant)
    # Margins from the frequency response on a dense grid: the 490-state loop's transfer
    # function polynomials overflow. The plant's response through A's eigendecomposition,
    # G(jw) = C·V·(jw − Λ)⁻¹·V⁻¹·b + d, costs O(n) a frequency.
    omega = np.logspace(-6, 2, 20000)
    lam, v = np.linalg.eig(model["A"])
    cv = model["C"][i_depth, :] @ v
    vb = np.linalg.solve(v, b)
    g = np.array([np.sum(cv * vb / (1j * w - lam)) for w in omega]) + d
    response = (kp + ki / (1j * omega)) * g
    gm, pm, _, wcg, wcp, _ = control.stability_margins(control.frd(response, omega))
    closed = control.feedback(loop, 1)
    poles = np.linalg.eigvals(closed.A)
    dc = control.dcgain(plant)
    return {
        "plant_dc_gain": float(np.real(dc)),
        "gain_margin": gm,
        "phase_margin": pm,
        "phase_crossover": wcg,
        "gain_crossover": wcp,
        "poles": poles,
    }


def modes_table(model, limit=40):
    """Markdown rows of the modes not of the wakes alone, slowest first."""
    rows = []
    for m in model["modes"]:
        parts = m["participation"]
        if parts.get("wake", 0) > 0.9:
            continue
        re, im = m["eigenvalue"]
        period = f"{m['period']:.1f}" if m["period"] else "–"
        tau = f"{m['time_constant']:.2f}"
        what = ", ".join(f"{k} {100 * v:.0f} %" for k, v in sorted(parts.items(), key=lambda kv: -kv[1]))
        rows.append(f"| {re:.4f} | {im:.4f} | {period} | {m['damping_ratio']:.3f} | {tau} | {what} |")
        if len(rows) >= limit:
            break
    wake = [m["eigenvalue"][0] for m in model["modes"] if m["participation"].get("wake", 0) > 0.9]
    head = "| Re λ [1/s] | Im λ [rad/s] | period [s] | damping ratio | time constant [s] | participation |\n| ---: | ---: | ---: | ---: | ---: | --- |"
    tail = f"\n\nand {len(wake)} modes of the wakes alone, real parts {min(wake):.3f} to {max(wake):.3f} 1/s"
    return head + "\n" + "\n".join(rows) + tail


def step_table(fmu_path, model, names=WATCHED, stop=600.0, h=1.0, steps=None):
    times = np.arange(0.0, stop + h / 2, h)
    lines = []
    for step in steps or STEPS:
        du = input_step(model, step)
        lin = linear_step(model, du, times)[:, [model["outputs"].index(n) for n in names]]
        fmu = fmu_step(fmu_path, model, du, times, names)
        for k, n in enumerate(names):
            at = [int(round(t / h)) for t in (10.0, 60.0, stop)]
            cells = " | ".join(f"{fmu[i, k]:.4g} / {lin[i, k]:.4g}" for i in at)
            scale = np.max(np.abs(fmu[:, k]))
            worst = np.max(np.abs(fmu[:, k] - lin[:, k])) / scale if scale > 0 else 0.0
            lines.append(f"| {step} ({STEPS[step]:g}) | {n} | {cells} | {100 * worst:.1f} % |")
    head = "| step | output | 10 s: FMU / linear | 60 s | 600 s | largest gap, of the largest change |\n| --- | --- | ---: | ---: | ---: | ---: |"
    return head + "\n" + "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", required=True)
    parser.add_argument("--out", default=str(ROOT / "target" / "linear_models"))
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    external = linearize(out / "external")
    internal = linearize(out / "internal", "generator_control=1")
    print("## Modes, generator torques external (the default linear model)\n")
    print(modes_table(external))
    print("\n## Modes, the internal torque law\n")
    print(modes_table(internal))
    for name, model in [("external", external), ("internal", internal)]:
        loop = depth_loop(model)
        print(f"\n## Depth loop on the {name} model\n")
        for k, v in loop.items():
            if k == "poles":
                slow = sorted(v, key=lambda p: -p.real)[:8]
                print("closed-loop poles, slowest 8:", ", ".join(f"{p.real:.4g}{p.imag:+.4g}j" for p in slow))
                print("largest real part of a closed-loop pole:", f"{max(p.real for p in v):.4g}")
            else:
                print(f"{k}: {v:.4g}")
    print("\n## Steps, external model\n")
    print(step_table(args.fmu, external))
    print("\n## Steps, internal model\n")
    print(step_table(args.fmu, internal, steps=["flow_speed", "fills", "blade_pitch_1"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
