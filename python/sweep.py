"""A parameter sweep of the DualRotorOCT FMU on Dask: the Cartesian product of the given values,
one row of results per case (values at the end of the run and statistics over a window of it),
per-case time series and summary plots.

Run by `cargo xtask sweep`; by hand: .venv/bin/python python/sweep.py --speeds 1.0,1.6,2.2
--fills 0.5:0.5,1:1 --seeds 1,2 --ti 0.1 --duration 1200 [--stats-from 600] [--set NAME=V1,V2 ...]
[--workers N | --scheduler ADDRESS] [--out DIR]. An axis not given takes the FMU's start value:
without --ti that is turbulence_intensity 0, no turbulence, and the seeds make no difference.

Each finished case is kept in DIR/cases/ under a hash of its values, of the run's settings and of
the FMU (its GUID and the SHA-256 of its binary), so a rerun with the same --out runs only the
cases that are missing, or that another build of the FMU ran; results.* and timeseries.parquet
are assembled from DIR/cases/ at the end of every run. A case whose FMI call fails is recorded
with the call's status and the FMU's message, a case the FMU warned about with status warning and
the message; the sweep goes on. Ctrl-C stops the sweep, keeping the finished cases: the same
command resumes it.
"""

import argparse
import hashlib
import itertools
import json
import math
import os
import pathlib
import sys
import time
import zipfile

import pyarrow as pa
import pyarrow.csv
import pyarrow.parquet as pq
from dask.distributed import Client, as_completed
from fmpy import read_model_description
from tqdm import tqdm

import cluster
import sweep_case
import sweep_plots

ROOT = pathlib.Path(__file__).resolve().parents[1]
DEFAULT_FMU = ROOT / "target/fmu/DualRotorOCT.fmu"
# Swept columns named for the sweep rather than for the FMU variable they set.
ALIASES = {"seed": "turbulence_seed"}
# The statistics over the window: (column suffix, unit, what of).
STATISTICS = [
    ("depth", "m", "depth, positive down"),
    ("pitch_deg", "deg", "pitch in degrees (the FMU's pitch is in radians), positive nose up"),
    ("power", "W", "electrical power of both generators"),
    ("tension", "N", "cable_tension_top, the cable's force on the body at the attachment point"),
]
WINDOW = "over every 0.1 s step from stats_from to the end of the run"
# The result columns after the swept ones: (name, type, unit, description); the units are the FMU's
# but for the pitch's degrees (the time series keep the FMU's radians).
RESULTS = [
    ("final_depth", pa.float64(), "m", "depth at the end of the run, positive down"),
    ("final_pitch_deg", pa.float64(), "deg", "pitch at the end of the run in degrees, positive nose up"),
    ("stats_from", pa.float64(), "s", "start of the window of the statistics (its end is the run's)"),
    *(
        (f"{stat}_{name}", pa.float64(), unit, f"{label} of {what} {WINDOW}")
        for name, unit, what in STATISTICS
        for stat, label in (
            ("mean", "mean"),
            ("std", "standard deviation (population, ddof 0)"),
            ("min", "minimum"),
            ("max", "maximum"),
        )
    ),
    (
        "mean_hub_flow_speed",
        pa.float64(),
        "m/s",
        f"mean of (hub_flow_speed_1 + hub_flow_speed_2)/2, the current the rotors met, {WINDOW}",
    ),
    (
        "status",
        pa.string(),
        "",
        "ok, warning (the FMU warned and the run went on: read the message), or the FMI status of the call that failed",
    ),
    ("message", pa.string(), "", "what the FMU logged at fmi2Warning or worse (else FMPy's exception text)"),
    ("fmu_guid", pa.string(), "", "the FMU's GUID, from its modelDescription.xml"),
    ("fmu_binary_sha256", pa.string(), "", "SHA-256 of the FMU's binaries/linux64 library"),
]
SERIES_UNITS = {"time": "s", "depth": "m", "pitch": "rad", "power": "W", "cable_tension_top": "N"}
# The exit status of a sweep stopped by Ctrl-C, as a shell reports a process SIGINT ended.
INTERRUPTED = 130


def start_values(fmu):
    """The FMU's start values by variable name (text, as in its model description); {} if the
    file is missing (main then says so)."""
    if not fmu.is_file():
        return {}
    return {v.name: v.start for v in read_model_description(str(fmu)).modelVariables if v.start is not None}


def paragraphs(text):
    return [" ".join(p.split()) for p in text.strip().split("\n\n")]


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows an option's default unless it has none (None, or an empty list)."""

    def _get_help_string(self, action):
        if action.default is None or action.default == []:
            return action.help
        return super()._get_help_string(action)


