"""A design variant, worked through: the seed turbine with a longer wing, each half 15 m -> 20 m,
against the seed at the paper's baseline (1.6 m/s, both chambers half full, no turbulence,
1200 s from the static equilibrium), through FMPy. docs/designs.md discusses what it prints.

The cases, each 1200 s:
  seed                 the built-in design, fills 50/50
  wing 20 m            `wing_span` = 20 m, fills 50/50; run a second time from a design file
                       (the FMU's resources/designs/seed.toml copied, its `span` edited, its
                       tables pointed back at the FMU's resources/data/, given to `design_file`),
                       which must give the same run
  wing 20 m, heavier   and `body_mass` raised by the water the 10 m of added wing displace, so
                       that the net buoyancy is the seed's and the wing's lift alone is left
  ..., depth control   the same three with the PI depth controller holding 75 m

Run (after `cargo xtask fmu`):
    .venv/bin/python examples/longer_wing.py [--fmu target/fmu/DualRotorOCT.fmu] [--span 20]
"""

import argparse
import math
import pathlib
import re
import shutil
import tempfile
import tomllib

import numpy as np
from fmpy import extract, simulate_fmu

ROOT = pathlib.Path(__file__).resolve().parents[1]

# (output, display unit, factor from SI), as the table shows them.
OUTPUTS = [
    ("depth", "m", 1.0),
    ("pitch", "deg", 180.0 / math.pi),
    ("power_1", "kW", 1e-3),
    ("cable_tension_top", "kN", 1e-3),
    ("cable_angle_top", "deg", 180.0 / math.pi),
    ("wing_lift", "kN", 1e-3),
    ("wing_angle_of_attack", "deg", 180.0 / math.pi),
    ("net_buoyancy", "kN", 1e-3),
    ("thrust_1", "kN", 1e-3),
    ("fill_fore_actual", "%", 100.0),
]
STOP_TIME = 1200.0
INTERVAL = 1.0
# Area of a NACA 4-digit thickness form per unit thickness x chord: the hull's wing volume
# (src/physics/body/hull.rs, docs/sources.md §2).
NACA_AREA_FACTOR = 0.68505


def seed_design(unzipdir):
    path = pathlib.Path(unzipdir) / "resources" / "designs" / "seed.toml"
    return path, tomllib.loads(path.read_text())


def metres(quantity):
    """A design file's "15 m" in metres."""
    number, unit = quantity.split()
    assert unit == "m", quantity
    return float(number)


def variant_file(unzipdir, directory, span):
    """The FMU's seed design copied to `directory` with each wing half `span` m long, its tables
    named by absolute path into the FMU's resources/data/ so that the copy may live anywhere."""
    seed, _ = seed_design(unzipdir)
    data = (pathlib.Path(unzipdir) / "resources" / "data").as_posix()
    text = seed.read_text().replace('"../data/', f'"{data}/')
    text, n = re.subn(r'^span = "[^"]*"', f'span = "{span:g} m"', text, flags=re.MULTILINE)
    if n != 1:
        raise SystemExit(f"{seed}: no single `span = ...` line in [wing] to edit")
    text = text.replace('name = "seed"', f'name = "seed, wing {span:g} m"', 1)
    path = pathlib.Path(directory) / "longer_wing.toml"
    path.write_text(text)
    return path


