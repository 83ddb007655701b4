"""The ocean around the turbine through FMPy: the current's direction, the flow probes and the
waves, each against what it must be by construction or by hand."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from conftest import advance

PROBES = 21


def start(new_slave, vr, name, reals=None, integers=None):
    slave = new_slave(name)
    slave.setupExperiment(startTime=0.0)
    for key, value in (reals or {}).items():
        slave.setReal([vr[key]], [value])
    for key, value in (integers or {}).items():
        slave.setInteger([vr[key]], [value])
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    return slave


def bearing(x, y):
    return math.atan2(y, x)


def test_a_turned_current_gives_the_same_turbine_turned(new_slave, vr):
    """The anchor stays; the static start puts the turbine downstream along the current and facing
    it, and the moored system is the same one turned: depth, pitch and power as at direction 0."""
    names = ["depth", "pitch", "power", "x", "y", "yaw", "anchor_distance", "cable_tension_top"]
    refs = [vr[n] for n in names]
    straight = dict(zip(names, start(new_slave, vr, "straight").getReal(refs)))
    turned = dict(zip(names, start(new_slave, vr, "turned", {"flow_direction": 0.3}).getReal(refs)))
    for n in ["depth", "pitch", "power", "anchor_distance", "cable_tension_top"]:
        assert turned[n] == pytest.approx(straight[n], rel=1e-6, abs=1e-6), n
    assert turned["yaw"] == pytest.approx(0.3, abs=1e-9)
    assert bearing(turned["x"], turned["y"]) == pytest.approx(0.3, abs=1e-9)


def test_the_turbine_weathervanes_to_a_new_direction(new_slave, vr):
    """Started at direction 0 and turned to 0.3 rad: the turbine swings round on its cable,
    overdamped, its yaw and its bearing from the anchor together (measured: 0.255 rad after 20
    minutes, 0.294 after 40, a time constant near 10 minutes), to 0.3 within 0.01 after 40."""
    slave = start(new_slave, vr, "weathervane")
    slave.setReal([vr["flow_direction"]], [0.3])
    rows = np.array(advance(slave, 0.0, 2400.0, 10.0, [vr["yaw"], vr["x"], vr["y"]]))
    yaw, turned = rows[:, 0], np.arctan2(rows[:, 2], rows[:, 1])
    lead = np.abs(yaw - turned).max()
    print(f"yaw after 1200 s {yaw[119]:.4f} rad, after 2400 s {yaw[-1]:.4f} rad; bearing {turned[-1]:.4f} rad; yaw leads by {lead:.4f} at most")
    assert lead < 0.05
    assert np.all(np.diff(yaw[30:]) > 0), "an overdamped swing, no overshoot"
    assert abs(yaw[-1] - 0.3) < 0.01 and abs(turned[-1] - 0.3) < 0.01


def test_started_turned_the_turbine_stays_turned(new_slave, vr):
    slave = start(new_slave, vr, "turned_run", {"flow_direction": 0.3})
    yaw, x, y = advance(slave, 0.0, 1200.0, 10.0, [vr["yaw"], vr["x"], vr["y"]])[-1]
    assert abs(yaw - 0.3) < 0.02
    assert abs(bearing(x, y) - 0.3) < 0.02


def probe_refs(vr, k):
    return [vr[f"probe_{c}_{k}"] for c in ("x", "y", "depth")], [vr[f"probe_{c}_{k}"] for c in ("u", "v", "w")]


def test_a_probe_upstream_reads_the_sheared_current(new_slave, vr):
    """TI 0, current_shear 0.005 1/s about the 75 m reference: at 100 m depth upstream the probe
    reads 1.6 − 0.005·25 m/s along x, nothing across or down."""
    slave = start(new_slave, vr, "probe", {"current_shear": 0.005, "shear_reference_depth": 75.0})
    where, velocity = probe_refs(vr, 3)
    slave.setReal(where, [-200.0, 5.0, 100.0])
    u, v, w = slave.getReal(velocity)
    assert u == pytest.approx(1.6 - 0.005 * 25.0, abs=1e-9)
    assert v == 0.0 and w == 0.0


def test_probes_report_the_water_the_turbine_meets(new_slave, vr):
    """A probe put at the hub reads the hub's speed, in a turned, turbulent current, at every
    communication point: the probes sample the one field the turbine's parts sample."""
    slave = start(new_slave, vr, "probe_hub", {"turbulence_intensity": 0.1, "flow_direction": 0.3})
    where, velocity = probe_refs(vr, 20)
    body = [vr[n] for n in ("x", "y", "depth", "yaw", "pitch", "roll")]
    for step in range(30):
        t = step * 1.0
        # Rotor 1's hub is at (3, 19.1, 0.57) m in the body frame (x forward, y starboard, z
        # down); body to earth is a half turn about z (earth x downstream), then yaw, pitch and
        # roll (docs/physics.md, "Frames and signs").
        x, y, depth, yaw, pitch, roll = slave.getReal(body)
        speed = slave.getReal([vr["hub_flow_speed_1"]])[0]
        body_to_earth = Rotation.from_euler("ZYX", [math.pi + yaw, pitch, roll])
        hub = np.array([x, y, depth]) + body_to_earth.apply([3.0, 19.1, 0.57])
        slave.setReal(where, list(hub))
        u, v, w = slave.getReal(velocity)
        assert math.sqrt(u * u + v * v + w * w) == pytest.approx(speed, rel=1e-6)
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=1.0)


