"""The turbulence as the rotors meet it: the undisturbed current at the two hubs of the free-moored
turbine, through FMPy, against the spec the field is built to.

The spec (the FAU three-component definition): TI = sqrt(su^2 + sv^2 + sw^2)/U, isotropic, so
su = TI*U/sqrt(3); one-sided S(f) = C*f^(-5/3) on the lines f_k = k/T, T = 3600 s, k = 1 ... 7199
(1/T up to, not including, 2 Hz), C such that sum_k S(f_k)/T = su^2; Veers coherence
Coh(f) = exp(-27*r*f/U) across the flow, the hubs r = 38.2 m apart.

What is measured, per run (the whole record, 0 to stop_time, is used: the field is periodic with
T, so a full hour puts the periodogram's bins exactly on the spec's lines; the start's transient
moves the body, not the water, and the undisturbed water is what this checks):
  - the Pearson correlation of hub_flow_speed_1 and hub_flow_speed_2;
  - the periodogram of hub_flow_speed_1 minus its mean, one-sided, in (m/s)^2/Hz, normalised so
    that its sum times df = 1/(record length) is the variance; per band, the mean over the band's
    bins divided by the mean of S over the same bins;
  - the coherence per band as Veers defines it (the root-coherence, a real number): the real part
    of the pooled normalised cross-spectrum Re(sum X1 X2*)/sqrt(sum|X1|^2 sum|X2|^2), against the
    S-weighted mean of exp(-27 r f/U) over the band's lines (which is what that pooled estimate
    expects);
  - the correlation the spec expects, sum_k Coh(f_k) S(f_k) / sum_k S(f_k) (|u| is about U + u'
    at small TI, so the hub speeds' correlation is about that of u).

Usage: .venv/bin/python python/turbulence_at_rotors.py --seeds 1-8 --stop-time 3600 \
           --out docs/figures/turbulence_at_rotors.png [--fmu PATH] [--json OUT]
"""

import argparse
import concurrent.futures
import json
import math
import pathlib
import time

import numpy as np
from fmpy import read_model_description, simulate_fmu
from scipy.signal import periodogram

ROOT = pathlib.Path(__file__).resolve().parents[1]
FMU = ROOT / "target" / "fmu" / "DualRotorOCT.fmu"

PERIOD = 3600.0  # T, the record period of the spec [s]
F_HI = 2.0  # the spec's lines stop below this [Hz]
DECAY = 27.0  # Veers' coherence decrement
HUB_SPACING = 38.2  # hubs at body y = +-19.1 m [m]
OUTPUT_INTERVAL = 0.25  # the field's own sample step: Nyquist at F_HI
MEAN_SPEED = 1.6  # flow_speed's default, the U the field is generated for [m/s]

# hub_flow_speed_* is |u| of the undisturbed water at each hub; the body's pose says where the hubs were.
WANTED = ["hub_flow_speed_1", "hub_flow_speed_2", "power_1", "depth", "x", "y", "roll", "pitch", "yaw"]
LEVEL_BANDS = [(0.01, 0.1), (0.1, 0.5), (0.01, 0.03), (0.03, 0.1)]
COHERENCE_BANDS = [(0.001, 0.003), (0.003, 0.01), (0.01, 0.03), (0.03, 0.1)]


def spec_constant(intensity, mean_speed=MEAN_SPEED, period=PERIOD, f_hi=F_HI):
    """C of S(f) = C f^(-5/3): the sum over the lines times 1/T is su^2 = (TI U)^2/3."""
    f = np.arange(1, round(f_hi * period)) / period
    return (intensity * mean_speed) ** 2 / 3.0 / (np.sum(f ** (-5.0 / 3.0)) / period)


def spec_lines(intensity, mean_speed=MEAN_SPEED, period=PERIOD, f_hi=F_HI):
    """The spec's lines f_k and S(f_k) [(m/s)^2/Hz] of the streamwise component."""
    f = np.arange(1, round(f_hi * period)) / period
    return f, spec_constant(intensity, mean_speed, period, f_hi) * f ** (-5.0 / 3.0)


