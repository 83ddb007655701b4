"""A parameter sweep of the DualRotorOCT FMU on Dask: the Cartesian product of the given values,
one row of results per case, per-case time series and summary plots.

Run by `cargo xtask sweep`; by hand: .venv/bin/python python/sweep.py --speeds 1.0,1.6,2.2
--fills 0.5:0.5,1:1 --seeds 1,2 --ti 0.1 --duration 1200 [--set NAME=V1,V2 ...]
[--workers N | --scheduler ADDRESS] [--out DIR]

Each finished case is kept in DIR/cases/ under a hash of its values, so a rerun with the same --out
runs only the cases that are missing; results.* and timeseries.parquet are assembled from DIR/cases/
at the end of every run. A case whose FMI call fails is recorded with its status and the FMU's
message, and the sweep goes on.
"""

import argparse
import hashlib
import itertools
import json
import os
import pathlib
import sys
import time

import pyarrow as pa
import pyarrow.csv
import pyarrow.parquet as pq
from dask.distributed import Client, LocalCluster, as_completed
from fmpy import read_model_description
from tqdm import tqdm

import sweep_case
import sweep_plots

ROOT = pathlib.Path(__file__).resolve().parents[1]
# Swept columns named for the sweep rather than for the FMU variable they set.
ALIASES = {"seed": "turbulence_seed"}
# The result columns after the swept ones: (name, type, unit, description); the units are the FMU's.
RESULTS = [
    ("final_depth", pa.float64(), "m", "depth at the end of the run, positive down"),
    ("final_pitch", pa.float64(), "rad", "pitch at the end of the run, positive nose up (radians, as the FMU)"),
    ("mean_power", pa.float64(), "W", "mean electrical power of both generators over every 0.1 s step"),
    ("std_power", pa.float64(), "W", "standard deviation of that power over the same steps"),
    ("max_tension", pa.float64(), "N", "maximum of cable_tension_top over the same steps"),
    ("status", pa.string(), "", "ok, or the FMI status of the call that failed (fmi2Error, ...)"),
    ("message", pa.string(), "", "what the FMU logged at fmi2Error or worse (else FMPy's exception text)"),
]
SERIES_UNITS = {"time": "s", "depth": "m", "pitch": "rad", "power": "W", "cable_tension_top": "N"}


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", type=pathlib.Path, default=ROOT / "target/fmu/DualRotorOCT.fmu")
    parser.add_argument("--speeds", default="1.6", help="flow_speed values [m/s], comma-separated")
    parser.add_argument("--fills", default="0.5:0.5", help="fill_fore:fill_aft pairs, comma-separated")
    parser.add_argument("--seeds", default="1", help="turbulence_seed values, comma-separated")
    parser.add_argument("--ti", default="0.1", help="turbulence_intensity values, comma-separated")
    parser.add_argument("--duration", type=float, default=1200.0, help="simulated time per case [s]")
    parser.add_argument("--output-interval", type=float, default=1.0, help="of timeseries.parquet [s]")
    parser.add_argument(
        "--set", action="append", default=[], metavar="NAME=V1,V2", help="sweep any parameter or input too"
    )
    parser.add_argument("--workers", type=int, default=len(os.sched_getaffinity(0)), help="LocalCluster size")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler to use instead")
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "target/sweep")
    return parser.parse_args(argv)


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


def case_id(case, duration, output_interval):
    """A stable key of everything that decides a case's results (the FMU build aside)."""
    key = json.dumps({"case": case, "duration": duration, "output_interval": output_interval}, sort_keys=True)
    return hashlib.sha256(key.encode()).hexdigest()[:16]


def write_atomically(path, write):
    """write(temporary path), then a rename: a case interrupted half-way leaves no file behind."""
    partial = path.with_name(path.name + ".partial")
    write(partial)
    os.replace(partial, path)


def save_case(directory, cid, case, summary, series):
    """The case's time series, then its row: the row's file marks the case finished."""
    if series is not None:
        table = pa.table({name: series[:, i] for i, name in enumerate(SERIES_UNITS)})
        write_atomically(directory / f"{cid}.parquet", lambda p: pq.write_table(table, p))
    row = {"case_id": cid, **case, **summary}
    write_atomically(directory / f"{cid}.json", lambda p: p.write_text(json.dumps(row)))


def schema(sweep_axes, variables, rows):
    """results.* columns with each one's unit and meaning in its Parquet field metadata."""
    fields = [pa.field("case_id", pa.string(), metadata={"description": "hash of the case's values"})]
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
    """A client of the given scheduler, else of a LocalCluster of single-threaded worker processes
    (the FMU's instance is per process, and one thread per core keeps the cores busy)."""
    if args.scheduler:
        return Client(args.scheduler)
    # No dashboard: it needs bokeh, and several sweeps (the tests) must not contend for its port.
    cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None)
    return Client(cluster)


def run(client, fmu_bytes, todo, args, directory):
    """Runs the cases of todo (id -> case) on the cluster; returns how many failed."""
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
            key=f"case-{cid}",
        ): cid
        for cid, case in todo.items()
    }
    failed = 0
    with tqdm(total=len(futures), unit="case", file=sys.stderr) as bar:
        for future in as_completed(futures):
            cid = futures[future]
            try:
                summary, series = future.result()
            except Exception as error:  # noqa: BLE001 - a lost worker or a bug: report, keep going
                summary, series = None, None
                tqdm.write(f"case {cid} {todo[cid]}: {type(error).__name__}: {error} (not recorded)")
            if summary is not None:
                save_case(directory, cid, todo[cid], summary, series)
            if summary is None or summary["status"] != "ok":
                failed += 1
            bar.set_postfix(failed=failed)
            bar.update()
    return failed


def main(argv=None):
    args = parse_args(argv)
    if not args.fmu.is_file():
        raise SystemExit(f"{args.fmu} is missing: run `cargo xtask fmu` first")
    variables = {v.name: v for v in read_model_description(str(args.fmu)).modelVariables}
    sweep_axes = axes(args, variables)
    all_cases = {case_id(c, args.duration, args.output_interval): c for c in cases(sweep_axes)}
    directory = args.out / "cases"
    directory.mkdir(parents=True, exist_ok=True)
    todo = {cid: c for cid, c in all_cases.items() if not (directory / f"{cid}.json").exists()}
    print(f"{len(all_cases)} cases: {len(all_cases) - len(todo)} finished before, {len(todo)} to run")

    failed, elapsed, workers = 0, 0.0, 0
    if todo:
        with connect(args) as client:
            workers = len(client.scheduler_info()["workers"])
            clock = time.perf_counter()
            failed = run(client, args.fmu.read_bytes(), todo, args, directory)
            elapsed = time.perf_counter() - clock
            loads = sorted(client.run(sweep_case.extractions).values())
        print(f"FMU extractions per worker: {loads}")
    finished = [cid for cid in all_cases if (directory / f"{cid}.json").exists()]
    rows = assemble(args.out, directory, sweep_axes, variables, finished)
    sweep_plots.plot(rows, [c for names, _ in sweep_axes for c in names], args.out)
    rate = f" in {elapsed:.1f} s, {len(todo) / elapsed * 60:.1f} cases/min on {workers} workers" if todo else ""
    print(f"ran {len(todo)} cases ({failed} failed){rate}; skipped {len(all_cases) - len(todo)} finished")
    print(f"wrote {args.out / 'results.parquet'}, results.csv, timeseries.parquet and the plots")


if __name__ == "__main__":
    main()