def test_probes_are_declared_direct_feedthrough(model_description):
    outputs = {u.variable.name: {d.name for d in (u.dependencies or [])} for u in model_description.outputs}
    for k in range(PROBES):
        where = {f"probe_x_{k}", f"probe_y_{k}", f"probe_depth_{k}", "flow_speed"}
        for c in ("u", "v"):
            assert where | {"flow_direction"} == outputs[f"probe_{c}_{k}"]
        assert where == outputs[f"probe_w_{k}"]
    assert not outputs["wave_elevation"]


def test_waves_hs_and_their_decay_with_depth(new_slave, vr):
    """Hs 2 m, Tp 10 s: the surface elevation's standard deviation over 20 minutes is Hs/4 within
    10 %, and a probe's orbital velocity decays with depth as Airy's e^(−kd) at the peak."""
    slave = start(new_slave, vr, "waves", {"wave_height": 2.0, "wave_period": 10.0, "flow_speed": 1.6})
    deep, velocity_deep = probe_refs(vr, 0)
    shallow, velocity_shallow = probe_refs(vr, 1)
    slave.setReal(deep, [-300.0, 0.0, 30.0])
    slave.setReal(shallow, [-300.0, 0.0, 5.0])
    rows = np.array(
        advance(slave, 0.0, 1200.0, 0.5, [vr["wave_elevation"]] + velocity_deep + velocity_shallow)
    )
    eta = rows[:, 0]
    print(f"std(eta) {eta.std():.4f} m against Hs/4 = 0.5 m")
    assert abs(eta.std() - 0.5) < 0.05
    # The spectrum's peak at 1/Tp within one bin of a Welch estimate (512 samples, 256 s).
    from scipy.signal import welch

    f, density = welch(eta, fs=2.0, nperseg=512)
    print(f"Welch peak {f[np.argmax(density)]:.4f} Hz, bin {f[1]:.4f} Hz")
    assert abs(f[np.argmax(density)] - 0.1) <= f[1]
    # The vertical orbital velocity's variance at depth d is ∫ S(f)·ω²·e^(−2kd) df in deep water
    # (k = ω²/g; at 325 m every component of the band is deep): its ratio between the two
    # depths from an independent JONSWAP (DNV-RP-C205 §3.5.5, written out here) within 3 %.
    f = np.linspace(0.02, 1.0, 20000)
    omega, wp = 2 * np.pi * f, 2 * np.pi / 10.0
    sigma = np.where(omega <= wp, 0.07, 0.09)
    pm = 5 / 16 * 2.0**2 * wp**4 * omega**-5 * np.exp(-1.25 * (omega / wp) ** -4)
    spectrum = (1 - 0.287 * np.log(3.3)) * pm * 3.3 ** np.exp(-((omega - wp) ** 2) / (2 * sigma**2 * wp**2))
    k = omega**2 / 9.80665
    variance = lambda d: np.sum(spectrum * omega**2 * np.exp(-2 * k * d))  # noqa: E731
    expected = math.sqrt(variance(5.0) / variance(30.0))
    ratio = rows[:, 6].std() / rows[:, 3].std()
    print(f"w std ratio 5 m / 30 m {ratio:.3f}, from the spectrum {expected:.3f}")
    assert ratio == pytest.approx(expected, rel=0.03)


def test_no_waves_reads_a_flat_sea(new_slave, vr):
    slave = start(new_slave, vr, "calm")
    assert slave.getReal([vr["wave_elevation"]]) == [0.0]


def test_a_stored_state_under_waves_and_a_turned_current_resumes_bit_for_bit(new_slave, vr):
    """An FMU state holds no sea and no profile: they are rebuilt from the parameters and the
    files, and the run resumes as if never stopped."""
    slave = start(new_slave, vr, "stored_sea", {"wave_height": 3.0, "wave_period": 9.0, "flow_direction": 0.2, "turbulence_intensity": 0.1})
    refs = [vr[n] for n in ("depth", "pitch", "power", "cable_tension_top", "wave_elevation", "yaw")]
    advance(slave, 0.0, 30.0, 0.5)
    blob = slave.serializeFMUstate(slave.getFMUstate())
    first = advance(slave, 30.0, 60.0, 0.5, refs)
    fresh = start(new_slave, vr, "restored_sea", {"wave_height": 3.0, "wave_period": 9.0, "flow_direction": 0.2, "turbulence_intensity": 0.1})
    fresh.setFMUstate(fresh.deSerializeFMUstate(blob))
    assert advance(fresh, 30.0, 60.0, 0.5, refs) == first