def veers(f, r=HUB_SPACING, mean_speed=MEAN_SPEED):
    return np.exp(-DECAY * r * f / mean_speed)


def expected_correlation(r=HUB_SPACING, mean_speed=MEAN_SPEED):
    """Correlation of u at two points r apart across the flow that the spec gives."""
    f, s = spec_lines(1.0, mean_speed)
    return float(np.sum(veers(f, r, mean_speed) * s) / np.sum(s))


def run(seed, stop_time=3600.0, intensity=0.1, extra_start=None, fmu=FMU):
    """The default scenario (free-moored, every other start value the FMU's) in turbulence."""
    names = {v.name for v in read_model_description(str(fmu)).modelVariables if v.causality == "output"}
    output = [n for n in WANTED if n in names]
    start = {"turbulence_intensity": intensity, "turbulence_seed": int(seed), **(extra_start or {})}
    return simulate_fmu(str(fmu), stop_time=stop_time, output_interval=OUTPUT_INTERVAL,
                        start_values=start, output=output)


def _whole_periods(result):
    # simulate_fmu returns both ends; the last sample of a full period repeats the first.
    n = len(result) - 1 if len(result) > 1 else len(result)
    return result[:n]


def correlation(result):
    r = _whole_periods(result)
    return float(np.corrcoef(r["hub_flow_speed_1"], r["hub_flow_speed_2"])[0, 1])


def point_spectrum(result, name="hub_flow_speed_1"):
    """One-sided periodogram of the series minus its mean: f [Hz], PSD [(m/s)^2/Hz]."""
    x = _whole_periods(result)[name]
    f, p = periodogram(x, fs=1.0 / OUTPUT_INTERVAL, detrend="constant", scaling="density")
    return f[1:], p[1:]


def band_level(f, p, intensity, lo, hi, mean_speed=MEAN_SPEED):
    """Mean measured PSD over the band's bins over the mean of the spec's S over those bins."""
    sel = (f >= lo) & (f < hi)
    return float(np.mean(p[sel]) / np.mean(spec_constant(intensity, mean_speed) * f[sel] ** (-5.0 / 3.0)))


def cross_spectra(result):
    """f and the Fourier coefficients of both hub speeds minus their means (positive f only)."""
    r = _whole_periods(result)
    x1 = np.fft.rfft(r["hub_flow_speed_1"] - r["hub_flow_speed_1"].mean())
    x2 = np.fft.rfft(r["hub_flow_speed_2"] - r["hub_flow_speed_2"].mean())
    f = np.fft.rfftfreq(len(r), OUTPUT_INTERVAL)
    return f[1:], x1[1:], x2[1:]


def band_coherence(f, x1, x2, lo, hi):
    """Veers' (root-)coherence over a band: Re(sum X1 X2*)/sqrt(sum|X1|^2 sum|X2|^2)."""
    sel = (f >= lo) & (f < hi)
    a, b = x1[sel], x2[sel]
    return float(np.real(np.sum(a * np.conj(b))) / math.sqrt(np.sum(abs(a) ** 2) * np.sum(abs(b) ** 2)))


def band_veers(lo, hi, r=HUB_SPACING, mean_speed=MEAN_SPEED):
    """What band_coherence expects of the spec: Coh averaged over the band's lines, weighted by S."""
    f, s = spec_lines(1.0, mean_speed)
    sel = (f >= lo) & (f < hi)
    return float(np.sum(veers(f[sel], r, mean_speed) * s[sel]) / np.sum(s[sel]))


def hub_separation(result):
    """The hubs' distance across the flow (y-z plane) over time, from the body's attitude [m]."""
    if not all(n in result.dtype.names for n in ("roll", "pitch", "yaw")):
        return None
    phi, theta, psi = result["roll"], result["pitch"], result["yaw"]
    # Body y axis in the earth frame (z-y-x Euler angles); only its y and z parts lie across the flow.
    ey = np.sqrt((np.sin(psi) * np.sin(theta) * np.sin(phi) + np.cos(psi) * np.cos(phi)) ** 2
                 + (np.cos(theta) * np.sin(phi)) ** 2)
    return HUB_SPACING * ey


