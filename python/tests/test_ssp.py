"""examples/ssp: the turbine wired to a controller FMU (pythonfmu, the law of
examples/tsr_law.py) in an SSP 1.0 built at test time, run by two SSP importers, libcosim and
FMPy's simulate_ssp, against the master loop of examples/tsr_controller.py.

120 s at ratio 8 (the SSD's DefaultExperiment, the rotor's Cp peak), statistics over the last
60 s. The SSP runs differ from the loop in their first seconds only: both deliver the controller's
torque one 0.1 s step later (Jacobi), and FMPy's starts with two steps at zero torque (rotors to a
ratio of 11). The law's poles at -1.4 rad/s and the wake's 11 s lag wash that out: over the last
60 s the power and the rotor speeds of libcosim's run are within 2e-5 of the loop's at every step,
FMPy's within 5e-5, where 1e-3 is asserted.
"""

import pathlib
import sys

import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssd
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"
sys.path[:0] = [str(EXAMPLES), str(EXAMPLES / "ssp")]

import build_ssp  # noqa: E402
import run_ssp  # noqa: E402
import tsr_controller  # noqa: E402

RATIO = 8.0
STOP = build_ssp.STOP_TIME
WINDOW = 60.0
# Worst deviation of the ratio over the last 60 s: 0.007 % in all three runs.
HELD = 1e-3
SAME = 1e-3


@pytest.fixture(scope="module")
def ssp(fmu_path, tmp_path_factory):
    return build_ssp.build(RATIO, fmu_path, tmp_path_factory.mktemp("ssp") / "TsrControl.ssp")


@pytest.fixture(scope="module")
def loop(fmu_path):
    return tsr_controller.simulate(fmu_path, RATIO, STOP)


@pytest.fixture(scope="module", params=["libcosim", "fmpy"])
def run(request, ssp):
    """(importer, result) of each SSP importer's run."""
    if request.param == "libcosim":
        log_output_level(CosimLogLevel.WARNING)
        return request.param, run_ssp.run_libcosim(ssp)
    return request.param, run_ssp.run_fmpy(ssp)


def test_the_ssd_is_ssp_1_0_with_both_fmus_wired(ssp):
    # FMPy checks the SSD against the SSP 1.0 schema it ships.
    system = read_ssd(str(ssp), validate=True).system
    assert sorted(e.name for e in system.elements) == ["controller", "turbine"]
    assert len(system.connections) == len(build_ssp.CONNECTIONS) == 6


def test_the_ssp_run_holds_the_ratio(run):
    importer, result = run
    s = tsr_controller.summary(result, RATIO, WINDOW)
    print(f"\n{importer}: ratio {s['ratio']}, worst deviation {s['ratio_deviation']:.2e}, power {s['power']:.1f} W")
    assert s["ratio_deviation"] < HELD, s


def test_the_ssp_run_matches_the_master_loop(run, loop):
    importer, result = run
    np.testing.assert_allclose(result["time"], loop["time"], rtol=0, atol=1e-9)
    last = loop["time"] > STOP - WINDOW + 1e-9
    for name in ("power", "rotor_speed_1", "rotor_speed_2"):
        gap = float(np.abs(result[name][last] / loop[name][last] - 1.0).max())
        print(f"{importer}: {name} within {gap:.1e} of the loop over the last {WINDOW:g} s")
        assert gap < SAME, (importer, name, gap)
