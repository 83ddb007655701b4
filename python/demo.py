"""The main job: the DualRotorOCT FMU at work through FMPy. By default its PI depth controller holds
the turbine at 75 m in 10 % turbulence, and at 400 s it is told to take it to 65 m: a CSV of every
output, a plot of the main ones and a summary.

Run by `cargo xtask demo [ARGUMENT ...]`; by hand, `.venv/bin/python python/demo.py [ARGUMENT ...]`.
Arguments, which change the default scenario:
  NAME=VALUE         start value of an input or parameter: true or false for a Boolean, a whole
                     number for an Integer (e.g. fill_fore=0.75 depth_control=false)
  NAME=T:V[,T:V...]  an input's value V from time T [s] on, T a multiple of the FMU's step
                     (e.g. flow_speed=0:1.6,600:2.0; a T of 0 is the start value)
  --stop-time S      simulated time [s] (default: the FMU's default experiment, 1200 s)
  --out DIR          where demo.csv and demo.png go (default target/demo)
"""

import argparse
import pathlib
import re
import sys

import matplotlib

matplotlib.use("Agg")  # headless: CI and servers have no display

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402

import scenarios  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]

# The default scenario, as NAME=VALUE and NAME=T:V arguments would give it.
DEFAULT_START = {"depth_control": True, "turbulence_intensity": 0.1}
DEFAULT_STEPS = {"depth_ref": [(0.0, 75.0), (400.0, 65.0)]}
OUTPUT_INTERVAL = 1.0

# Panels in order: (title, outputs, display unit, factor from SI, smallest span shown). The span
# keeps a steady signal from being stretched until its round-off looks like motion.
PANELS = [
    ("Depth of the body (axis points down)", ["depth"], "m", 1.0, 5.0),
    ("Pitch, positive nose up", ["pitch"], "deg", 57.29577951308232, 2.0),
    ("Electrical power: both generators, generator 1 (starboard), 2 (port)", ["power", "power_1", "power_2"], "kW", 1e-3, 100.0),
    ("Ballast water: commanded and actual fill of each chamber", ["fill_fore_actual", "fill_aft_actual"], "%", 100.0, 20.0),
    ("Rotor speeds, each in its own sense: 1 (starboard), 2 (port)", ["rotor_speed_1", "rotor_speed_2"], "rpm", 9.549296585513721, 2.0),
    ("Cable tension at the body (top) and at the anchor", ["cable_tension_top", "cable_tension_anchor"], "kN", 1e-3, 100.0),
]
LINE_STYLES = ["-", "--", ":"]
SUMMARY = [("depth", "m", 1.0), ("pitch", "deg", 57.29577951308232), ("power", "kW", 1e-3),
           ("fill_fore_actual", "%", 100.0), ("rotor_speed_1", "rpm", 9.549296585513721),
           ("cable_tension_top", "kN", 1e-3)]


def usage_parser():
    parser = argparse.ArgumentParser(
        prog="cargo xtask demo",
        usage="%(prog)s [NAME=VALUE ...] [NAME=T:V,T:V ...] [--stop-time S] [--out DIR]",
        description=__doc__.split("\n\n")[0],
        epilog=__doc__.split("\n\n", 1)[1],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--fmu", type=pathlib.Path, default=ROOT / "target/fmu/DualRotorOCT.fmu", help=argparse.SUPPRESS)
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "target/demo", help=argparse.SUPPRESS)
    parser.add_argument("--stop-time", type=float, help=argparse.SUPPRESS)
    parser.add_argument("settings", nargs="*", help=argparse.SUPPRESS)
    return parser


def typed(variable, text):
    """`text` as a value of `variable`'s type, in its range; ValueError says why not. A file name
    (`design_file`) is made absolute, so that it names the same file whatever directory the FMU
    runs in."""
    if variable.type == "String":
        if variable.name == "design_file" and text and not text.startswith("file:"):
            return str(pathlib.Path(text).resolve())
        return text
    if variable.type == "Boolean":
        lowered = text.strip().lower()
        if lowered not in ("true", "false", "1", "0"):
            raise ValueError(f"{variable.name} is a Boolean: give true or false, not {text!r}")
        return lowered in ("true", "1")
    if variable.type == "Integer":
        try:
            value = int(text)
        except ValueError:
            raise ValueError(f"{variable.name} is an Integer: give a whole number, not {text!r}") from None
    else:
        try:
            value = float(text)
        except ValueError:
            raise ValueError(f"{variable.name} is a Real: give a number, not {text!r}") from None
    low = float(variable.min) if variable.min is not None else -np.inf
    high = float(variable.max) if variable.max is not None else np.inf
    if not (low <= value <= high):
        raise ValueError(f"{variable.name}={text} is outside its range [{variable.min}, {variable.max}]")
    return value