def analyse(result, intensity):
    f, p = point_spectrum(result)
    fc, x1, x2 = cross_spectra(result)
    sep = hub_separation(result)
    r = _whole_periods(result)
    return {
        "correlation": correlation(result),
        "hub_speed_mean": float(r["hub_flow_speed_1"].mean()),
        "hub_speed_std": float(r["hub_flow_speed_1"].std()),
        "levels": {f"{lo}-{hi}": band_level(f, p, intensity, lo, hi) for lo, hi in LEVEL_BANDS},
        "coherence": {f"{lo}-{hi}": band_coherence(fc, x1, x2, lo, hi) for lo, hi in COHERENCE_BANDS},
        "separation_mean": None if sep is None else float(sep.mean()),
        "y_range": [float(r["y"].min()), float(r["y"].max())] if "y" in r.dtype.names else None,
        "depth_range": [float(r["depth"].min()), float(r["depth"].max())],
        "f": f, "psd": p, "fc": fc, "x1": x1, "x2": x2,
    }


def _one(args):
    seed, stop_time, intensity, fmu = args
    return seed, analyse(run(seed, stop_time, intensity, fmu=fmu), intensity)


def log_bins(f, lo=1e-3, hi=F_HI, per_decade=8):
    edges = np.logspace(math.log10(lo), math.log10(hi), round(per_decade * math.log10(hi / lo)) + 1)
    return [(a, b) for a, b in zip(edges[:-1], edges[1:]) if np.any((f >= a) & (f < b))]


