"""The default scenario of the DualRotorOCT FMU through FMPy: a CSV of every output, a plot of the
main ones and their final values.

Run by `cargo xtask demo`; by hand: .venv/bin/python python/demo.py [--start fill_fore=0.75 ...]
"""

import argparse
import pathlib
import re

import matplotlib

matplotlib.use("Agg")  # headless: CI and servers have no display

import matplotlib.pyplot as plt  # noqa: E402
from fmpy import read_model_description, simulate_fmu  # noqa: E402
from fmpy.util import write_csv  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]

# Panels in order, each the outputs drawn on one axis (in their display units: kW, rpm, kN, deg);
# a panel is drawn when the FMU has any of its outputs. Depth is positive down, so its axis is
# inverted to show the body going down.
PANELS = [
    ["depth"],
    ["pitch"],
    ["x"],
    ["net_buoyancy"],
    ["power", "power_1", "power_2"],
    ["rotor_speed_1", "rotor_speed_2"],
    ["cable_tension_top", "cable_tension_anchor"],
]
# (title, axis label) of the panels of several outputs, by their first output.
PANEL_TITLES = {
    "power": ("Electrical power: both generators, generator 1 (starboard), generator 2 (port)", "power"),
    "rotor_speed_1": ("Rotor spin rates, each positive in its own sense: 1 (starboard), 2 (port)", "rotor speed"),
    "cable_tension_top": ("Cable tension at the body (top) and at the anchor", "tension"),
}
LINE_STYLES = ["-", "--", ":"]
INVERTED = {"depth"}


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", type=pathlib.Path, default=ROOT / "target/fmu/DualRotorOCT.fmu")
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "target/demo")
    parser.add_argument("--stop-time", type=float, help="default: the FMU's DefaultExperiment stopTime")
    parser.add_argument("--output-interval", type=float, default=1.0)
    parser.add_argument(
        "--start", action="append", default=[], metavar="NAME=VALUE", help="start value of an input or parameter"
    )
    return parser.parse_args()


def display(model_description, variable):
    """(unit label, factor, offset) to show a variable in its display unit, else in its SI unit."""
    unit = variable.unit or (variable.declaredType.unit if variable.declaredType else None) or ""
    if variable.displayUnit:
        for definition in model_description.unitDefinitions:
            if definition.name == unit:
                for d in definition.displayUnits:
                    if d.name == variable.displayUnit:
                        return d.name, d.factor, d.offset
    return unit, 1.0, 0.0


def families(names):
    """Names in order, the elements of an array (cable_x_0, cable_x_1, ...) gathered as cable_x_<i>."""
    groups = {}
    for name in names:
        element = re.fullmatch(r"(.+)_(\d+)", name)
        groups.setdefault(f"{element.group(1)}_<i>" if element else name, []).append(name)
    return groups


def short(description, limit=90):
    """The description up to its first parenthesis, cut to fit a panel title."""
    text = (description or "").split(" (")[0]
    return text if len(text) <= limit else text[: limit - 3] + "..."


def plot_cable(ax, result, variables):
    """The cable's shape in the vertical x-depth plane at the start and at the end."""
    points = sorted(
        (int(name.rsplit("_", 1)[1]) for name in variables if re.fullmatch(r"cable_x_\d+", name))
    )
    for row, style, when in ((0, "--", "start"), (-1, "-", "end")):
        x = [result[f"cable_x_{k}"][row] for k in points]
        depth = [result[f"cable_depth_{k}"][row] for k in points]
        ax.plot(x, depth, style, marker="o", markersize=3, label=f"{when} (t = {result['time'][row]:g} s)")
    ax.invert_yaxis()
    ax.set_xlabel("x downstream of the anchor [m]")
    ax.set_ylabel("depth [m]")
    ax.set_title("Cable shape, every tenth of its length (depth axis points down)", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)


def plot(result, model_description, variables, path):
    panels = [[n for n in members if n in variables] for members in PANELS]
    panels = [members for members in panels if members]
    cable = "cable_x_0" in variables
    rows = len(panels) + (1 if cable else 0)
    fig, axes = plt.subplots(rows, 1, figsize=(9, 2.3 * rows), squeeze=False)
    time_min = result["time"] / 60.0
    for ax in axes[1 : len(panels), 0]:
        ax.sharex(axes[0, 0])
    for ax, members in zip(axes[:, 0], panels):
        first = members[0]
        label, factor, offset = display(model_description, variables[first])
        low, high = float("inf"), float("-inf")
        for name, style in zip(members, LINE_STYLES):
            values = result[name] * factor + offset
            ax.plot(time_min, values, style, label=name)
            low, high = min(low, float(values.min())), max(high, float(values.max()))
        title, quantity = PANEL_TITLES.get(first, (short(variables[first].description), first))
        ax.set_ylabel(f"{quantity} [{label}]" if label and label != "1" else quantity)
        if len(members) > 1:
            ax.legend(fontsize=8, loc="best")
        ax.grid(True, alpha=0.3)
        # Absolute tick labels, and no zooming into round-off: a near-constant signal looks flat.
        ax.ticklabel_format(axis="y", useOffset=False)
        min_span = 1e-3 * max(abs(low), abs(high), 1e-9)
        if high - low < min_span:
            middle = 0.5 * (low + high)
            ax.set_ylim(middle - min_span, middle + min_span)
        if first in INVERTED:
            ax.invert_yaxis()
            title += " (axis points down)"
        ax.set_title(title, fontsize=9)
    axes[len(panels) - 1, 0].set_xlabel("time [min]")
    if cable:
        plot_cable(axes[-1, 0], result, variables)
    fig.suptitle(model_description.modelName)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - 0.3 / fig.get_figheight()))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    args = parse_args()
    if not args.fmu.is_file():
        raise SystemExit(f"{args.fmu} is missing: run `cargo xtask fmu` first")
    model_description = read_model_description(str(args.fmu))
    variables = {v.name: v for v in model_description.modelVariables}
    outputs = [v.name for v in model_description.modelVariables if v.causality == "output"]
    stop_time = args.stop_time or float(model_description.defaultExperiment.stopTime)
    start_values = {}
    for item in args.start:
        name, _, value = item.partition("=")
        start_values[name] = float(value)

    result = simulate_fmu(
        str(args.fmu),
        stop_time=stop_time,
        output_interval=args.output_interval,
        start_values=start_values,
        output=outputs,
    )

    args.out.mkdir(parents=True, exist_ok=True)
    csv_path, png_path = args.out / "demo.csv", args.out / "demo.png"
    write_csv(str(csv_path), result)
    plot(result, model_description, variables, png_path)

    print(f"{model_description.modelName}: {stop_time:g} s simulated, start values {start_values or 'default'}")
    print(f"final values at t = {result['time'][-1]:g} s:")
    for key, members in families(outputs).items():
        unit = variables[members[0]].unit or ""
        if len(members) > 1:
            values = ", ".join(f"{float(result[n][-1]):.6g}" for n in members)
            print(f"  {key:<22} [{unit}] {values}")
            continue
        value = float(result[key][-1])
        label, factor, offset = display(model_description, variables[key])
        shown = f"{value:14.6g} {unit}"
        if label != unit:
            shown += f"   ({value * factor + offset:.6g} {label})"
        print(f"  {key:<22} {shown}")
    print(f"wrote {csv_path}")
    print(f"wrote {png_path}")


if __name__ == "__main__":
    main()
