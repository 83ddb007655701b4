"""Calibration of a DualRotorOCT design: named constants of a design file fitted to targets on the
seed paper's cases through the packaged FMU, with scipy's least_squares, the cases in parallel on
a Dask LocalCluster; writes the fitted design file and a report of the fit.

Run by `cargo xtask calibrate`; by hand:
    .venv/bin/python python/calibrate.py --fmu target/fmu/DualRotorOCT.fmu \
        [--config designs/paper_fit.calibration.toml] [--output FILE] [--report DIR] [--workers N]

The configuration (TOML; designs/paper_fit.calibration.toml is the example):

    design = "seed.toml"        the start design file, relative to the configuration
    output = "paper_fit.toml"   the design file written (relative to the configuration; --output)
    name, description           the written design's `name` and `description`
    header = "..."              the written design's head comment (the tool adds how it was made)

    [fit]                       all optional
    margin = 0.25               aim inside every interval by this fraction of its scale (0)
    diff_step = 0.01            forward-difference step, a fraction of each constant's range
    max_evaluations = 40        of the residuals at a new point (least_squares' max_nfev)

    [[constant]]                one per fitted constant
    key = "wing.end_plate_factor"   a scalar key of the design file, "section.key"
    lower = 1.0, upper = 4.0        bounds; a number in the unit the design writes the key in, or
    start = 1.0                     "<number> <unit>" in that same unit; start: the design's value
    physical = false                whether the fitted value stays on physical ground
    note = "..."                    why, written above the key in the output

    [[target]]                  one per fitted quantity
    case = "table3_fill_0_0"        a case of python/paper.py (cases() names them all)
    output = "depth"                an output of the FMU
    at = 1200                       the sample at this time [s] (1 s samples, as paper.py's), or
    window = [120, 1200]            a window with statistic = "mean", "min", "max" or "std"
    unit = "m"                      of the numbers below (the output's own, deg, kW, MW, kN, MN)
    min = 13.5, max = 18.7          an interval, one side of one, or value = 75 with tolerance = 5
                                    or relative_tolerance = 0.1
    scale = 2.6                     residual scale (default: the interval's half-width; required
                                    for a one-sided interval)
    weight = 1.0                    optional
    label = "..."                   optional, for the report

The residual of a target is zero inside its interval (narrowed by margin·scale at each finite
end) and the signed distance to it over the scale outside, times the weight. Every evaluation
writes a variant of the start design (its text with the fitted keys' values replaced and the
tables named by absolute path) into a temporary directory and runs each case with design_file
set to it; a case runs only as far as its targets need. The Jacobian is taken by forward
differences in the constants scaled to their bounds, all of its columns' cases at once.
"""

import argparse
import datetime
import hashlib
import math
import os
import pathlib
import re
import shutil
import signal
import sys
import tempfile
import textwrap
import time
import tomllib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
DEFAULT_CONFIG = ROOT / "designs/paper_fit.calibration.toml"
DEFAULT_REPORT = ROOT / "target/calibrate"
# Target units other than the output's own: unit -> (the output's unit, factor to it).
UNITS = {
    "deg": ("rad", math.pi / 180),
    "kW": ("W", 1e3),
    "MW": ("W", 1e6),
    "kN": ("N", 1e3),
    "MN": ("N", 1e6),
}
STATISTICS = ("mean", "min", "max", "std")
# Significant digits of a fitted value in the design files written: the variants the fit runs
# and the output are the same text but for the tables' paths.
DIGITS = 7
COMMENT_WIDTH = 100


class ConfigError(SystemExit):
    pass


# ------------------------------------------------------------------------------------------------
# The configuration
# ------------------------------------------------------------------------------------------------
def _keys(where, table, required, optional=()):
    unknown = set(table) - set(required) - set(optional)
    if unknown:
        raise ConfigError(f"{where}: unknown keys {sorted(unknown)} (allowed: {sorted([*required, *optional])})")
    missing = [k for k in required if k not in table]
    if missing:
        raise ConfigError(f"{where}: missing {missing}")


def quantity(text):
    """(number, unit) of a design value: a bare number, or a string "<number> <unit>"."""
    if isinstance(text, bool):
        raise ValueError(f"{text!r} is not a number")
    if isinstance(text, (int, float)):
        return float(text), ""
    if isinstance(text, str):
        parts = text.split(None, 1)
        try:
            return float(parts[0]), (parts[1].strip() if len(parts) > 1 else "")
        except (ValueError, IndexError):
            pass
    raise ValueError(f"{text!r} is neither a number nor \"<number> <unit>\"")