def scenario_of(settings, variables, stop_time, step_size):
    """The scenario of scenarios.run: the default one changed by the NAME=... settings."""
    start = dict(DEFAULT_START)
    # A default step at or after the stop time would never be applied: a shorter run drops it.
    steps = {name: [(t, v) for t, v in points if t < stop_time] for name, points in DEFAULT_STEPS.items()}
    for item in settings:
        name, sep, text = item.partition("=")
        if not sep or not name:
            raise ValueError(f"{item!r} is not NAME=VALUE or NAME=T:V,T:V")
        variable = variables.get(name)
        if variable is None:
            close = [n for n in variables if name in n or n in name][:5]
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            raise ValueError(f"the FMU has no variable {name}{hint}")
        if variable.causality not in ("input", "parameter"):
            raise ValueError(f"{name} is an {variable.causality}, which cannot be set")
        if ":" in text:
            if variable.causality != "input":
                raise ValueError(f"{name} is a parameter, fixed for the run: give NAME=VALUE")
            points = []
            for pair in text.split(","):
                t, _, v = pair.partition(":")
                try:
                    time = float(t)
                except ValueError:
                    raise ValueError(f"{name}: {pair!r} is not T:V with T a time in seconds") from None
                if not 0.0 <= time < stop_time:
                    raise ValueError(f"{name}: the time {t} s is outside the run, 0 to {stop_time:g} s")
                if abs(round(time / step_size) * step_size - time) > 1e-9 * max(1.0, time):
                    raise ValueError(f"{name}: the time {t} s is not a multiple of the step, {step_size:g} s")
                points.append((time, typed(variable, v)))
            steps[name] = sorted(points)
            start.pop(name, None)
        else:
            start[name] = typed(variable, text)
            steps.pop(name, None)
    scenario_steps = []
    for name, points in steps.items():
        for time, value in points:
            if time == 0.0:
                start[name] = value
            else:
                scenario_steps.append({"time": time, "set": {name: value}})
    return {
        "stop_time": stop_time,
        "step_size": step_size,
        "output_interval": OUTPUT_INTERVAL,
        "start": start,
        "steps": sorted(scenario_steps, key=lambda s: s["time"]),
    }


def input_history(scenario, variables, name, time):
    """The value of input `name` at each of `time` under the scenario (its start value, then its
    steps)."""
    value = scenario["start"].get(name, float(variables[name].start))
    values = np.full(len(time), float(value))
    for step in scenario["steps"]:
        if name in step["set"]:
            values[time >= step["time"]] = step["set"][name]
    return values


def limits(ax, low, high, min_span):
    """At least `min_span` shown, centred, so that a steady signal looks steady."""
    if high - low < min_span:
        middle = 0.5 * (low + high)
        ax.set_ylim(middle - min_span / 2, middle + min_span / 2)