def figure(results, intensity, seeds, out):
    import matplotlib

    matplotlib.use("Agg")  # headless
    import matplotlib.pyplot as plt

    f = results[0]["f"]
    psd = np.mean([r["psd"] for r in results], axis=0)
    bins = log_bins(f)
    centres = np.array([math.sqrt(a * b) for a, b in bins])
    level = np.array([psd[(f >= a) & (f < b)].mean() for a, b in bins])
    fs, s = spec_lines(intensity)
    fc = results[0]["fc"]
    coh = np.array([np.mean([band_coherence(fc, r["x1"], r["x2"], a, b) for r in results]) for a, b in bins])
    ref = np.array([band_veers(a, b) for a, b in bins])

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    left.loglog(centres, level, "o-", ms=3, label="hub 1, measured (mean of seeds, log bins)")
    left.loglog(fs, s, "k--", lw=1, label=r"spec $C f^{-5/3}$")
    left.set_xlim(1e-3, F_HI)
    left.set_xlabel("frequency [Hz]")
    left.set_ylabel("PSD of hub_flow_speed_1 [(m/s)$^2$/Hz]")
    left.legend(fontsize=8)
    left.grid(True, which="both", alpha=0.3)
    ff = np.logspace(-3, math.log10(F_HI), 200)
    right.semilogx(centres, coh, "o-", ms=3, label="hubs 1-2, Re of normalised cross-spectrum")
    right.semilogx(ff, veers(ff), "k--", lw=1, label=rf"Veers $e^{{-27 r f/U}}$, r {HUB_SPACING} m, U {MEAN_SPEED} m/s")
    right.semilogx(centres, ref, "k:", lw=1, label="Veers, S-weighted over each bin")
    right.set_xlim(1e-3, F_HI)
    right.set_ylim(-0.3, 1.05)
    right.set_xlabel("frequency [Hz]")
    right.set_ylabel("coherence [-]")
    right.legend(fontsize=8)
    right.grid(True, which="both", alpha=0.3)
    fig.suptitle(f"Turbulence at the rotors: TI {intensity:.0%} (three-component), seeds {seeds[0]}-{seeds[-1]}"
                 f" ({len(seeds)} runs)")
    fig.tight_layout()
    pathlib.Path(out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def parse_seeds(text):
    seeds = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        seeds += list(range(int(a), int(b or a) + 1))
    return seeds


def run_seeds(seeds, stop_time=3600.0, intensity=0.1, fmu=FMU, workers=2):
    # Each run is one FMU instance in its own process; two, since this machine has two cores.
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers) as pool:
        done = dict(pool.map(_one, [(s, stop_time, intensity, str(fmu)) for s in seeds]))
    return [done[s] for s in seeds]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", default="1-8", help="e.g. 1-8 or 1,3,5-7")
    parser.add_argument("--stop-time", type=float, default=3600.0)
    parser.add_argument("--intensity", type=float, default=0.1)
    parser.add_argument("--out", default=None, help="the figure (PNG)")
    parser.add_argument("--fmu", default=str(FMU))
    parser.add_argument("--json", default=None, help="the per-seed numbers")
    args = parser.parse_args(argv)
    seeds = parse_seeds(args.seeds)

    t0 = time.perf_counter()
    results = run_seeds(seeds, args.stop_time, args.intensity, args.fmu)
    wall = time.perf_counter() - t0

    lv = [f"{lo}-{hi}" for lo, hi in LEVEL_BANDS]
    cb = [f"{lo}-{hi}" for lo, hi in COHERENCE_BANDS]
    print(f"TI {args.intensity:.0%}, {args.stop_time:g} s per run, {len(seeds)} runs in {wall:.1f} s wall")
    print("levels: measured PSD / spec S, band means; coherence: Re of the normalised cross-spectrum")
    head = ["seed", "corr", "mean", "std"] + [f"L{b}" for b in lv] + [f"C{b}" for b in cb] + ["r_eff", "y min/max", "depth min/max"]
    print("  ".join(f"{h:>11}" for h in head))
    for seed, r in zip(seeds, results):
        row = [f"{seed:>11}", f"{r['correlation']:11.3f}", f"{r['hub_speed_mean']:11.3f}", f"{r['hub_speed_std']:11.4f}"]
        row += [f"{r['levels'][b]:11.3f}" for b in lv] + [f"{r['coherence'][b]:11.3f}" for b in cb]
        row += [f"{r['separation_mean'] or float('nan'):11.1f}"]
        row += [f"{r['y_range'][0]:5.0f}/{r['y_range'][1]:<5.0f}" if r["y_range"] else f"{'':>11}"]
        row += [f"{r['depth_range'][0]:5.0f}/{r['depth_range'][1]:<5.0f}"]
        print("  ".join(row))
    mean = {
        "correlation": float(np.mean([r["correlation"] for r in results])),
        "levels": {b: float(np.mean([r["levels"][b] for r in results])) for b in lv},
        "coherence": {b: float(np.mean([r["coherence"][b] for r in results])) for b in cb},
    }
    row = [f"{'mean':>11}", f"{mean['correlation']:11.3f}", f"{'':>11}", f"{'':>11}"]
    row += [f"{mean['levels'][b]:11.3f}" for b in lv] + [f"{mean['coherence'][b]:11.3f}" for b in cb]
    print("  ".join(row))
    spec = {"correlation": expected_correlation(), "coherence": {f"{lo}-{hi}": band_veers(lo, hi) for lo, hi in COHERENCE_BANDS}}
    row = [f"{'spec':>11}", f"{spec['correlation']:11.3f}", f"{'':>11}", f"{'':>11}"]
    row += [f"{1.0:11.3f}" for _ in lv] + [f"{spec['coherence'][b]:11.3f}" for b in cb]
    print("  ".join(row))

    if args.out:
        figure(results, args.intensity, seeds, args.out)
        print(f"figure: {args.out}")
    if args.json:
        keep = ["correlation", "hub_speed_mean", "hub_speed_std", "levels", "coherence", "separation_mean", "y_range", "depth_range"]
        per_seed = {str(s): {k: r[k] for k in keep} for s, r in zip(seeds, results)}
        pathlib.Path(args.json).write_text(json.dumps(
            {"intensity": args.intensity, "stop_time": args.stop_time, "fmu": args.fmu, "wall_s": wall,
             "seeds": per_seed, "mean": mean, "spec": spec}, indent=1))


if __name__ == "__main__":
    main()