def in_unit(where, value, unit):
    """A configuration's number in `unit` (the design's unit of the key), given bare or as
    "<number> <unit>" with that same unit."""
    try:
        number, given = quantity(value)
    except ValueError as error:
        raise ConfigError(f"{where}: {error}") from None
    if isinstance(value, str) and given != unit:
        raise ConfigError(f"{where}: {value!r} is not in {unit or 'no unit'!r}, the design's unit of the key")
    return number


def interval(where, target, unit_factor):
    """(lower, upper, scale) in the output's unit; a side may be ±inf."""
    has = {k for k in ("min", "max", "value", "tolerance", "relative_tolerance") if k in target}
    if "value" in has:
        if has & {"min", "max"} or len(has & {"tolerance", "relative_tolerance"}) != 1:
            raise ConfigError(f"{where}: value takes exactly one of tolerance or relative_tolerance, and no min or max")
        value = float(target["value"])
        half = float(target["tolerance"]) if "tolerance" in has else abs(value) * float(target["relative_tolerance"])
        lower, upper = value - half, value + half
    elif has & {"min", "max"} and not has & {"tolerance", "relative_tolerance"}:
        lower, upper = float(target.get("min", -math.inf)), float(target.get("max", math.inf))
    else:
        raise ConfigError(f"{where}: give min and/or max, or value with tolerance or relative_tolerance")
    if not lower <= upper:
        raise ConfigError(f"{where}: the interval [{lower}, {upper}] is empty")
    if "scale" in target:
        scale = float(target["scale"])
    elif math.isfinite(lower) and math.isfinite(upper) and upper > lower:
        scale = (upper - lower) / 2
    else:
        raise ConfigError(f"{where}: a one-sided or zero-width interval needs a scale")
    if not scale > 0:
        raise ConfigError(f"{where}: scale must be positive")
    return lower * unit_factor, upper * unit_factor, scale * unit_factor


