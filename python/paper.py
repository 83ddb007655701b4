"""The seed paper's cases (Mokari, VanZwieten, Tang, Sninsky) through the packaged DualRotorOCT FMU
with FMPy: Table 3 (§3.1), Fig. 3 (§3.2), Fig. 4 (§4, closed loop), Fig. 4's cases again with
rated-power control, and the slides' turbulence and shear cases, for the built-in design and,
beside it in the tables of Table 3, Fig. 3 and Fig. 4, for a second design file (--fit, by
default designs/paper_fit.toml, the calibration of python/calibrate.py). Writes one CSV per case
and the figures into --out (the second design's CSVs into --out/<its name>/), copies the figures
to docs/figures/ and rewrites the generated blocks of --doc (docs/validation.md).

Run by `cargo xtask paper`; by hand:
    .venv/bin/python python/paper.py --fmu target/fmu/DualRotorOCT.fmu --out target/paper \
        --doc docs/validation.md

Every case starts from the model's static equilibrium for its start inputs and runs 1200 s with a
fixed communication step (the FMU's default experiment step, 0.1 s); the CSVs and every number in
the tables come from the samples every 1 s. The cases run in parallel, one FMPy simulation per
worker process.
"""

import argparse
import contextlib
import datetime
import io
import math
import multiprocessing
import os
import pathlib
import re
import shutil
import tempfile
import time

import matplotlib

matplotlib.use("Agg")  # headless: CI and servers have no display

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import extract, read_model_description, simulate_fmu  # noqa: E402
from fmpy.util import write_csv  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]

STOP_TIME = 1200.0  # s: the paper's 20 minutes
SAMPLE = 1.0  # s: the CSVs' and the statistics' sampling interval
STEP_TIME = 120.0  # s: when Table 3's fills step
BASE_FLOW = 1.6  # m/s
FLOWS = [1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2]  # m/s: Fig. 3 and Fig. 4
DEPTH_REF = 75.0  # m: the paper's operating depth and Fig. 4's reference
TAIL = 600.0  # s: Fig. 4's statistics use t >= STOP_TIME - TAIL (the last 10 minutes)
# The second design beside the built-in one (--fit), and the groups of cases it runs.
PAPER_FIT = ROOT / "designs/paper_fit.toml"
FIT_GROUPS = ("table3", "fig3", "fig4")

# Table 3: (fore, aft) fills in %, and the paper's (depth magnitude m, pitch deg, peak kW, final kW).
TABLE3 = [
    ((0, 0), (17, -5, 363, 306)),
    ((75, 25), (211, -6, 363, 305)),
    ((25, 75), (16, 6, 382, 320)),
    ((0, 100), (246, 40, 346, 230)),
    ((100, 0), (320, -11, 390, 290)),
    ((50, 50), (75, 0, 366, 314)),
    ((100, 100), (151, 6, 365, 313)),
]
# Fig. 3: what the paper gives per flow speed (per generator power kW, depth m, pitch deg).
FIG3_PAPER = {
    1.0: {"power_1": "~100"},
    1.6: {"power_1": "314", "depth": "75", "pitch": "0"},
    2.2: {"power_1": "~900"},
}
# Fig. 4: the paper's description per flow speed.
FIG4_PAPER = {
    1.0: "near 75 m; pitch about −10°",
    1.2: "near 75 m; pitch about −10°",
    1.4: "near 75 m",
    1.6: "near 75 m",
    1.8: "near 75 m",
    2.0: "more oscillation",
    2.2: "more oscillation; pitch about +4°",
}
# The slides' cases: (current_shear 1/s, turbulence_intensity).
SLIDES = [(0.0, 0.10), (0.0, 0.20), (0.0, 0.37), (0.005, 0.10), (0.005, 0.37)]
SLIDES_FROM = 120.0  # s: the slides' statistics use 120-1200 s
# Fig. 4's cases with rated-power control (generator_control 3): the model's 500 kW per generator,
# which the K w^2 law reaches at about 1.9 m/s.
RATED_POWER = 500e3  # W
# Differences beyond this fraction of the paper's value are flagged; the paper's values are whole
# numbers, so differences within their rounding (half a unit) are never flagged.
FLAG_FRACTION = 0.10
FLAG_FLOOR = 0.5