def parse_args(argv):
    # The axes' defaults are the FMU's start values, read before the parser is built so that
    # --help shows them.
    early = argparse.ArgumentParser(add_help=False)
    early.add_argument("--fmu", type=pathlib.Path, default=DEFAULT_FMU)
    starts = start_values(early.parse_known_args(argv)[0].fmu)
    fills = f"{starts['fill_fore']}:{starts['fill_aft']}" if {"fill_fore", "fill_aft"} <= starts.keys() else None

    parser = argparse.ArgumentParser(
        description=paragraphs(__doc__)[0],
        epilog=paragraphs(__doc__)[-1],
        formatter_class=HelpFormatter,
    )
    fmu_default = " (default: the FMU's start value, %(default)s)"
    parser.add_argument("--fmu", type=pathlib.Path, default=DEFAULT_FMU, help="the FMU to run")
    parser.add_argument(
        "--speeds", default=starts.get("flow_speed"), help="flow_speed values [m/s], comma-separated" + fmu_default
    )
    parser.add_argument("--fills", default=fills, help="fill_fore:fill_aft pairs, comma-separated" + fmu_default)
    parser.add_argument(
        "--seeds", default=starts.get("turbulence_seed"), help="turbulence_seed values, comma-separated" + fmu_default
    )
    parser.add_argument(
        "--ti",
        default=starts.get("turbulence_intensity"),
        help="turbulence_intensity values (fractions: 0.1 is 10 %%), comma-separated" + fmu_default,
    )
    parser.add_argument("--duration", type=float, default=1200.0, help="simulated time per case [s]")
    parser.add_argument(
        "--stats-from",
        type=float,
        metavar="SECONDS",
        help="start of the window of the statistics (mean_*, std_*, min_*, max_*) [s] (default: half the duration)",
    )
    parser.add_argument(
        "--output-interval", type=float, default=1.0, help="sampling interval of timeseries.parquet [s]"
    )
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=V1,V2",
        help="sweep any other parameter or input too (repeatable)",
    )
    parser.add_argument(
        "--workers", type=int, default=len(os.sched_getaffinity(0)), help="LocalCluster size (this machine's cores)"
    )
    parser.add_argument("--scheduler", help="address of a running Dask scheduler to use instead of a LocalCluster")
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "target/sweep", help="output directory")
    args = parser.parse_args(argv)

    for name in ("duration", "output_interval"):
        if not (steps(getattr(args, name)) or 0) > 0:
            parser.error(f"--{name.replace('_', '-')} must be a positive multiple of the {sweep_case.STEP} s step")
    if args.stats_from is None:
        # Half the run, on a step (round-tripped through text: 15.0, not 15.000000000000002).
        args.stats_from = float(f"{steps(args.duration) // 2 * sweep_case.STEP:.10g}")
    elif steps(args.stats_from) is None or not 0 <= args.stats_from <= args.duration:
        parser.error(f"--stats-from must be a multiple of the {sweep_case.STEP} s step in [0, --duration]")
    return args


def steps(seconds):
    """How many communication steps seconds is, or None if it is not a whole number of them."""
    n = round(seconds / sweep_case.STEP)
    return n if math.isclose(n * sweep_case.STEP, seconds, abs_tol=1e-9) else None


def typed(variable, text):
    """A command-line value in the Python type of the FMU variable it sets."""
    if variable.type == "Real":
        return float(text)
    if variable.type in ("Integer", "Enumeration"):
        return int(text)
    if variable.type == "Boolean":
        return {"true": True, "1": True, "false": False, "0": False}[text.strip().lower()]
    raise SystemExit(f"{variable.name} is a {variable.type}: only numbers and booleans can be swept")


def axes(args, variables):
    """The swept axes in column order: a list of (column names, list of value tuples)."""

    def values(name, text):
        variable = variables.get(ALIASES.get(name, name))
        if variable is None or variable.causality not in ("input", "parameter"):
            raise SystemExit(f"{name} is not an input or parameter of the FMU")
        return [typed(variable, v) for v in text.split(",")]

    fills = [tuple(float(f) for f in pair.split(":")) for pair in args.fills.split(",")]
    if any(len(pair) != 2 for pair in fills):
        raise SystemExit(f"--fills takes fill_fore:fill_aft pairs, got {args.fills!r}")
    result = [
        (["flow_speed"], [(v,) for v in values("flow_speed", args.speeds)]),
        (["fill_fore", "fill_aft"], fills),
        (["seed"], [(v,) for v in values("seed", args.seeds)]),
        (["turbulence_intensity"], [(v,) for v in values("turbulence_intensity", args.ti)]),
    ]
    for item in args.set:
        name, _, text = item.partition("=")
        if not text or name in {c for columns, _ in result for c in columns}:
            raise SystemExit(f"--set takes NAME=V1,V2 for a name not swept already, got {item!r}")
        result.append(([name], [(v,) for v in values(name, text)]))
    return result