def load_config(path, paper_cases, output_units):
    """The checked configuration: paths resolved, constants and targets in the design's and the
    outputs' units."""
    try:
        config = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as error:
        raise ConfigError(f"{path}: {error}") from None
    _keys(str(path), config, ("design", "constant", "target"), ("output", "name", "description", "header", "fit"))
    base = path.parent
    fit = config.get("fit", {})
    _keys(f"{path} [fit]", fit, (), ("margin", "diff_step", "max_evaluations"))
    settings = {
        "margin": float(fit.get("margin", 0.0)),
        "diff_step": float(fit.get("diff_step", 0.01)),
        "max_evaluations": int(fit.get("max_evaluations", 40)),
    }
    if not 0 <= settings["margin"] < 1 or not 0 < settings["diff_step"] < 0.5 or settings["max_evaluations"] < 1:
        raise ConfigError(f"{path} [fit]: margin in [0, 1), diff_step in (0, 0.5), max_evaluations ≥ 1")
    design = Design((base / config["design"]).resolve())

    constants = []
    for i, c in enumerate(config["constant"]):
        where = f"{path} constant {i + 1}"
        _keys(where, c, ("key", "lower", "upper", "physical", "note"), ("start",))
        key = c["key"]
        where = f"{path} constant {key}"
        if key in {k["key"] for k in constants}:
            raise ConfigError(f"{where}: fitted twice")
        value, unit = design.value(key)
        lower, upper = in_unit(f"{where} lower", c["lower"], unit), in_unit(f"{where} upper", c["upper"], unit)
        start = in_unit(f"{where} start", c["start"], unit) if "start" in c else value
        if not lower < upper or not lower <= start <= upper:
            raise ConfigError(f"{where}: needs lower < upper and the start {start} within [{lower}, {upper}]")
        if not isinstance(c["physical"], bool):
            raise ConfigError(f"{where}: physical is true or false")
        constants.append(
            dict(key=key, unit=unit, design=value, start=start, lower=lower, upper=upper,
                 physical=c["physical"], note=" ".join(str(c["note"]).split()))
        )

    targets = []
    for i, t in enumerate(config["target"]):
        where = f"{path} target {i + 1}"
        _keys(
            where, t, ("case", "output"),
            ("at", "window", "statistic", "unit", "min", "max", "value", "tolerance", "relative_tolerance",
             "scale", "weight", "label"),
        )
        if t["case"] not in paper_cases:
            raise ConfigError(f"{where}: no case {t['case']!r} in python/paper.py; its cases: {', '.join(paper_cases)}")
        if t["output"] not in output_units:
            raise ConfigError(f"{where}: {t['output']!r} is not an output of the FMU")
        own = output_units[t["output"]]
        unit = t.get("unit", own)
        if unit == own:
            factor = 1.0
        elif unit in UNITS and UNITS[unit][0] == own:
            factor = UNITS[unit][1]
        else:
            raise ConfigError(f"{where}: unit {unit!r} for {t['output']} [{own}]: use {own!r} or one of "
                              f"{[u for u, (base_unit, _) in UNITS.items() if base_unit == own]}")
        if ("at" in t) == ("window" in t) or ("window" in t) != ("statistic" in t):
            raise ConfigError(f"{where}: give at (a time), or window = [from, to] with statistic")
        if "window" in t:
            window = [float(x) for x in t["window"]]
            if len(window) != 2 or not 0 <= window[0] < window[1] or t["statistic"] not in STATISTICS:
                raise ConfigError(f"{where}: window = [from, to] with 0 ≤ from < to, statistic one of {STATISTICS}")
            end = window[1]
        else:
            window, end = None, float(t["at"])
        if not 0 <= end <= paper_cases[t["case"]]:
            raise ConfigError(f"{where}: {end} s is outside the case's 0–{paper_cases[t['case']]:g} s")
        lower, upper, scale = interval(where, t, factor)
        weight = float(t.get("weight", 1.0))
        if not weight > 0:
            raise ConfigError(f"{where}: weight must be positive")
        when = f"at {end:g} s" if window is None else f"{t['statistic']} over {window[0]:g}–{window[1]:g} s"
        targets.append(
            dict(case=t["case"], output=t["output"], at=None if window else end, window=window,
                 statistic=t.get("statistic"), end=end, unit=unit, factor=factor, lower=lower, upper=upper,
                 scale=scale, weight=weight, when=when, label=t.get("label", f"{t['case']} {t['output']} {when}"))
        )
    if not constants or not targets:
        raise ConfigError(f"{path}: needs at least one constant and one target")
    output = (base / config["output"]).resolve() if "output" in config else None
    return dict(
        path=path, design=design, constants=constants, targets=targets, output=output,
        name=config.get("name"), description=config.get("description"), header=config.get("header", ""),
        **settings,
    )


# ------------------------------------------------------------------------------------------------
# Design files
# ------------------------------------------------------------------------------------------------
# `key = value  # comment` on one line: a quoted string or a bare token as the value.
LINE = re.compile(r'^(?P<key>[A-Za-z0-9_]+)(?P<eq>\s*=\s*)(?P<value>"[^"]*"|[^\s#\[]+)(?P<rest>\s*(?:#.*)?)$')
SECTION = re.compile(r"^\[(?P<name>[A-Za-z0-9_.]+)\]\s*(?:#.*)?$")