# ------------------------------------------------------------------------------------------------
# Cases
# ------------------------------------------------------------------------------------------------
def fill_step(fore, aft):
    """Table 3's inputs: BASE_FLOW throughout, fills 50/50 until STEP_TIME, then (fore, aft). The
    repeated time row makes FMPy step the fills there instead of ramping them from t = 0."""
    rows = [
        (0.0, BASE_FLOW, 0.5, 0.5, DEPTH_REF),
        (STEP_TIME, BASE_FLOW, 0.5, 0.5, DEPTH_REF),
        (STEP_TIME, BASE_FLOW, fore, aft, DEPTH_REF),
        (STOP_TIME, BASE_FLOW, fore, aft, DEPTH_REF),
    ]
    # depth_ref (unused in open loop) is listed so that the table covers every input.
    names = ("time", "flow_speed", "fill_fore", "fill_aft", "depth_ref")
    return np.array(rows, dtype=[(name, np.float64) for name in names])


def cases():
    """Every case: {name, group, key, start (start values), input (FMPy input table or None)}."""
    out = []
    for (fore, aft), _ in TABLE3:
        out.append(
            dict(
                name=f"table3_fill_{fore}_{aft}",
                group="table3",
                key=(fore, aft),
                start={},
                input=fill_step(fore / 100.0, aft / 100.0),
            )
        )
    for flow in FLOWS:
        out.append(
            dict(name=f"fig3_flow_{flow:.1f}", group="fig3", key=flow, start={"flow_speed": flow}, input=None)
        )
    # Fig. 4's closed loop, and the same with rated control.
    for group, control in (("fig4", {}), ("rated", {"generator_control": 3, "rated_power": RATED_POWER})):
        for flow in FLOWS:
            start = {"flow_speed": flow, "depth_control": True, "depth_ref": DEPTH_REF, "turbulence_intensity": 0.10}
            name = f"{group}_flow_{flow:.1f}"
            out.append(dict(name=name, group=group, key=flow, start={**start, **control}, input=None))
    for shear, ti in SLIDES:
        out.append(
            dict(
                name=f"slides_shear_{shear:g}_ti_{ti:.2f}",
                group="slides",
                key=(shear, ti),
                start={"flow_speed": BASE_FLOW, "current_shear": shear, "turbulence_intensity": ti},
                input=None,
            )
        )
    return out


# ------------------------------------------------------------------------------------------------
# Simulation (one case per worker process)
# ------------------------------------------------------------------------------------------------
_LOG = []  # the FMU's messages in this worker process, cleared per case


def _logger(component, instance, status, category, message):
    label = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"][status]
    _LOG.append((label, message.decode("utf-8", "replace")))


def sample(case, unzipdir, step, outputs, start=None, stop_time=STOP_TIME, logger=None):
    """Runs one case from its static start to stop_time with the communication step `step`;
    returns its samples of `outputs` every SAMPLE seconds (a structured array with time).
    `start` adds start values (e.g. design_file) to the case's own."""
    # FMPy prints a line for every input the case's table leaves out (they keep their start values).
    with contextlib.redirect_stdout(io.StringIO()):
        result = simulate_fmu(
            unzipdir,
            stop_time=stop_time,
            output_interval=step,  # FMPy's communication step in Co-Simulation
            start_values={**case["start"], **(start or {})},
            input=case["input"],
            output=outputs,
            logger=logger,
        )
    # Keep the samples on the whole seconds, the last one where a time is recorded twice.
    t = result["time"]
    on_grid = np.flatnonzero(np.abs(t / SAMPLE - np.round(t / SAMPLE)) < 1e-6)
    seconds = np.round(t[on_grid] / SAMPLE)
    last = np.r_[seconds[1:] != seconds[:-1], True]
    samples = result[on_grid[last]].copy()
    samples["time"] = seconds[last] * SAMPLE
    return samples


def simulate(job):
    """Simulates one case of one design, writes its CSV of every output every SAMPLE seconds and
    returns (design, case, samples, the FMU's warnings and errors, seconds)."""
    design, case, unzipdir, step, outputs, out_dir = job
    _LOG.clear()
    began = time.perf_counter()
    start = {"design_file": design["file"]} if design["file"] else {}
    samples = sample(case, unzipdir, step, outputs, start=start, logger=_logger)
    write_csv(str(out_dir / f"{case['name']}.csv"), samples)
    messages = [m for m in _LOG if m[0] != "OK"]
    return design, case, samples, messages, time.perf_counter() - began


# ------------------------------------------------------------------------------------------------
# Numbers
# ------------------------------------------------------------------------------------------------
# The (design, group, key) of the cases whose start found no static equilibrium: the FMU warned and
# started at initial_depth, level, with the cable in its static shape.
FALLBACK = set()
FALLBACK_NOTE = (
    "† No static equilibrium for the start inputs: the FMU returned fmi2Warning and started at "
    "`initial_depth` (75 m), level, with the cable in its static shape."
)


def mark(design, group, key, text):
    return f"{text} †" if (design["name"], group, key) in FALLBACK else text


def fallback_note(group):
    return ["", FALLBACK_NOTE] if any(g == group for _, g, _ in FALLBACK) else []


