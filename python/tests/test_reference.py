"""Every output of the packaged FMU against the reference results in tests/reference/.

Each scenario of tests/reference/scenarios.toml is run again and every recorded value compared
with its file: the difference may be at most 1e-9 of the largest magnitude in the scenario of the
outputs of its unit (for a length, of the cable's and the body's coordinates, hundreds of metres;
for an angle, of the pitch, the wing's angle of attack and the cable's elevation). So the lateral
outputs of a symmetric case (y, roll, yaw: rounding grown to micrometres and microradians) are
held to what their unit resolves, not to a fraction of their own noise. The same build on the
same machine reproduces the files bit for bit; the margin leaves room for another platform's last
bits. A change that moves a result regenerates the files with `cargo xtask reference` and says
which moved and why; the failure message lists every output that moved, with its largest
deviation.
"""

import math
import sys

import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "python"))
import scenarios  # noqa: E402

RELATIVE = 1e-9
TABLE = scenarios.load()


def unit_of(model_description):
    """Variable name -> its unit ("1" for the dimensionless)."""
    units = {}
    for v in model_description.modelVariables:
        unit = v.unit or (v.declaredType.unit if v.declaredType else None)
        units[v.name] = unit or "1"
    return units


def moved_outputs(names, reference, fresh, units):
    """(name, largest deviation relative to its unit's scale, time of it) of every output that
    moved; `units` gives each column's unit (time is not compared)."""
    scale = {}
    for c, name in enumerate(names[1:], start=1):
        magnitude = max(abs(row[c]) for row in reference)
        scale[units[name]] = max(scale.get(units[name], 0.0), magnitude)
    moved = []
    for c, name in enumerate(names[1:], start=1):
        s = scale[units[name]]
        worst = (0.0, None)
        for ref_row, row in zip(reference, fresh):
            a, b = ref_row[c], row[c]
            if not (abs(a - b) <= RELATIVE * s):
                deviation = abs(a - b) / s if s > 0 and math.isfinite(b) else math.inf
                worst = max(worst, (deviation, ref_row[0]), key=lambda w: w[0])
        if worst[1] is not None:
            moved.append((name, worst[0], worst[1]))
    return moved


@pytest.mark.parametrize("name", list(TABLE))
def test_every_output_matches_the_reference(fmu_path, model_description, name):
    names, reference = scenarios.read_csv(scenarios.csv_path(name))
    fresh_names, fresh = scenarios.run(fmu_path, TABLE[name])
    assert fresh_names == names, (
        f"{name}: the FMU's Real outputs differ from the reference file's columns: "
        f"added {sorted(set(fresh_names) - set(names))}, removed {sorted(set(names) - set(fresh_names))}; "
        "regenerate with `cargo xtask reference`"
    )
    assert len(fresh) == len(reference), f"{name}: {len(fresh)} rows against the reference's {len(reference)}"
    moved = moved_outputs(names, reference, fresh, unit_of(model_description))
    assert not moved, f"{name}: {len(moved)} outputs moved from tests/reference/{name}_out.csv:\n" + "\n".join(
        f"  {n}: {d:.3e} of its unit's scale, worst at t = {t:g} s" for n, d, t in moved
    )


def test_the_comparison_sees_a_moved_output(model_description):
    """The check itself: a change of a micrometre in the depth or a nanoradian in the pitch fails
    it, and one of a picometre does not."""
    names, reference = scenarios.read_csv(scenarios.csv_path("baseline"))
    units = unit_of(model_description)
    for column, change, expected in [("depth", 1e-6, ["depth"]), ("pitch", 1e-9, ["pitch"]), ("depth", 1e-12, [])]:
        fresh = [list(row) for row in reference]
        fresh[-1][names.index(column)] += change
        assert [m[0] for m in moved_outputs(names, reference, fresh, units)] == expected