class Design:
    """A design file's text, its values by "section.key" and the lines that hold them."""

    def __init__(self, path):
        self.path = path
        try:
            self.text = path.read_text(encoding="utf-8")
            self.data = tomllib.loads(self.text)
        except (OSError, tomllib.TOMLDecodeError) as error:
            raise ConfigError(f"design file {path}: {error}") from None
        self.lines = self.text.splitlines()
        self.where = {}  # "section.key" (or "key" at the top) -> line index
        section = ""
        for i, line in enumerate(self.lines):
            head = SECTION.match(line.strip())
            if head:
                section = head["name"]
                continue
            m = LINE.match(line.strip())
            if m:
                self.where[f"{section}.{m['key']}" if section else m["key"]] = i
        # Table files: strings naming a .csv, relative to the design file.
        self.tables = {k for k, i in self.where.items() if LINE.match(self.lines[i].strip())["value"].endswith('.csv"')}

    def raw(self, key):
        node = self.data
        for part in key.split("."):
            if not isinstance(node, dict) or part not in node:
                raise ConfigError(f"design file {self.path}: no key {key}")
            node = node[part]
        return node

    def value(self, key):
        """(number, unit) of a scalar key."""
        raw = self.raw(key)
        if key not in self.where:
            raise ConfigError(f"design file {self.path}: {key} is not a one-line `key = value`")
        try:
            return quantity(raw)
        except ValueError as error:
            raise ConfigError(f"design file {self.path}: {key}: {error}: only scalars can be fitted") from None

    def render(self, values, tables_from, notes=None, head=None, name=None, description=None):
        """The text with values {key: (number, unit)} replaced, each table named relative to
        tables_from (a directory) or absolutely (None), `notes` {key: (comment lines above it, its
        trailing comment)} replacing the key's own trailing comment, and the leading comment block
        replaced by `head` (comment lines) if given."""
        lines = list(self.lines)
        replaced = {}
        for key, (number, unit) in values.items():
            replaced[key] = format_value(number, unit)
        if name is not None:
            replaced["name"] = toml_string(name)
        if description is not None:
            replaced["description"] = toml_string(description)
        for key in self.tables:
            table = (self.path.parent / self.raw(key)).resolve()
            shown = str(table) if tables_from is None else os.path.relpath(table, tables_from)
            replaced[key] = toml_string(pathlib.PurePath(shown).as_posix())
        above = {}
        for key, text in replaced.items():
            if key not in self.where:
                raise ConfigError(f"design file {self.path}: no one-line key {key}")
            i = self.where[key]
            indent = lines[i][: len(lines[i]) - len(lines[i].lstrip())]
            m = LINE.match(lines[i].strip())
            rest = m["rest"]
            column = len(m["key"] + m["eq"] + m["value"]) + len(rest) - len(rest.lstrip())
            if notes and key in notes:
                comment, trailing = notes[key]
                above[i] = [f"{indent}# {line}".rstrip() for line in comment]
                rest = f"  # {trailing}" if trailing else ""
            if rest.strip():
                # The trailing comment in the column of the line's own, where the new value leaves room.
                rest = " " * max(2, column - len(m["key"] + m["eq"] + text)) + rest.lstrip()
            lines[i] = f"{indent}{m['key']}{m['eq']}{text}{rest}"
        out = []
        body = lines
        if head is not None:
            first = next((j for j, line in enumerate(lines) if line.strip() and not line.lstrip().startswith("#")), 0)
            out = [f"# {line}".rstrip() for line in head] + [""]
            body = lines[first:]
            offset = first
        else:
            offset = 0
        for j, line in enumerate(body):
            out += above.get(j + offset, [])
            out.append(line)
        text = "\n".join(out) + "\n"
        # What was written reads back as meant.
        data = tomllib.loads(text)
        for key, (number, unit) in values.items():
            node = data
            for part in key.split("."):
                node = node[part]
            if quantity(node)[1] != unit or not math.isclose(quantity(node)[0], float(format_number(number))):
                raise RuntimeError(f"{key}: wrote {node!r} for {number} {unit}")
        return text


def format_number(x):
    text = f"{x:.{DIGITS}g}"
    return text if any(c in text for c in ".en") else text + ".0"


def format_value(number, unit):
    return f'"{format_number(number)} {unit}"' if unit else format_number(number)


def toml_string(text):
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


# ------------------------------------------------------------------------------------------------
# One case on a Dask worker
# ------------------------------------------------------------------------------------------------
_EXTRACTED = {}  # the FMU's SHA-256 -> where this worker process extracted it


def dask_setup(_worker):
    """Dask's preload hook: the worker ignores SIGINT (a Ctrl-C reaches the whole process group;
    the calibration's own process stops the cluster)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def run_case(fmu_path, fmu_digest, step, case_name, design_file, outputs, stop_time):
    """Runs one case of python/paper.py with design_file set; returns (samples {name: array} with
    time, every 1 s as paper.py samples them; the FMU's warnings and errors; an error text or
    None; seconds)."""
    import paper
    from fmpy import extract

    began = time.perf_counter()
    if fmu_digest not in _EXTRACTED:
        _EXTRACTED[fmu_digest] = extract(str(fmu_path), unzipdir=tempfile.mkdtemp(prefix="calibrate_fmu_"))
    case = {c["name"]: c for c in paper.cases()}[case_name]
    logged = []

    def logger(_component, _instance, status, _category, message):
        if status > 0:  # above fmi2OK
            logged.append(message.decode("utf-8", "replace"))

    try:
        samples = paper.sample(
            case, _EXTRACTED[fmu_digest], step, outputs, start={"design_file": design_file},
            stop_time=stop_time, logger=logger,
        )
    except Exception as error:  # noqa: BLE001 - the FMU refused the design or failed: say why
        return None, logged, f"{type(error).__name__}: {error}", time.perf_counter() - began
    return {name: np.array(samples[name]) for name in ("time", *outputs)}, logged, None, time.perf_counter() - began


# ------------------------------------------------------------------------------------------------
# Targets and residuals
# ------------------------------------------------------------------------------------------------
def target_value(target, samples):
    """The target's quantity from a case's samples, in the output's unit."""
    t, y = samples["time"], samples[target["output"]]
    if target["window"] is None:
        i = np.flatnonzero(np.abs(t - target["at"]) < 1e-6)
        if not len(i):
            raise ConfigError(f"{target['label']}: no sample at {target['at']} s (samples every 1 s)")
        return float(y[i[-1]])
    a, b = target["window"]
    inside = y[(t >= a - 1e-6) & (t <= b + 1e-6)]
    return float(getattr(np, target["statistic"])(inside))