def deg(x):
    return np.degrees(x)


def kw(x):
    return np.asarray(x) / 1e3


def window(r, start):
    return r[r["time"] >= start - 1e-9]


def flag(model, paper):
    """The relative difference when it exceeds FLAG_FRACTION of the paper's value, else None."""
    diff = model - paper
    if abs(diff) > max(FLAG_FRACTION * abs(paper), FLAG_FLOOR):
        return diff / abs(paper) if paper != 0 else math.inf
    return None


def signed(x, digits=1):
    x = round(x, digits)
    if x == 0:
        return f"{0:.{digits}f}"
    return f"{x:+.{digits}f}".replace("-", "−")


def num(x, digits=1):
    return f"{x:.{digits}f}".replace("-", "−")


def header(*columns):
    """A table's head and rule: a column is a name or (quantity, [sub-columns]), the quantity
    named on its first sub-column."""
    names = []
    for column in columns:
        if isinstance(column, str):
            names.append(column)
        else:
            quantity, parts = column
            names += [f"{quantity} {parts[0]}", *parts[1:]]
    return ["| " + " | ".join(names) + " |", "|" + "---|" * len(names)]


def labels(designs):
    return [d["label"] for d in designs]


def designs_note(designs):
    """Which design each column is."""
    return "; ".join(f"*{d['label']}*: {d['about']}" for d in designs) + "."


def table3_block(designs):
    """Table 3 for each of `designs` (each with its runs["table3"]), side by side."""
    names = labels(designs)
    lines = header(
        "fills (fore, aft)",
        ("depth [m]", ["paper", *names]),
        ("pitch [°]", ["paper", *names]),
        ("peak `power_1` [kW]", ["paper", *names]),
        ("final `power_1` [kW]", ["paper", *names]),
        ("final `power` (both) [kW]", names),
        ("beyond 10 % of the paper:", names),
    )
    for (fore, aft), paper in TABLE3:
        columns = {label: [] for label in ("depth", "pitch", "peak power", "final power", "both")}
        flags = []
        for design in designs:
            r = design["runs"]["table3"][(fore, aft)]
            after = window(r, STEP_TIME)
            values = {
                "depth": float(r["depth"][-1]),
                "pitch": float(deg(r["pitch"][-1])),
                "peak power": float(kw(after["power_1"]).max()),
                "final power": float(kw(r["power_1"][-1])),
            }
            flagged = []
            for (label, model), p in zip(values.items(), paper):
                digits = 0 if "power" in label else 1
                columns[label].append(mark(design, "table3", (fore, aft), num(model, digits)))
                rel = flag(model, p)
                if rel is not None:
                    flagged.append(f"{label} ({signed(100 * rel, 0)} %)" if math.isfinite(rel) else label)
            columns["both"].append(num(float(kw(r["power"][-1])), 0))
            flags.append(", ".join(flagged))
        cells = [f"({fore} %, {aft} %)"]
        for label, p in zip(("depth", "pitch", "peak power", "final power"), paper):
            cells += [num(p, 0), *columns[label]]
        cells += columns["both"] + flags
        lines.append("| " + " | ".join(cells) + " |")
    return [
        f"1.6 m/s, 50/50 static start, fills stepped at {STEP_TIME:g} s (`pump_rate` 0), values at "
        f"{STOP_TIME:g} s; peak = the largest 1 s sample of `power_1` from {STEP_TIME:g} s on. Depth "
        "positive down (the paper's magnitudes), pitch positive nose up. A design's quantity is "
        "listed as beyond the paper where it differs by more than 10 % of the paper's value (and "
        "the paper's rounding, 0.5 of its unit, so its 0° pitch at 50/50 is not flagged for "
        f"hundredths of a degree), with the difference. {designs_note(designs)}",
        "",
        *lines,
        *fallback_note("table3"),
    ]


