"""The linear model of `cargo xtask linearize` against the FMU it linearizes (FMPy).

The model is made once for the module from the default start values (generator torques
external, at the law's torques); the nonlinear side is the packaged FMU from the same static
start, stepped through FMPy's low-level API.
"""

import sys

import numpy as np
import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "python"))
import linear_models  # noqa: E402


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("linear")
    linear_models.linearize(out)
    return out


@pytest.fixture(scope="module")
def model(model_dir):
    return linear_models.load(model_dir / "linear_model.json")


def test_the_file_holds_every_key_with_matching_shapes(model):
    n, m, p = len(model["states"]), len(model["inputs"]), len(model["outputs"])
    for name in ["flow_speed", "fill_fore", "fill_aft", "generator_torque_1", "generator_torque_2", "blade_pitch_1", "blade_pitch_2"]:
        assert name in model["inputs"]
    for name in ["depth", "pitch", "power", "cable_tension_top"]:
        assert name in model["outputs"]
    assert model["A"].shape == (n, n) and model["B"].shape == (n, m)
    assert model["C"].shape == (p, n) and model["D"].shape == (p, m)
    assert len(model["eigenvalues"]) == n
    op = model["operating_point"]
    assert list(op["states"]) == model["states"] and list(op["inputs"]) == model["inputs"]
    assert list(op["outputs"]) == model["outputs"]
    assert np.all(np.isfinite(model["A"])) and np.all(np.isfinite(model["B"]))
    # The static start is an equilibrium of the equations the model is of: the largest
    # acceleration it leaves is far below what moves the body in a minute.
    assert model["residual"]["body_acceleration"] < 1e-5
    assert model["residual"]["cable_acceleration"] < 1e-5


def test_the_mat_file_is_the_json_model(model, model_dir):
    mat = linear_models.load_mat(model_dir / "linear_model.mat")
    for k in "ABCD":
        np.testing.assert_array_equal(np.atleast_2d(mat[k]), model[k])
    for k in ["states", "inputs", "outputs"]:
        assert list(mat[k]) == model[k]
    e = mat["eigenvalues"]
    np.testing.assert_array_equal(e[:, 0] + 1j * e[:, 1], model["eigenvalues"])


def test_every_eigenvalue_is_stable_and_numpy_agrees(model):
    e = model["eigenvalues"]
    scale = np.max(np.abs(e))
    assert np.max(e.real) <= 1e-9 * scale, f"unstable: {e[np.argmax(e.real)]}"
    # LAPACK's eigenvalues of the same A: the same spectrum, each within rounding of the
    # largest.
    ours = np.sort_complex(np.round(e, 6))
    lapack = np.sort_complex(np.round(np.linalg.eigvals(model["A"]), 6))
    assert np.max(np.abs(ours - lapack)) < 1e-4 * scale


def test_the_linear_depth_change_after_a_fill_step_is_the_fmus(fmu_path, model):
    # Both fills 0.02 fuller from the static start: 0.8 m³ more water sinks the turbine; after
    # 600 s the linear model's depth change is within 10 % of the FMU's.
    times = np.arange(0.0, 600.5, 1.0)
    du = linear_models.input_step(model, "fills")
    names = ["depth", "pitch", "power", "cable_tension_top"]
    lin = linear_models.linear_step(model, du, times)[:, [model["outputs"].index(n) for n in names]]
    fmu = linear_models.fmu_step(fmu_path, model, du, times, names)
    assert fmu[-1, 0] > 0.5, f"the FMU sank by {fmu[-1, 0]} m only"
    gap = abs(lin[-1, 0] - fmu[-1, 0]) / abs(fmu[-1, 0])
    assert gap < 0.10, f"depth change at 600 s: linear {lin[-1, 0]:.4f} m, FMU {fmu[-1, 0]:.4f} m"
    # The pitch, the power and the cable's tension follow too, over the whole response.
    for k, n in enumerate(names[1:], start=1):
        scale = np.max(np.abs(fmu[:, k]))
        worst = np.max(np.abs(fmu[:, k] - lin[:, k]))
        assert worst < 0.2 * scale, f"{n}: gap {worst:.4g} against a change of {scale:.4g}"