def residual(target, value, margin=0.0):
    """Zero inside the interval narrowed by margin·scale at each finite end, else the signed
    distance to it over the scale (positive above), times the weight."""
    lower = target["lower"] + margin * target["scale"]
    upper = target["upper"] - margin * target["scale"]
    if lower > upper:  # a margin wider than the interval aims at its middle
        lower = upper = (target["lower"] + target["upper"]) / 2
    if value < lower:
        r = (value - lower) / target["scale"]
    elif value > upper:
        r = (value - upper) / target["scale"]
    else:
        r = 0.0
    return target["weight"] * r


def met(target, value):
    return target["lower"] <= value <= target["upper"]


class Evaluator:
    """Runs designs (vectors of the constants) on the cluster: every case the targets need, each
    only as far as its targets' latest time; results kept by the design file's text."""

    def __init__(self, client, fmu, step, config, workdir):
        self.client, self.config, self.workdir, self.step = client, config, workdir, step
        self.fmu = str(fmu)
        self.digest = hashlib.sha256(fmu.read_bytes()).hexdigest()
        self.cases = {}
        for t in config["targets"]:
            need = self.cases.setdefault(t["case"], {"outputs": [], "stop": 0.0})
            if t["output"] not in need["outputs"]:
                need["outputs"].append(t["output"])
            need["stop"] = max(need["stop"], t["end"])
        self.results = {}  # design text hash -> {"values", "residuals", "messages", "seconds"}
        self.history = []  # (x, cost) of every new design, in order
        self.runs = 0
        self.run_seconds = 0.0

    def text(self, x):
        values = {c["key"]: (v, c["unit"]) for c, v in zip(self.config["constants"], x)}
        return self.config["design"].render(values, tables_from=None)

    def evaluate(self, xs, files=None):
        """The result of each design of xs (or of each design file of files), running the new
        ones in parallel."""
        keys, todo = [], {}
        for i, x in enumerate(xs if files is None else files):
            if files is None:
                text = self.text(x)
                key = hashlib.sha256(text.encode()).hexdigest()[:16]
                path = self.workdir / f"design_{key}.toml"
                if key not in self.results and not path.exists():
                    path.write_text(text, encoding="utf-8")
            else:
                path = pathlib.Path(x).resolve()
                key = "file:" + str(path)
            keys.append(key)
            if key not in self.results and key not in todo:
                todo[key] = (None if files is not None else np.array(x, dtype=float), str(path))
        futures = {}
        for key, (_, path) in todo.items():
            for case, need in self.cases.items():
                futures[(key, case)] = self.client.submit(
                    run_case, self.fmu, self.digest, self.step, case, path, need["outputs"], need["stop"], pure=False
                )
        gathered = dict(zip(futures, self.client.gather(list(futures.values()))))
        for key, (x, path) in todo.items():
            samples, messages, seconds = {}, {}, 0.0
            for case in self.cases:
                data, logged, error, spent = gathered[(key, case)]
                seconds += spent
                if error is not None:
                    raise SystemExit(f"case {case} with design file {path} failed: {error}; the FMU said: {logged}")
                samples[case] = data
                if logged:
                    messages[case] = list(dict.fromkeys(logged))
            values = [target_value(t, samples[t["case"]]) for t in self.config["targets"]]
            fitted = [residual(t, v, self.config["margin"]) for t, v in zip(self.config["targets"], values)]
            exact = [residual(t, v) for t, v in zip(self.config["targets"], values)]
            self.results[key] = dict(values=values, residuals=np.array(fitted), exact=exact, messages=messages)
            self.runs += len(self.cases)
            self.run_seconds += seconds
            if x is not None:
                self.history.append((x, 0.5 * float(np.sum(np.square(fitted)))))
        return [self.results[k] for k in keys]