def cases(sweep_axes):
    """The Cartesian product as dicts column -> value, in column order."""
    columns = [c for names, _ in sweep_axes for c in names]
    for combination in itertools.product(*(values for _, values in sweep_axes)):
        yield dict(zip(columns, (v for group in combination for v in group)))


def fmu_identity(fmu, model_description):
    """{"fmu_guid", "fmu_binary_sha256"}: what tells one build of the FMU from another. The GUID
    alone does not: it changes with the variables, not with the model's equations."""
    binary = f"binaries/linux64/{model_description.coSimulation.modelIdentifier}.so"
    with zipfile.ZipFile(fmu) as archive:
        try:
            digest = hashlib.sha256(archive.read(binary)).hexdigest()
        except KeyError:
            raise SystemExit(f"{fmu} has no {binary}") from None
    return {"fmu_guid": model_description.guid, "fmu_binary_sha256": digest}


def case_id(case, settings):
    """A stable key of everything that decides a case's results: its values and settings (the
    duration, output interval, statistics window and the FMU's identity)."""
    key = json.dumps({"case": case, **settings}, sort_keys=True)
    return hashlib.sha256(key.encode()).hexdigest()[:16]


def write_atomically(path, write):
    """write(temporary path), then a rename: a case interrupted half-way leaves no file behind."""
    partial = path.with_name(path.name + ".partial")
    write(partial)
    os.replace(partial, path)


def save_case(directory, cid, case, recorded, summary, series):
    """The case's time series, then its row: the row's file marks the case finished."""
    if series is not None:
        table = pa.table({name: series[:, i] for i, name in enumerate(SERIES_UNITS)})
        write_atomically(directory / f"{cid}.parquet", lambda p: pq.write_table(table, p))
    row = {"case_id": cid, **case, **recorded, **summary}
    write_atomically(directory / f"{cid}.json", lambda p: p.write_text(json.dumps(row)))


def schema(sweep_axes, variables, rows):
    """results.* columns with each one's unit and meaning in its Parquet field metadata."""
    fields = [pa.field("case_id", pa.string(), metadata={"description": "hash of the case's values, settings and FMU"})]
    for names, _ in sweep_axes:
        for name in names:
            variable = variables[ALIASES.get(name, name)]
            kind = pa.array([row[name] for row in rows]).type
            meta = {"unit": variable.unit or "", "description": f"start value of {variable.name}"}
            fields.append(pa.field(name, kind, metadata=meta))
    for name, kind, unit, description in RESULTS:
        fields.append(pa.field(name, kind, metadata={"unit": unit, "description": description}))
    return pa.schema(fields)


def assemble(out, directory, sweep_axes, variables, ids):
    """results.parquet, results.csv and timeseries.parquet of this sweep's cases, from DIR/cases/."""
    rows = [json.loads((directory / f"{cid}.json").read_text()) for cid in ids]
    results = pa.Table.from_pylist(rows, schema=schema(sweep_axes, variables, rows))
    pq.write_table(results, out / "results.parquet")
    pyarrow.csv.write_csv(results, out / "results.csv")
    series = []
    for cid in ids:
        path = directory / f"{cid}.parquet"
        if path.exists():
            table = pq.read_table(path)
            series.append(table.add_column(0, "case_id", pa.array([cid] * len(table))))
    if series:
        table = pa.concat_tables(series)
        meta = [pa.field(f.name, f.type, metadata={"unit": SERIES_UNITS.get(f.name, "")}) for f in table.schema]
        pq.write_table(table.cast(pa.schema(meta)), out / "timeseries.parquet")
    return rows


def connect(args):
    """A client of the given scheduler, else of a LocalCluster (cluster.py) whose workers preload
    sweep_case."""
    if args.scheduler:
        return Client(args.scheduler)
    return cluster.local_client(args.workers, "sweep_case")