def fig3_block(designs):
    names = labels(designs)
    lines = header(
        "flow [m/s]",
        ("depth [m]", ["paper", *names]),
        ("pitch [°]", ["paper", *names]),
        ("`power_1` [kW]", ["paper (per generator)", *names]),
        ("`power` (both) [kW]", names),
        ("Cp", names),
        ("λ", names),
    )
    trends = []
    for design in designs:
        runs = design["runs"]["fig3"]
        depths = np.array([float(runs[flow]["depth"][-1]) for flow in FLOWS])
        pitches = np.array([float(deg(runs[flow]["pitch"][-1])) for flow in FLOWS])
        trends.append(
            f"{design['label']}, {trend(depths, 'deeper', 'shallower')} "
            f"({num(depths[0])} → {num(depths[-1])} m), {trend(pitches, 'more nose-up', 'more nose-down')} "
            f"({num(pitches[0])}° → {num(pitches[-1])}°)"
        )
    for flow in FLOWS:
        paper = FIG3_PAPER.get(flow, {})
        rows = [(d, d["runs"]["fig3"][flow]) for d in designs]

        def cells(value, digits):
            return [mark(d, "fig3", flow, num(value(r), digits)) for d, r in rows]

        line = [
            f"{flow:.1f}",
            paper.get("depth", ""),
            *cells(lambda r: float(r["depth"][-1]), 1),
            paper.get("pitch", ""),
            *cells(lambda r: float(deg(r["pitch"][-1])), 1),
            paper.get("power_1", ""),
            *cells(lambda r: float(kw(r["power_1"][-1])), 0),
            *[num(float(kw(r["power"][-1])), 0) for _, r in rows],
            *[f"{float(r['cp_1'][-1]):.3f}" for _, r in rows],
            *[f"{float(r['tip_speed_ratio_1'][-1]):.2f}" for _, r in rows],
        ]
        lines.append("| " + " | ".join(line) + " |")
    return [
        f"50/50 fills, constant flow from the static start, values at {STOP_TIME:g} s; the paper's "
        "values at 1.6 m/s are Table 3's 50/50 row, those at 1.0 and 2.2 m/s read off Fig. 3. The paper: "
        "higher speed → shallower and more nose-up. 1.0 → 2.2 m/s: " + "; ".join(trends) + ". "
        f"{designs_note(designs)}",
        "",
        *lines,
        *fallback_note("fig3"),
    ]


def trend(values, rising, falling):
    steps = np.diff(values)
    if np.all(steps > 0):
        return f"{rising} at every step"
    if np.all(steps < 0):
        return f"{falling} at every step"
    word = rising if values[-1] > values[0] else falling
    return f"{word} overall, not at every step"


def closed_loop_block(designs):
    names = labels(designs)
    lines = header(
        "flow [m/s]",
        ("start depth [m]", names),
        ("mean depth [m]", names),
        ("mean \\|depth − 75\\| [m]", names),
        ("max \\|depth − 75\\| [m]", names),
        ("mean pitch [°]", names),
        ("mean `power_1` [kW]", names),
        ("mean fill [%]", names),
        ("final `fill_fore_actual` [%]", names),
        "paper (Fig. 4)",
    )
    for flow in FLOWS:
        rows = []
        for design in designs:
            r = design["runs"]["fig4"][flow]
            tail = window(r, STOP_TIME - TAIL)
            rows.append((design, r, tail, np.abs(tail["depth"] - DEPTH_REF)))
        line = [f"{flow:.1f}"]
        line += [mark(d, "fig4", flow, num(float(r["depth"][0]))) for d, r, _, _ in rows]
        line += [num(float(tail["depth"].mean())) for _, _, tail, _ in rows]
        line += [num(float(error.mean())) for *_, error in rows]
        line += [num(float(error.max())) for *_, error in rows]
        line += [num(float(deg(tail["pitch"]).mean())) for _, _, tail, _ in rows]
        line += [num(float(kw(tail["power_1"]).mean()), 0) for _, _, tail, _ in rows]
        line += [num(100 * float(tail["fill_fore_actual"].mean()), 0) for _, _, tail, _ in rows]
        line += [num(100 * float(r["fill_fore_actual"][-1]), 0) for _, r, _, _ in rows]
        line.append(FIG4_PAPER[flow])
        lines.append("| " + " | ".join(line) + " |")
    return [
        f"`depth_control` on, `depth_ref` {DEPTH_REF:g} m, turbulence intensity 10 % (seed 1), "
        "50/50 static start, constant flow, default gains (`kp` 1.5 1/m, `ki` 1e-8 1/(m·s)), "
        f"`pump_rate` 0; statistics over the last {TAIL / 60:g} minutes "
        f"({STOP_TIME - TAIL:g}–{STOP_TIME:g} s), the start depth at t = 0; the fill is the water fill "
        f"of the fore chamber (the controller commands both alike). {designs_note(designs)}",
        "",
        *lines,
        *fallback_note("fig4"),
    ]


