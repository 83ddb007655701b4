"""The turbulence as the rotors meet it, against the spec: eight one-hour runs of the free-moored
turbine at TI 10 % (seeds 1-8) through FMPy, analysed by python/turbulence_at_rotors.py. The
undisturbed current at the two hubs, 38.2 m apart, must be no more correlated than Veers'
coherence allows with some margin (the spec's f^-5/3 lines give 0.60), and the point spectrum of
hub 1 must carry the spec's level between 0.01 and 0.1 Hz."""

import sys

import numpy as np
import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "python"))
import turbulence_at_rotors as tar  # noqa: E402

SEEDS = range(1, 9)
INTENSITY = 0.10


@pytest.fixture(scope="module")
def runs(fmu_path):
    """The eight runs' analyses, once for the module (about 10 s wall on two cores)."""
    return tar.run_seeds(list(SEEDS), 3600.0, INTENSITY, fmu_path)


def test_hub_speeds_are_no_more_correlated_than_the_spec_allows(runs):
    corr = [r["correlation"] for r in runs]
    print(f"correlation of hub_flow_speed_1 and _2, seeds 1-8: {np.round(corr, 3)}, mean {np.mean(corr):.3f}, "
          f"spec {tar.expected_correlation():.3f}")
    assert np.mean(corr) <= 0.72


def test_hub_spectrum_has_the_spec_level_at_low_frequency(runs):
    low = [r["levels"]["0.01-0.1"] for r in runs]
    high = [r["levels"]["0.1-0.5"] for r in runs]
    print(f"PSD of hub_flow_speed_1 over the spec's S: 0.01-0.1 Hz {np.mean(low):.3f} "
          f"(seeds {np.round(low, 2)}), 0.1-0.5 Hz {np.mean(high):.3f} (seeds {np.round(high, 2)})")
    assert 0.8 <= np.mean(low) <= 1.2