# ------------------------------------------------------------------------------------------------
# The fit
# ------------------------------------------------------------------------------------------------
def fit(evaluator, config, log=print):
    """least_squares over the constants scaled to [0, 1] by their bounds; returns (x, its result,
    least_squares' OptimizeResult)."""
    from scipy.optimize import least_squares

    constants = config["constants"]
    lower = np.array([c["lower"] for c in constants])
    span = np.array([c["upper"] for c in constants]) - lower
    h = config["diff_step"]

    def physical(z):
        return lower + np.clip(z, 0.0, 1.0) * span

    def show(x):
        return ", ".join(f"{c['key']} {format_number(v)}" for c, v in zip(constants, x))

    def residuals(z):
        x = physical(z)
        result = evaluator.evaluate([x])[0]
        cost = 0.5 * float(np.sum(np.square(result["residuals"])))
        log(f"  design {len(evaluator.history):3d}: {show(x)}: cost {cost:.4g}")
        return result["residuals"]

    def jacobian(z):
        # Forward differences, backward at an upper bound; every column's cases at once.
        steps = np.where(z + h <= 1.0, h, -h)
        points = [z + steps[j] * np.eye(len(z))[j] for j in range(len(z))]
        base, *moved = evaluator.evaluate([physical(z)] + [physical(p) for p in points])
        log(f"  Jacobian at design {len(evaluator.history):3d} ({len(z)} columns)")
        return np.column_stack([(m["residuals"] - base["residuals"]) / s for m, s in zip(moved, steps)])

    z0 = (np.array([c["start"] for c in constants]) - lower) / span
    solution = least_squares(
        residuals, z0, jac=jacobian, bounds=(0.0, 1.0), method="trf", x_scale=1.0,
        max_nfev=config["max_evaluations"], xtol=1e-6, ftol=1e-8, gtol=1e-10,
    )
    return physical(solution.x), solution


# ------------------------------------------------------------------------------------------------
# Output: the design file and the report
# ------------------------------------------------------------------------------------------------
def shown(value, target, digits=2):
    return minus(f"{value / target['factor']:.{digits}f}")


def interval_text(target):
    lo, hi, f = target["lower"] / target["factor"], target["upper"] / target["factor"], target["unit"]
    if math.isinf(lo):
        return minus(f"≤ {hi:g} {f}")
    if math.isinf(hi):
        return minus(f"≥ {lo:g} {f}")
    return minus(f"{lo:g} to {hi:g} {f}" if lo < 0 else f"{lo:g}–{hi:g} {f}")


def relative(path):
    """A path as the repository names it, else absolute."""
    try:
        return path.resolve().relative_to(ROOT).as_posix()
    except ValueError:
        return str(path.resolve())


def plural(n, word):
    return f"{n} {word}{'' if n == 1 else 's'}"


def wrap(text):
    """Comment lines of a design file (without the "# "), paths and hyphenated words kept whole."""
    return textwrap.wrap(text, COMMENT_WIDTH - 2, break_long_words=False, break_on_hyphens=False)


def written(raw):
    """A design value as a design file writes it."""
    return raw if isinstance(raw, str) else format_number(raw)


def cell(text):
    """Text for a Markdown table's cell."""
    return str(text).replace("|", "\\|")


def minus(text):
    return text.replace("-", "−")


def output_text(config, x, result):
    """The fitted design file: the start design's text with the fitted values, each with its
    note above it, tables relative to the output, and a head saying how it was made."""
    design, output = config["design"], config["output"]
    values, notes = {}, {}
    for c, v in zip(config["constants"], x):
        values[c["key"]] = (v, c["unit"])
        label = "physical" if c["physical"] else "LEAVES PHYSICAL GROUND"
        notes[c["key"]] = (
            wrap(f"FITTED ({label}): {c['note']}"),
            f"FITTED; {relative(design.path)}: {written(design.raw(c['key']))}",
        )
    head = [*config["header"].strip().splitlines(), ""] if config["header"].strip() else []
    made = (
        f"Written by `cargo xtask calibrate` (python/calibrate.py) from "
        f"{relative(config['path'])}: the design {relative(design.path)} with "
        f"{plural(len(x), 'constant')} fitted (FITTED below, each labelled physical or LEAVES PHYSICAL "
        f"GROUND, with why) to {plural(len(config['targets']), 'target')} on the seed paper's cases "
        "through the FMU. The targets, as this file meets them:"
    )
    head += wrap(made)
    for t, v in zip(config["targets"], result["values"]):
        head.append(f"  {t['label']}: {shown(v, t)} {t['unit']} ({'met' if met(t, v) else 'MISSED'})")
    head += [
        "",
        *wrap(
            "Every other value is the start design's. The format is the one the head of "
            "designs/seed.toml describes; the tables are named relative to this file."
        ),
    ]
    return design.render(
        values, tables_from=output.parent, notes=notes, head=head, name=config["name"],
        description=config["description"],
    )