def rated_block(design):
    """Fig. 4's closed loop with rated control beside the same runs with the K w^2 law alone."""
    lines = header(
        "flow [m/s]",
        "start depth [m] rated",
        ("mean depth [m]", ["law", "rated"]),
        ("max \\|depth − 75\\| [m]", ["law", "rated"]),
        ("mean `power_1` [kW]", ["law", "rated"]),
        ("mean `thrust_1` [kN]", ["law", "rated"]),
        "mean `blade_pitch_actual_1` [°]",
        "max `blade_pitch_actual_1` [°]",
        "mean pitch [°]",
        "mean yaw [°]",
        "mean fill [%]",
    )
    for flow in FLOWS:
        law = window(design["runs"]["fig4"][flow], STOP_TIME - TAIL)
        rated = window(design["runs"]["rated"][flow], STOP_TIME - TAIL)
        both = (law, rated)
        line = [f"{flow:.1f}", mark(design, "rated", flow, num(float(design["runs"]["rated"][flow]["depth"][0])))]
        line += [num(float(r["depth"].mean())) for r in both]
        line += [num(float(np.abs(r["depth"] - DEPTH_REF).max())) for r in both]
        line += [num(float(kw(r["power_1"]).mean()), 0) for r in both]
        line += [num(float(kw(r["thrust_1"]).mean()), 0) for r in both]
        line.append(num(float(deg(rated["blade_pitch_actual_1"]).mean())))
        line.append(num(float(deg(rated["blade_pitch_actual_1"]).max())))
        line.append(num(float(deg(rated["pitch"]).mean())))
        line.append(num(float(deg(rated["yaw"]).mean())))
        line.append(num(100 * float(rated["fill_fore_actual"].mean()), 0))
        lines.append("| " + " | ".join(line) + " |")
    return [
        f"Fig. 4's cases (`depth_control` on, `depth_ref` {DEPTH_REF:g} m, turbulence intensity 10 %, "
        f"seed 1, 50/50 static start) with `generator_control` 3 and `rated_power` "
        f"{RATED_POWER / 1e3:g} kW per generator (*rated*), beside the same runs under the K·ω² law "
        f"alone (*law*, the table above); statistics over the last {TAIL / 60:g} minutes; pitch, yaw "
        "and fill of the rated runs. The default design only.",
        "",
        *lines,
        *fallback_note("rated"),
    ]


def slides_block(design):
    runs = design["runs"]["slides"]
    lines = [
        "| `current_shear` [1/s] | turbulence intensity | depth mean [m] | depth std [m] | pitch mean [°] "
        "| pitch std [°] | `power` (both) mean [kW] | `power` std [kW] "
        "| `root_flap_moment_1` mean [kN m] | its std [kN m] | `root_edge_moment_1` std [kN m] |",
        "|" + "---|" * 11,
    ]
    for shear, ti in SLIDES:
        tail = window(runs[(shear, ti)], SLIDES_FROM)
        p, pw = deg(tail["pitch"]), kw(tail["power"])
        flap, edge = tail["root_flap_moment_1"] / 1e3, tail["root_edge_moment_1"] / 1e3
        lines.append(
            f"| {mark(design, 'slides', (shear, ti), f'{shear:g}')} | {100 * ti:.0f} % | {num(float(tail['depth'].mean()))} | {float(tail['depth'].std()):.2f} "
            f"| {num(float(p.mean()), 2)} | {float(p.std()):.2f} | {num(float(pw.mean()), 0)} | {float(pw.std()):.0f} "
            f"| {num(float(flap.mean()), 0)} | {float(flap.std()):.0f} | {float(edge.std()):.0f} |"
        )
    return [
        f"Open loop, 50/50 fills, 1.6 m/s (at the shear reference depth, 75 m), turbulence seed 1; "
        f"mean and standard deviation over {SLIDES_FROM:g}–{STOP_TIME:g} s; the {design['label']} "
        "design only.",
        "",
        *lines,
        *fallback_note("slides"),
    ]


CAPTIONS = {
    "table3": "Table 3 (§3.1): fills stepped at 2 min, 1.6 m/s",
    "fig3": "Fig. 3 (§3.2): flow speed sweep, 50/50 fills",
    "fig4": "Fig. 4 (§4): closed-loop depth control at 75 m, TI 10 %",
    "rated": f"Fig. 4's cases with rated-power control ({RATED_POWER / 1e3:g} kW per generator)",
    "slides": "The slides' cases: turbulence and shear, open loop, 50/50, 1.6 m/s",
}


def figures_block(figures):
    """figures: (file stem, group, design) in order."""
    lines = []
    for stem, group, design in figures:
        caption = f"{CAPTIONS[group]}; {design['label']}"
        lines += [f"**{caption}**", "", f"![{caption}](figures/{stem}.png)", ""]
    return lines[:-1]


# ------------------------------------------------------------------------------------------------
# Figures
# ------------------------------------------------------------------------------------------------
def colours(n):
    cmap = plt.get_cmap("tab10" if n <= 10 else "viridis")
    return [cmap(i) for i in range(n)]


def finish(fig, axes, title, path):
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.ticklabel_format(axis="y", useOffset=False)
    axes[-1].set_xlabel("time [min]")
    axes[-1].set_xlim(0, STOP_TIME / 60)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - 0.35 / fig.get_figheight()))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def legend_right(ax, title=None):
    ax.legend(fontsize=8, title=title, title_fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))