def run(client, fmu_bytes, todo, args, directory, recorded):
    """Runs the cases of todo (id -> case) on the cluster; returns (how many failed, how many
    warned, the addresses of the workers that ran cases)."""
    # Workers elsewhere import sweep_case from here; the FMU is sent to each worker once.
    client.upload_file(str(pathlib.Path(sweep_case.__file__)))
    fmu = client.scatter(fmu_bytes, broadcast=True)
    futures = {
        client.submit(
            sweep_case.run_case,
            fmu,
            {ALIASES.get(k, k): v for k, v in case.items()},
            args.duration,
            args.output_interval,
            args.stats_from,
            key=f"case-{cid}",
        ): cid
        for cid, case in todo.items()
    }
    failed, warned, used = 0, 0, set()
    with tqdm(total=len(futures), unit="case", file=sys.stderr) as bar:
        for future in as_completed(futures):
            cid = futures[future]
            try:
                summary, series = future.result()
                used.update(client.who_has(future).get(future.key, ()))
            except Exception as error:  # noqa: BLE001 - a lost worker or a bug: report, keep going
                summary, series = None, None
                tqdm.write(f"case {cid} {todo[cid]}: {type(error).__name__}: {error} (not recorded)")
            if summary is not None:
                save_case(directory, cid, todo[cid], recorded, summary, series)
            if summary is None or summary["status"] not in ("ok", "warning"):
                failed += 1
            elif summary["status"] == "warning":
                warned += 1
            bar.set_postfix(failed=failed, warnings=warned)
            bar.update()
    return failed, warned, used


def workers_note(started, used, alive):
    """On how many workers the cases ran, from the number at the start and the addresses of those
    that ran cases and of those alive at the end: a worker lost (a restarted one has a new
    address) or one that joined shows."""
    lost = len(used - alive)
    if len(used) == started == len(alive) and not lost:
        return f"on {workers(started)}"
    return f"on {workers(len(used))}, {lost} of them lost ({started} at the start, {len(alive)} alive at the end)"


def workers(n):
    return f"{n} worker{'' if n == 1 else 's'}"


def interrupted_message(saved, total, directory):
    return f"interrupted: {saved} of {total} cases saved in {directory}; rerun the same command to resume"


def main(argv=None):
    """Runs the sweep; returns the exit status."""
    args = parse_args(argv)
    if not args.fmu.is_file():
        raise SystemExit(f"{args.fmu} is missing: run `cargo xtask fmu` first")
    model_description = read_model_description(str(args.fmu))
    variables = {v.name: v for v in model_description.modelVariables}
    sweep_axes = axes(args, variables)
    recorded = {"stats_from": args.stats_from} | fmu_identity(args.fmu, model_description)
    settings = {"duration": args.duration, "output_interval": args.output_interval} | recorded
    all_cases = {case_id(c, settings): c for c in cases(sweep_axes)}
    directory = args.out / "cases"
    directory.mkdir(parents=True, exist_ok=True)
    todo = {cid: c for cid, c in all_cases.items() if not (directory / f"{cid}.json").exists()}
    print(f"{len(all_cases)} cases: {len(all_cases) - len(todo)} finished before, {len(todo)} to run", flush=True)

    def interrupted():
        saved = sum((directory / f"{cid}.json").exists() for cid in all_cases)
        print(f"\n{interrupted_message(saved, len(all_cases), directory)}", file=sys.stderr, flush=True)
        return INTERRUPTED

    try:
        failed, warned, elapsed, note = 0, 0, 0.0, ""
        if todo:
            with connect(args) as client:
                try:
                    started = len(client.scheduler_info()["workers"])
                    clock = time.perf_counter()
                    failed, warned, used = run(client, args.fmu.read_bytes(), todo, args, directory, recorded)
                    elapsed = time.perf_counter() - clock
                    loads = client.run(sweep_case.extractions)
                    note = workers_note(started, used, set(loads))
                except KeyboardInterrupt:
                    # Closing the cluster cancels the running cases, which each worker would log,
                    # and kills a worker that does not stop within seconds, which the nanny logs.
                    sweep_case.quiet()
                    if not args.scheduler:
                        client.run(sweep_case.quiet, on_error="ignore")
                    # Said before the cluster closes, which waits for the running steps to end.
                    return interrupted()
            print(f"FMU extractions per worker: {sorted(loads.values())}")
        finished = [cid for cid in all_cases if (directory / f"{cid}.json").exists()]
        rows = assemble(args.out, directory, sweep_axes, variables, finished)
        sweep_plots.plot(rows, [c for names, _ in sweep_axes for c in names], args.out)
    except KeyboardInterrupt:
        return interrupted()
    rate = f" in {elapsed:.1f} s, {len(todo) / elapsed * 60:.1f} cases/min {note}" if todo else ""
    print(
        f"ran {len(todo)} cases ({failed} failed, {warned} with warnings){rate}; "
        f"skipped {len(all_cases) - len(todo)} finished"
    )
    print(f"wrote {args.out / 'results.parquet'}, results.csv, timeseries.parquet and the plots")
    return 0


if __name__ == "__main__":
    sys.exit(main())
