"""The FMU moored by MoorDyn through its external-mooring ports (examples/moordyn_coupling.py):
20 minutes at 1.6 m/s must agree with the internal cable, which the MoorDyn line copies."""

import sys

from conftest import ROOT

sys.path.insert(0, str(ROOT / "examples"))

from moordyn_coupling import compare  # noqa: E402


def test_moordyn_moored_run_agrees_with_the_internal_cable(fmu_path):
    internal, coupled = compare(fmu_path, stop=1200.0, step=0.1)
    for name in ("depth", "pitch", "cable_tension_top"):
        gap = abs(coupled[name] / internal[name] - 1.0)
        print(f"{name}: internal {internal[name]:.6g}, MoorDyn {coupled[name]:.6g} ({gap * 100:.3f} %)")
        assert gap < 0.05, (name, internal[name], coupled[name])