def plot_table3(runs, path, design_label):
    fig, axes = plt.subplots(5, 1, figsize=(10, 12.5), sharex=True)
    for ((fore, aft), _), colour in zip(TABLE3, colours(len(TABLE3))):
        r = runs[(fore, aft)]
        t = r["time"] / 60
        label = f"({fore}, {aft})"
        axes[0].plot(t, r["depth"], color=colour, label=label)
        axes[1].plot(t, deg(r["pitch"]), color=colour, label=label)
        axes[2].plot(t, kw(r["power_1"]), color=colour, label=label)
        axes[3].plot(t, 100 * r["fill_fore_actual"], color=colour, label=label)
        axes[4].plot(t, 100 * r["fill_aft_actual"], color=colour, label=label)
    axes[0].invert_yaxis()
    axes[0].set_ylabel("depth [m]")
    axes[0].set_title("Depth of the body reference point (axis points down)", fontsize=9)
    axes[1].set_ylabel("pitch [°]")
    axes[1].set_title("Pitch, positive nose up", fontsize=9)
    axes[2].set_ylabel("power_1 [kW]")
    axes[2].set_title("Electrical power of one generator (the paper's power)", fontsize=9)
    for ax, chamber in zip(axes[3:], ("fore", "aft")):
        ax.set_ylabel(f"{chamber} fill [%]")
        ax.set_ylim(-5, 105)
        ax.set_yticks([0, 25, 50, 75, 100])
        ax.set_title(f"Water fill the {chamber} chamber actually holds (fill_{chamber}_actual)", fontsize=9)
        # Cases with the same fill overlap: name them all at their level.
        levels = {}
        for (fore, aft), _ in TABLE3:
            levels.setdefault(fore if chamber == "fore" else aft, []).append(f"({fore}, {aft})")
        for level, labels in levels.items():
            below = level > 90  # keep the top level's names inside the axes
            y, va = (level - 2, "top") if below else (level + 2, "bottom")
            ax.text(STOP_TIME / 60 - 0.2, y, "  ".join(labels), ha="right", va=va, fontsize=7)
    for ax in axes[:3]:
        ax.axvline(STEP_TIME / 60, color="0.5", lw=0.8, ls=":")
    legend_right(axes[0], "fills (fore, aft) [%]")
    finish(fig, axes, f"Table 3: open-loop fill steps at 2 min, flow 1.6 m/s ({design_label})", path)


def plot_fig3(runs, path, design_label):
    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    for flow, colour in zip(FLOWS, colours(len(FLOWS))):
        r = runs[flow]
        t = r["time"] / 60
        label = f"{flow:.1f} m/s"
        axes[0].plot(t, r["depth"], color=colour, label=label)
        axes[1].plot(t, deg(r["pitch"]), color=colour, label=label)
        axes[2].plot(t, kw(r["power_1"]), color=colour, label=label)
    axes[0].invert_yaxis()
    axes[0].set_ylabel("depth [m]")
    axes[0].set_title("Depth (axis points down)", fontsize=9)
    axes[1].set_ylabel("pitch [°]")
    axes[1].set_title("Pitch, positive nose up", fontsize=9)
    axes[2].set_ylabel("power_1 [kW]")
    axes[2].set_title("Electrical power of one generator (the paper's power)", fontsize=9)
    legend_right(axes[0], "flow speed")
    finish(fig, axes, f"Fig. 3: constant flow speeds, 50/50 fills, open loop ({design_label})", path)


def closed_loop_axes(runs, series):
    """A figure of four panels over time, one line per flow speed: depth against DEPTH_REF on the
    first, each of the three `series` (a run's samples -> values) on the others."""
    fig, axes = plt.subplots(4, 1, figsize=(10, 10.5), sharex=True)
    for flow, colour in zip(FLOWS, colours(len(FLOWS))):
        r = runs[flow]
        t = r["time"] / 60
        label = f"{flow:.1f} m/s"
        for ax, values in zip(axes, [lambda r: r["depth"], *series]):
            ax.plot(t, values(r), color=colour, lw=1, label=label)
    axes[0].axhline(DEPTH_REF, color="k", lw=0.8, ls="--", label="depth_ref")
    axes[0].invert_yaxis()
    axes[0].set_ylabel("depth [m]")
    axes[0].set_title(f"Depth (axis points down), reference {DEPTH_REF:g} m dashed", fontsize=9)
    return fig, axes


