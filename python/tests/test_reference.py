"""Every output of the packaged FMU against the reference results in tests/reference/.

Each scenario of tests/reference/scenarios.toml is run again and every recorded value compared
with its file: the difference may be at most 1e-9 of the larger of the value and the largest
magnitude of its column, or 1e-12 in SI units (a picometre, a piconewton) for columns that are
numerically zero. The same build on the same machine reproduces the files bit for bit; the
margin leaves room for another platform's last bits. A change that moves a result regenerates the
files with `cargo xtask reference` and says which moved and why; the failure message lists every
output that moved, with its largest deviation.
"""

import math
import sys

import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "python"))
import scenarios  # noqa: E402

RELATIVE = 1e-9
FLOOR = 1e-12
TABLE = scenarios.load()


def moved_outputs(names, reference, fresh):
    """(name, largest deviation relative to its column, time of it) of every output that moved."""
    moved = []
    for c, name in enumerate(names):
        scale = max(abs(row[c]) for row in reference)
        worst = (0.0, None)
        for ref_row, row in zip(reference, fresh):
            a, b = ref_row[c], row[c]
            allowed = max(RELATIVE * max(abs(a), scale), FLOOR)
            if not (abs(a - b) <= allowed):
                deviation = abs(a - b) / scale if scale > 0 and math.isfinite(b) else math.inf
                worst = max(worst, (deviation, ref_row[0]), key=lambda w: w[0])
        if worst[1] is not None:
            moved.append((name, worst[0], worst[1]))
    return moved


@pytest.mark.parametrize("name", list(TABLE))
def test_every_output_matches_the_reference(fmu_path, name):
    names, reference = scenarios.read_csv(scenarios.csv_path(name))
    fresh_names, fresh = scenarios.run(fmu_path, TABLE[name])
    assert fresh_names == names, (
        f"{name}: the FMU's Real outputs differ from the reference file's columns: "
        f"added {sorted(set(fresh_names) - set(names))}, removed {sorted(set(names) - set(fresh_names))}; "
        "regenerate with `cargo xtask reference`"
    )
    assert len(fresh) == len(reference), f"{name}: {len(fresh)} rows against the reference's {len(reference)}"
    moved = moved_outputs(names, reference, fresh)
    assert not moved, f"{name}: {len(moved)} outputs moved from tests/reference/{name}_out.csv:\n" + "\n".join(
        f"  {n}: {d:.3e} of its column's largest magnitude, worst at t = {t:g} s" for n, d, t in moved
    )


def test_the_comparison_sees_a_moved_output():
    """The check itself: a change of 1e-8 relative in one value fails it, and 1e-10 does not."""
    names, reference = scenarios.read_csv(scenarios.csv_path("baseline"))
    depth = names.index("depth")
    for factor, expected in [(1 + 1e-8, ["depth"]), (1 + 1e-10, [])]:
        fresh = [list(row) for row in reference]
        fresh[-1][depth] *= factor
        assert [m[0] for m in moved_outputs(names, reference, fresh)] == expected