def report_text(config, before, after, x, solution, evaluator, timing, fmu, output):
    lines = [
        "# Calibration report",
        "",
        f"`python/calibrate.py`, {datetime.datetime.now().isoformat(timespec='seconds')}: configuration "
        f"`{relative(config['path'])}`, start design `{relative(config['design'].path)}`, written "
        f"`{relative(output)}`; FMU `{relative(fmu)}` (SHA-256 {evaluator.digest[:12]}…).",
        "",
        f"least_squares (trf): {solution.message} ({solution.nfev} evaluations of the residuals, "
        f"{solution.njev} Jacobians); {plural(len(evaluator.history), 'design')}, "
        f"{plural(evaluator.runs, 'case run')} ({evaluator.run_seconds:.0f} s of simulation) on "
        f"{plural(timing['workers'], 'Dask worker')}; "
        f"wall time {timing['fit']:.0f} s for the fit, {timing['total']:.0f} s in all. Margin "
        f"{config['margin']:g} (the fit aims inside each interval by this fraction of its scale), "
        f"difference step {config['diff_step']:g} of each constant's range.",
        "",
        "## Constants",
        "",
        "| key | unit | start design | fit start | bounds | fitted | physical | note |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c, v in zip(config["constants"], x):
        lines.append(
            f"| `{c['key']}` | {c['unit'] or '1'} | {written(config['design'].raw(c['key']))} "
            f"| {format_number(c['start'])} | {minus(format_number(c['lower']))} to {minus(format_number(c['upper']))} "
            f"| **{minus(format_number(v))}** | {'yes' if c['physical'] else '**no**'} | {cell(c['note'])} |"
        )
    lines += [
        "",
        "## Targets",
        "",
        "Residual: zero inside the interval, else the signed distance to it over the scale (the "
        "fit's own residuals aim inside by the margin). *Before*: the start design as it is; "
        "*after*: the written design file, run again.",
        "",
        "| target | case | output | when | interval | scale | before | residual | after | residual | met |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for i, t in enumerate(config["targets"]):
        lines.append(
            f"| {cell(t['label'])} | `{t['case']}` | `{t['output']}` | {t['when']} | {interval_text(t)} "
            f"| {shown(t['scale'], t, 3)} {t['unit']} | {shown(before['values'][i], t)} "
            f"| {minus(format(before['exact'][i], '.3f'))} | {shown(after['values'][i], t)} "
            f"| {minus(format(after['exact'][i], '.3f'))} | {'yes' if met(t, after['values'][i]) else '**no**'} |"
        )
    lines += [
        "",
        f"Cost ½Σr² against the intervals: before {0.5 * sum(r * r for r in before['exact']):.4g}, "
        f"after {0.5 * sum(r * r for r in after['exact']):.4g}.",
        "",
        "## Designs evaluated",
        "",
        "| # | " + " | ".join(f"`{c['key']}`" for c in config["constants"]) + " | cost (with margin) |",
        "|---|" + "---|" * (len(config["constants"]) + 1),
    ]
    for i, (xi, cost) in enumerate(evaluator.history, 1):
        lines.append(f"| {i} | " + " | ".join(minus(format_number(v)) for v in xi) + f" | {cost:.4g} |")
    notes = [(label, case, m) for label, r in (("before", before), ("after", after)) for case, m in r["messages"].items()]
    if notes:
        lines += ["", "## The FMU's warnings", ""]
        lines += [f"- {label}, `{case}`: " + " | ".join(m) for label, case, m in notes]
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------------------------------
class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows an option's default unless it has none."""

    def _get_help_string(self, action):
        return action.help if action.default is None else super()._get_help_string(action)


def parse_args(argv):
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0].replace("\n", " "),
        epilog="The configuration's keys are described at the head of python/calibrate.py; "
        "designs/paper_fit.calibration.toml is an example.",
        formatter_class=HelpFormatter,
    )
    parser.add_argument("--fmu", type=pathlib.Path, default=ROOT / "target/fmu/DualRotorOCT.fmu", help="the FMU")
    parser.add_argument("--config", type=pathlib.Path, default=DEFAULT_CONFIG, help="the calibration (TOML)")
    parser.add_argument("--output", type=pathlib.Path, help="the design file written (default: the config's output)")
    parser.add_argument("--report", type=pathlib.Path, default=DEFAULT_REPORT, help="directory of report.md")
    parser.add_argument(
        "--workers", type=int, default=len(os.sched_getaffinity(0)), help="LocalCluster size (this machine's cores)"
    )
    return parser.parse_args(argv)