def plot_fig4(runs, path, design_label):
    fig, axes = closed_loop_axes(
        runs, [lambda r: deg(r["pitch"]), lambda r: kw(r["power"]), lambda r: 100 * r["fill_fore_actual"]]
    )
    axes[1].set_ylabel("pitch [°]")
    axes[1].set_title("Pitch, positive nose up", fontsize=9)
    axes[2].set_ylabel("power [kW]")
    axes[2].set_title("Electrical power of both generators together", fontsize=9)
    axes[3].set_ylabel("fill [%]")
    axes[3].set_ylim(-5, 105)
    axes[3].set_title("Water fill of the chambers (both commanded alike by the controller)", fontsize=9)
    legend_right(axes[0], "flow speed")
    finish(fig, axes, f"Fig. 4: closed-loop depth control, turbulence intensity 10 % ({design_label})", path)


def plot_rated(runs, path, design_label):
    fig, axes = closed_loop_axes(
        runs,
        [lambda r: kw(r["power_1"]), lambda r: kw(r["thrust_1"]), lambda r: deg(r["blade_pitch_actual_1"])],
    )
    axes[1].axhline(RATED_POWER / 1e3, color="k", lw=0.8, ls="--", label="rated_power")
    axes[1].set_ylabel("power [kW]")
    axes[1].set_title("Electrical power of generator 1, rated power dashed", fontsize=9)
    axes[2].set_ylabel("thrust [kN]")
    axes[2].set_title("Thrust of rotor 1", fontsize=9)
    axes[3].set_ylabel("blade pitch [°]")
    axes[3].set_title("Actual blade pitch of rotor 1, positive towards feather", fontsize=9)
    legend_right(axes[0], "flow speed")
    finish(fig, axes, f"Fig. 4's cases with rated-power control, TI 10 % ({design_label})", path)


def plot_slides(runs, path, design_label):
    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    styles = {0.0: "-", 0.005: "--"}
    for (shear, ti), colour in zip(SLIDES, colours(len(SLIDES))):
        r = runs[(shear, ti)]
        t = r["time"] / 60
        label = f"shear {shear:g}, TI {100 * ti:.0f} %"
        kwargs = dict(color=colour, ls=styles[shear], lw=0.8, label=label)
        axes[0].plot(t, r["depth"], **kwargs)
        axes[1].plot(t, deg(r["pitch"]), **kwargs)
        axes[2].plot(t, kw(r["power"]), **kwargs)
    axes[0].invert_yaxis()
    axes[0].set_ylabel("depth [m]")
    axes[0].set_title("Depth (axis points down)", fontsize=9)
    axes[1].set_ylabel("pitch [°]")
    axes[1].set_title("Pitch, positive nose up", fontsize=9)
    axes[2].set_ylabel("power [kW]")
    axes[2].set_title("Electrical power of both generators together", fontsize=9)
    legend_right(axes[0], "case")
    finish(fig, axes, f"Slides: turbulence and shear, open loop, 50/50, 1.6 m/s ({design_label})", path)


# ------------------------------------------------------------------------------------------------
# The document
# ------------------------------------------------------------------------------------------------
def rewrite_blocks(doc, blocks, stamp):
    """Replaces the text between `<!-- paper:NAME begin -->` and `<!-- paper:NAME end -->` for
    each NAME of `blocks`; nothing outside the markers changes."""
    text = doc.read_text(encoding="utf-8")
    for name, lines in blocks.items():
        pattern = re.compile(
            rf"(<!-- paper:{re.escape(name)} begin -->)(.*?)(<!-- paper:{re.escape(name)} end -->)", re.S
        )
        if len(pattern.findall(text)) != 1:
            raise SystemExit(f"{doc}: expected one pair of paper:{name} begin/end markers")
        body = "\n".join([stamp, "", *lines])
        text = pattern.sub(lambda m: f"{m.group(1)}\n{body}\n{m.group(3)}", text)
    doc.write_text(text, encoding="utf-8")


# ------------------------------------------------------------------------------------------------
def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", type=pathlib.Path, default=ROOT / "target/fmu/DualRotorOCT.fmu")
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "target/paper")
    parser.add_argument("--doc", type=pathlib.Path, help="the page whose paper:... blocks are rewritten")
    parser.add_argument(
        "--figures", type=pathlib.Path, help="where the figures are copied for the doc (default: figures/ beside --doc)"
    )
    parser.add_argument(
        "--fit",
        default=str(PAPER_FIT),
        help="a second design file whose Table 3, Fig. 3 and Fig. 4 columns stand beside the built-in "
        "design's (default: %(default)s; 'none': the built-in design alone)",
    )
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes")
    return parser.parse_args()