def run(unzipdir, start_values):
    """FMPy's record of OUTPUTS for a run of the extracted FMU with `start_values`, and the
    FMU's log messages as (status, text)."""
    messages = []

    def logger(component, instance, status, category, message):
        messages.append((["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"][status], message.decode()))

    result = simulate_fmu(
        str(unzipdir),
        stop_time=STOP_TIME,
        output_interval=INTERVAL,
        start_values=start_values,
        output=[name for name, _, _ in OUTPUTS],
        logger=logger,
    )
    return result, messages


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu", type=pathlib.Path, default=ROOT / "target/fmu/DualRotorOCT.fmu")
    parser.add_argument("--span", type=float, default=20.0, help="each wing half [m] (seed: 15)")
    args = parser.parse_args()
    if not args.fmu.exists():
        raise SystemExit(f"{args.fmu} is missing: build it with `cargo xtask fmu`")

    tmp = tempfile.mkdtemp(prefix="longer_wing_")
    try:
        unzipdir = extract(str(args.fmu), unzipdir=pathlib.Path(tmp) / "fmu")
        _, seed = seed_design(unzipdir)
        wing, body, water = seed["wing"], seed["body"], seed["water"]
        span0, chord, thickness = (metres(wing[k]) for k in ("span", "chord", "thickness"))
        mass0 = float(body["mass"].split()[0])
        rho = float(water["density"].split()[0])
        # The added span's displaced volume, both halves, and the mass of that much water.
        added_volume = 2.0 * (args.span - span0) * NACA_AREA_FACTOR * thickness * chord
        heavier = mass0 + rho * added_volume
        longer = {"wing_span": args.span}
        cases = {
            "seed": {},
            f"wing {args.span:g} m": longer,
            f"wing {args.span:g} m, heavier": {**longer, "body_mass": heavier},
            "seed, depth control": {"depth_control": True},
            f"wing {args.span:g} m, depth control": {**longer, "depth_control": True},
            f"wing {args.span:g} m, heavier, depth control": {**longer, "body_mass": heavier, "depth_control": True},
        }
        logs = {}
        runs = {}
        for label, start in cases.items():
            runs[label], logs[label] = run(unzipdir, start)
        from_file, file_log = run(unzipdir, {"design_file": str(variant_file(unzipdir, tmp, args.span))})
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    for label, messages in logs.items():
        for status, text in messages:
            if status != "OK":
                print(f"{label}: {status}: {text}")
    print()
    print(f"Seed wing: 2 x {span0:g} m x {chord:g} m, aspect ratio {2 * span0 / chord:g}; "
          f"variant: 2 x {args.span:g} m, aspect ratio {2 * args.span / chord:g}, nacelle axes "
          f"at y = +-{metres(seed['tank']['diameter']) / 2 + args.span + metres(seed['nacelle']['outer_diameter']) / 2:g} m.")
    print(f"The added span displaces {added_volume:.4g} m3 ({rho * added_volume * 9.80665 / 1e3:.4g} kN of "
          f"buoyancy); 'heavier' sets body_mass {mass0:g} + {rho * added_volume:.6g} = {heavier:.6g} kg.")
    print(f"At {STOP_TIME:g} s, 1.6 m/s, laminar; fills 50/50 unless the depth controller sets them:")
    print()
    ends = {label: {name: float(r[name][-1]) for name, _, _ in OUTPUTS} for label, r in runs.items()}
    print("| | " + " | ".join(ends) + " |")
    print("|---|" + "---|" * len(ends))
    for name, unit, factor in OUTPUTS:
        print(f"| `{name}` [{unit}] | " + " | ".join(f"{e[name] * factor:.2f}" for e in ends.values()) + " |")
    # Derived from the outputs: the cable's pull at the body split into its vertical and
    # horizontal parts, and the wing's lift coefficient on its planform at the free stream's
    # dynamic pressure (the body is at rest at the end of these runs).
    flow = 1.6
    for what, unit, value in (
        ("cable's vertical pull", "kN", lambda e: e["cable_tension_top"] * math.sin(e["cable_angle_top"]) / 1e3),
        ("cable's horizontal pull", "kN", lambda e: e["cable_tension_top"] * math.cos(e["cable_angle_top"]) / 1e3),
    ):
        print(f"| {what} [{unit}] | " + " | ".join(f"{value(e):.2f}" for e in ends.values()) + " |")
    spans = [cases[label].get("wing_span", span0) for label in ends]
    q = 0.5 * rho * flow**2
    print("| wing lift coefficient | " + " | ".join(
        f"{e['wing_lift'] / (q * 2 * b * chord):.3f}" for e, b in zip(ends.values(), spans)) + " |")
    print()
    for label, r in runs.items():
        late = r["time"] >= STOP_TIME - 600.0
        depth, pitch = r["depth"][late], np.degrees(r["pitch"][late])
        print(f"{label}: over the last 600 s depth {depth.min():.2f} to {depth.max():.2f} m, "
              f"pitch {pitch.min():.2f} to {pitch.max():.2f} deg")

    # How high the rotor discs reach: the hub (x, z of the design's hubs) and a disc of the tip
    # radius in the body's y-z plane, the body pitched (level in roll).
    rotor = seed["rotor"]
    hub_x = metres(seed["nacelle"]["length"]) / 2 + metres(rotor["overhang"])
    hub_z, tip = metres(rotor["axis_depth"]), metres(rotor["tip_radius"])
    for label in ("seed", f"wing {args.span:g} m"):
        d, theta = float(runs[label]["depth"][-1]), float(runs[label]["pitch"][-1])
        hub = d - hub_x * math.sin(theta) + hub_z * math.cos(theta)
        print(f"{label}: hubs at {hub:.2f} m depth, the discs' top at {hub - tip * math.cos(theta):.2f} m")

    print("The design file's run logs:", *(text for status, text in file_log if "design" in text))
    a = runs[f"wing {args.span:g} m"]
    worst = max(float(np.max(np.abs(a[name] - from_file[name]))) for name, _, _ in OUTPUTS)
    print(f"The design file against the parameter: largest difference of any output {worst:.3g}")
    if worst != 0.0:
        raise SystemExit("the design file and the parameter should give the same run")


if __name__ == "__main__":
    main()