def plot(result, scenario, variables, model_description, path):
    time = result["time"]
    minutes = time / 60.0
    depth_control = bool(scenario["start"].get("depth_control", str(variables["depth_control"].start).lower() == "true"))
    fig, axes = plt.subplots(len(PANELS) + 1, 1, figsize=(9, 2.25 * (len(PANELS) + 1)))
    for ax in axes[1 : len(PANELS)]:
        ax.sharex(axes[0])
    for ax, (title, names, unit, factor, min_span) in zip(axes, PANELS):
        drawn = []
        for name, style in zip(names, LINE_STYLES):
            values = result[name] * factor
            ax.plot(minutes, values, style, label=name)
            drawn.append(values)
        if names[0] == "depth" and depth_control:
            reference = input_history(scenario, variables, "depth_ref", time)
            ax.plot(minutes, reference, "k--", linewidth=1, label="depth_ref")
            drawn.append(reference)
        if names[0] == "fill_fore_actual":
            if depth_control:
                commanded = [("control_command", result["control_command"] * factor)]
            else:
                commanded = [(n, input_history(scenario, variables, n, time) * factor) for n in ("fill_fore", "fill_aft")]
            for (name, values), style in zip(commanded, [":", "-."]):
                ax.plot(minutes, values, style, color="k", linewidth=1, label=f"{name} (commanded)")
                drawn.append(values)
            if float(scenario["start"].get("pump_rate", variables["pump_rate"].start)) == 0.0:
                title += " (instant pumps: actual = commanded)"
        low = min(float(v.min()) for v in drawn)
        high = max(float(v.max()) for v in drawn)
        limits(ax, low, high, min_span)
        ax.ticklabel_format(axis="y", useOffset=False)
        if names[0] == "depth":
            ax.invert_yaxis()
        ax.set_ylabel(f"[{unit}]")
        ax.set_title(title, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    axes[len(PANELS) - 1].set_xlabel("time [min]")
    plot_cable(axes[-1], result)
    changes = ", ".join(f"{k}={shown(v)}" for k, v in scenario["start"].items())
    steps = "; ".join(f"{n}={v:g} at {s['time']:g} s" for s in scenario["steps"] for n, v in s["set"].items())
    fig.suptitle(f"{model_description.modelName}: {changes}" + (f"; {steps}" if steps else ""), fontsize=9)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - 0.25 / fig.get_figheight()))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def shown(value):
    """A start value as an argument would give it: Booleans as true or false, a file by its name."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        return pathlib.Path(value).name if value else '""'
    return f"{value:g}"


def plot_cable(ax, result):
    """The cable's shape in the vertical x-depth plane at the start and at the end."""
    points = sorted(int(name.rsplit("_", 1)[1]) for name in result if re.fullmatch(r"cable_x_\d+", name))
    for row, style, when in ((0, "--", "start"), (-1, "-", "end")):
        x = [result[f"cable_x_{k}"][row] for k in points]
        depth = [result[f"cable_depth_{k}"][row] for k in points]
        ax.plot(x, depth, style, marker="o", markersize=3, label=f"{when} (t = {result['time'][row]:g} s)")
    ax.invert_yaxis()
    ax.set_xlabel("x downstream of the anchor [m]")
    ax.set_ylabel("depth [m]")
    ax.set_title("Cable shape, every tenth of its length (depth axis points down)", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)


def main():
    parser = usage_parser()
    args = parser.parse_args()
    if not args.fmu.is_file():
        parser.error(f"{args.fmu} is missing: run `cargo xtask fmu` first")
    model_description = read_model_description(str(args.fmu))
    variables = {v.name: v for v in model_description.modelVariables}
    stop_time = float(model_description.defaultExperiment.stopTime) if args.stop_time is None else args.stop_time
    step_size = float(model_description.defaultExperiment.stepSize)
    if not stop_time > 0 or abs(round(stop_time / step_size) * step_size - stop_time) > 1e-9 * stop_time:
        parser.error(f"--stop-time {stop_time:g} must be a positive multiple of the step, {step_size:g} s")
    try:
        scenario = scenario_of(args.settings, variables, stop_time, step_size)
    except ValueError as why:
        parser.error(str(why))

    try:
        names, rows = scenarios.run(args.fmu, scenario, instance_name="demo")
    except FMICallException as why:
        # The FMU has logged what it refused and why, above; the call's name is the rest.
        sys.exit(f"cargo xtask demo: the FMU refused the run ({why}); its message above says why")
    table = np.array(rows)
    result = {name: table[:, k] for k, name in enumerate(names)}

    args.out.mkdir(parents=True, exist_ok=True)
    csv_path, png_path = args.out / "demo.csv", args.out / "demo.png"
    scenarios.write_csv(csv_path, names, rows)
    plot(result, scenario, variables, model_description, png_path)

    print(f"{model_description.modelName}: {stop_time:g} s simulated in steps of {step_size:g} s")
    print("  start values: " + ", ".join(f"{k}={shown(v)}" for k, v in scenario["start"].items()))
    for step in scenario["steps"]:
        print(f"  at {step['time']:g} s: " + ", ".join(f"{k}={v:g}" for k, v in step["set"].items()))
    print(f"{'output':<20} {'unit':>4} {'start':>10} {'end':>10} {'mean':>10} {'min':>10} {'max':>10}")
    for name, unit, factor in SUMMARY:
        v = result[name] * factor
        print(f"{name:<20} {unit:>4} {v[0]:10.2f} {v[-1]:10.2f} {v.mean():10.2f} {v.min():10.2f} {v.max():10.2f}")
    print(f"wrote {csv_path} (every output, every {OUTPUT_INTERVAL:g} s)")
    print(f"wrote {png_path}")


if __name__ == "__main__":
    main()