def designs_to_run(fit):
    """The built-in design (every group) and, unless fit is 'none', the fit (FIT_GROUPS)."""
    designs = [
        dict(
            name="default",
            label="default",
            about="the built-in design (designs/seed.toml)",
            file="",
            groups=None,
        )
    ]
    if fit.lower() != "none":
        path = pathlib.Path(fit).resolve()
        if not path.is_file():
            raise SystemExit(f"--fit {fit}: no such design file")
        try:
            shown = path.relative_to(ROOT)
        except ValueError:
            shown = path
        designs.append(
            dict(
                name=path.stem,
                label=path.stem.replace("_", " "),
                about=f"`{shown}`",
                file=str(path),
                groups=FIT_GROUPS,
            )
        )
    return designs


def main():
    began = time.perf_counter()
    args = parse_args()
    if not args.fmu.is_file():
        raise SystemExit(f"{args.fmu} is missing: run `cargo xtask fmu` first")
    model_description = read_model_description(str(args.fmu))
    outputs = [v.name for v in model_description.modelVariables if v.causality == "output"]
    experiment = model_description.defaultExperiment
    step = float(experiment.stepSize) if experiment is not None and experiment.stepSize else 0.1
    if not np.isclose(SAMPLE / step, round(SAMPLE / step)):
        raise SystemExit(f"the communication step {step:g} s does not divide the {SAMPLE:g} s sampling")
    designs = designs_to_run(args.fit)

    all_cases = cases()
    jobs = []
    for design in designs:
        design["runs"] = {}
        # The built-in design's CSVs in --out, another's in --out/<its name>/.
        out_dir = args.out if not design["file"] else args.out / design["name"]
        out_dir.mkdir(parents=True, exist_ok=True)
        design["out"] = out_dir
        for case in all_cases:
            if design["groups"] is None or case["group"] in design["groups"]:
                # The worker gets the design's name and file only, not the runs gathered here.
                jobs.append([{"name": design["name"], "file": design["file"]}, case, None, step, outputs, out_dir])
    unzipdir = tempfile.mkdtemp(prefix="paper_fmu_")
    by_name = {d["name"]: d for d in designs}
    cpu = 0.0
    try:
        extract(str(args.fmu), unzipdir)  # once, for every worker
        for job in jobs:
            job[2] = unzipdir
        print(
            f"{len(jobs)} cases of {STOP_TIME:g} s ({', '.join(d['label'] for d in designs)}), "
            f"communication step {step:g} s, {args.jobs} worker processes"
        )
        with multiprocessing.Pool(processes=args.jobs) as pool:
            for done, (design, case, samples, messages, seconds) in enumerate(
                pool.imap_unordered(simulate, [tuple(j) for j in jobs]), 1
            ):
                design = by_name[design["name"]]
                design["runs"].setdefault(case["group"], {})[case["key"]] = samples
                if any("no static equilibrium" in message for _, message in messages):
                    FALLBACK.add((design["name"], case["group"], case["key"]))
                cpu += seconds
                print(f"  [{done:2d}/{len(jobs)}] {design['name']:<10} {case['name']:<28} {seconds:5.1f} s")
                for label, message in messages:
                    print(f"      [{label}] {message}")
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)

    plots = {
        "table3": plot_table3,
        "fig3": plot_fig3,
        "fig4": plot_fig4,
        "rated": plot_rated,
        "slides": plot_slides,
    }
    figures, pngs = [], []
    for group, draw in plots.items():
        for design in designs:
            if group not in design["runs"]:
                continue
            stem = group if not design["file"] else f"{group}_{design['name']}"
            path = args.out / f"{stem}.png"
            draw(design["runs"][group], path, design["label"])
            figures.append((stem, group, design))
            pngs.append(path)
            print(f"wrote {path}")

    blocks = {
        "table3": table3_block(designs),
        "fig3": fig3_block(designs),
        "closed-loop": closed_loop_block(designs),
        "rated": rated_block(designs[0]),
        "slides": slides_block(designs[0]),
        "figures": figures_block(figures),
    }
    for name, lines in blocks.items():
        print(f"\n[paper:{name}]")
        print("\n".join(lines))

    if args.doc is not None:
        figure_dir = args.figures or args.doc.parent / "figures"
        figure_dir.mkdir(parents=True, exist_ok=True)
        for png in pngs:
            shutil.copy2(png, figure_dir / png.name)
        stamp = (
            f"*Generated by `cargo xtask paper` on {datetime.date.today().isoformat()}; "
            "do not edit between the markers.*"
        )
        rewrite_blocks(args.doc, blocks, stamp)
        print(f"\nrewrote the paper:... blocks of {args.doc}; figures copied to {figure_dir}")

    print(f"wrote {len(jobs)} CSVs to {args.out}")
    print(
        f"python/paper.py: wall time {time.perf_counter() - began:.1f} s "
        f"({cpu:.1f} s of simulation over {args.jobs} processes)"
    )


if __name__ == "__main__":
    main()
