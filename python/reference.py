"""Regenerates the reference results tests/reference/<name>_out.csv from the packaged FMU.

Run by `cargo xtask reference` (which builds the FMU first); by hand:
.venv/bin/python python/reference.py [--fmu target/fmu/DualRotorOCT.fmu] [NAME ...]
A change that moves the reference results says which and why in its commit.
"""

import argparse
import pathlib

import scenarios

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", type=pathlib.Path, default=ROOT / "target/fmu/DualRotorOCT.fmu")
    parser.add_argument("names", nargs="*", help="scenarios to regenerate (default: all)")
    args = parser.parse_args()
    table = scenarios.load()
    unknown = [n for n in args.names if n not in table]
    if unknown:
        parser.error(f"no scenario {', '.join(unknown)} in {scenarios.SCENARIOS_FILE}; there are {', '.join(table)}")
    for name in args.names or list(table):
        names, rows = scenarios.run(args.fmu, table[name])
        path = scenarios.csv_path(name)
        scenarios.write_csv(path, names, rows)
        print(f"{path.relative_to(ROOT)}: {len(rows)} rows of {len(names) - 1} outputs")


if __name__ == "__main__":
    main()