def connect(workers):
    """A LocalCluster (cluster.py) whose workers preload this module."""
    import cluster

    return cluster.local_client(workers, "calibrate")


def main(argv=None):
    began = time.perf_counter()
    args = parse_args(argv)
    if not args.fmu.is_file():
        raise SystemExit(f"{args.fmu} is missing: run `cargo xtask fmu` first")
    import paper
    from fmpy import read_model_description

    model_description = read_model_description(str(args.fmu))
    output_units = {
        v.name: (v.unit or (v.declaredType.unit if v.declaredType else None) or "1")
        for v in model_description.modelVariables
        if v.causality == "output" and v.type == "Real"
    }
    experiment = model_description.defaultExperiment
    step = float(experiment.stepSize) if experiment is not None and experiment.stepSize else 0.1
    paper_cases = {c["name"]: paper.STOP_TIME for c in paper.cases()}
    config = load_config(args.config.resolve(), paper_cases, output_units)
    output = (args.output.resolve() if args.output else config["output"])
    if output is None:
        raise SystemExit(f"{args.config}: no output; give --output")
    config["output"] = output
    args.report.mkdir(parents=True, exist_ok=True)
    print(
        f"{len(config['constants'])} constants, {len(config['targets'])} targets on "
        f"{len({t['case'] for t in config['targets']})} cases; start design {relative(config['design'].path)}",
        flush=True,
    )
    workdir = pathlib.Path(tempfile.mkdtemp(prefix="calibrate_"))
    try:
        with connect(args.workers) as client:
            workers = len(client.scheduler_info()["workers"])
            evaluator = Evaluator(client, args.fmu, step, config, workdir)
            before = evaluator.evaluate(None, files=[config["design"].path])[0]
            clock = time.perf_counter()
            x, solution = fit(evaluator, config, log=lambda text: print(text, flush=True))
            fit_seconds = time.perf_counter() - clock
            output.parent.mkdir(parents=True, exist_ok=True)
            best = evaluator.evaluate([x])[0]
            output.write_text(output_text(config, x, best), encoding="utf-8")
            after = evaluator.evaluate(None, files=[output])[0]
            # The file's head states what the written file gives: run it, then write it again.
            output.write_text(output_text(config, x, after), encoding="utf-8")
    finally:
        shutil.rmtree(workdir, ignore_errors=True)
    timing = {"fit": fit_seconds, "total": time.perf_counter() - began, "workers": workers}
    report = args.report / "report.md"
    report.write_text(
        report_text(config, before, after, x, solution, evaluator, timing, args.fmu, output), encoding="utf-8"
    )
    for c, v in zip(config["constants"], x):
        print(f"{c['key']:<24} {format_number(c['design']):>12} -> {format_number(v):>12} {c['unit']}")
    missed = 0
    for t, v, r in zip(config["targets"], after["values"], after["exact"]):
        missed += not met(t, v)
        print(f"{t['label']:<52} {shown(v, t):>9} {t['unit']:<4} in {interval_text(t):<18} residual {r:.3f}")
    print(f"wrote {relative(output)} and {relative(report)}")
    print(f"python/calibrate.py: wall time {timing['total']:.1f} s (fit {fit_seconds:.1f} s) on {plural(workers, 'worker')}")
    return 1 if missed else 0


if __name__ == "__main__":
    # The workers import this module by name (as the LocalCluster's preload): run its main, not
    # __main__'s copy, so that run_case pickles as calibrate.run_case.
    import calibrate

    sys.exit(calibrate.main())
