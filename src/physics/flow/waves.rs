//! A seeded, long-crested JONSWAP sea with linear (Airy) finite-depth kinematics.
//!
//! **Frames and signs.** The earth frame O of `docs/physics.md` ("Frames and signs"): x, y
//! horizontal, z down, depth d = z positive down, z = 0 the mean free surface. The elevation η
//! is positive up. The heading β ([`WaveSpec::heading`]) is the direction the waves travel
//! towards, from +x towards +y (about the down axis), as the current's direction is: β = 0
//! sends them downstream. Velocities and accelerations are earth-frame vectors (x, y, down).
//!
//! **Spectrum** ([`jonswap`]). DNV-RP-C205 (2010) §3.5.5, written per Hz (S(f) = 2π·S(ω),
//! ω = 2πf): S_PM(ω) = (5/16)·Hs²·ωp⁴·ω⁻⁵·exp(−(5/4)(ω/ωp)⁻⁴), S_J(ω) =
//! A_γ·S_PM(ω)·γ^exp(−(ω−ωp)²/(2σ²ωp²)), σ = 0.07 for ω ≤ ωp and 0.09 above, A_γ = 1 −
//! 0.287·ln γ. A_γ is DNV's fit, not an exact normalisation: the integral of S_J is Hs²/16
//! to 1e-8 for γ = 1 (Pierson–Moskowitz), +0.24 % for γ = 3.3, −1.8 % for γ = 7, −7 % for
//! γ = 10 and −39 % for γ = 20 (a unit test integrates it); DNV gives the form for γ up to about
//! 7 (3.6 < Tp/√Hs < 5), where it is within 2 %. The sea carries the spectrum as it is, so its
//! variance has the same error.
//!
//! **Components.** Equally spaced in wavenumber, k_n = m_n·Δk with integer m_n = m₀ … m₀ +
//! [`COMPONENTS`] − 1: each is the centre of the cell [(m_n − ½)Δk, (m_n + ½)Δk]. The band
//! runs from the wavenumber of [`BAND_LOW`]·fp (in the lowest cell) to that of [`BAND_HIGH`]·fp
//! (the top cell's upper edge), fp = 1/Tp, each wavenumber the root of the dispersion relation
//! ω² = g·k·tanh(k·h) (Newton from Eckart's approximation, to 1e-12 relative), g =
//! [`GRAVITY`]. [0.5 fp, 6 fp] holds all but 0.096 % of the Pierson–Moskowitz variance (the
//! tail above 6 fp: 1 − exp(−1.25/6⁴); below 0.5 fp 2e-9) and all but 0.063 % for γ = 3.3. On
//! the grid ω_n = √(g·k_n·tanh(k_n·h)) is explicit (no equation to solve per component) and
//! the amplitudes are deterministic, a_n = √(2·S(f_n)·Δf_n), Δf_n the frequency width of the
//! cell. 300 components: for Hs 2 m, Tp 10 s, h 325 m, Δk = 0.00481 rad/m, f_n from 0.049 to
//! 0.599 Hz, 0.0061 Hz apart at the peak (fp/16), so that a 20-minute record's Welch spectrum
//! (0.0039 Hz bins) peaks in the bin of fp and its standard deviation is within 1.5 % of Hs/4
//! (unit tests; Σa²/2 is (Hs/4)² + 0.26 %). Fewer would cost less at depth (the cost goes
//! with the components kept) but resolve the peak worse: with 200, 0.0087 Hz apart, the Welch
//! peak of some seeds falls more than a bin from fp. Equal spacing in k is what makes
//! evaluation cheap (below); it also spaces the frequencies incommensurately, so the sea never
//! repeats. Long-crested: one heading, no spreading.
//!
//! **Random numbers.** Only the phases are random: `rand_chacha::ChaCha8Rng::seed_from_u64(
//! seed)`, one `next_u64` per component in ascending wavenumber, φ_n = 2π·(x ≫ 11)·2⁻⁵³ ∈
//! [0, 2π). The same [`WaveSpec`] gives a bit-identical sea.
//!
//! **Kinematics.** Airy's finite-depth solution (Dean & Dalrymple, *Water Wave Mechanics for
//! Engineers and Scientists*, 1991, ch. 3–4; DNV-RP-C205 §3.2.2), summed over the components
//! with θ_n = k_n·(x cos β + y sin β) − ω_n·t + φ_n: η = Σ a_n cos θ_n; the horizontal velocity
//! along the heading u = Σ a_n ω_n cosh(k_n(h−d))/sinh(k_n h)·cos θ_n; the vertical velocity
//! up w = Σ a_n ω_n sinh(k_n(h−d))/sinh(k_n h)·sin θ_n (the down component is −w); the local
//! accelerations ∂u/∂t, ∂w/∂t their time derivatives. The depth factors are written as
//! (e^{−kd} ± e^{−k(2h−d)})/(1 − e^{−2kh}), which neither overflows nor cancels at large k·h.
//! Above the mean surface (d < 0) the kinematics are those at d = 0 (no stretching, no
//! Wheeler); below the seabed those at d = h.
//!
//! **Evaluation.** On the k grid the depth and space factors of component n are powers of one
//! complex number per point: with s = x cos β + y sin β, e^{−k_n d}·e^{ik_n s} = ζ^{m_n}, ζ =
//! e^{Δk(−d + is)}, and e^{−k_n(2h−d)}·e^{ik_n s} = ξ^{m_n}, ξ = e^{−2Δk(h−d)}·ζ. So
//! Σ w_n (e^{−k_n d} ± e^{−k_n(2h−d)}) e^{iθ_n} = A ± B with A = Σ w_n P_n ζ^{m_n}, B = Σ
//! w_n P_n ξ^{m_n}, P_n = e^{i(φ_n − ω_n t)}: two complex polynomials, summed by Horner's rule
//! (on four interleaved chains, so that a step need not wait for the one before), with w_n =
//! a_n ω_n/(1 − e^{−2k_n h}) for the velocity and that times ω_n for the acceleration. The
//! velocity along the heading is Re(A + B), up Im(A − B); their time derivatives Im(A + B) and
//! −Re(A − B) with the acceleration's weights. A point costs one `sin_cos` and one `exp`, then
//! about 10 floating-point operations per component. The time phasors P_n are the same for
//! every point sampled at one time (the model samples 200–300 points per solver stage): they are
//! computed once per time and component and kept for the last [`CACHE_SLOTS`] times, in a
//! mutex-guarded cache inside [`Waves`] (when another thread holds it, a call computes them
//! itself, on the stack). A cached value is the very value a call would compute, so the cache
//! never changes a result, only its cost; nothing allocates after [`Waves::generate`].
//! `examples/wave_cost.rs` times it: about 145 ns per velocity at 75 m (48 components), 175 ns
//! at 50 m (68), 260 ns at 25 m (132) and 515 ns at the surface (300) when 250 points share
//! each time, 220–820 ns for velocity and acceleration together; a new time adds 14–15 ns
//! per component kept.
//!
//! **Cutoff.** Short waves die out with depth, so a point at depth d sums only the first K(d)
//! components, and only the first I(d) ≤ K(d) with the seabed's image term e^{−k(2h−d)}: the
//! fewest whose left-out terms are bounded, whatever the phases, by [`CUTOFF`] = 1e-6 of the
//! local RMS (half for the tail beyond K, half for the images beyond I): Σ_{n≥K} w_n
//! (e^{−k_n d} + e^{−k_n(2h−d)}) + Σ_{I≤n<K} w_n e^{−k_n(2h−d)} ≤ 1e-6·√(Σ w_n² (e^{−k_n d} +
//! e^{−k_n(2h−d)})²/2), for the velocity and for the acceleration. (The tolerance is on the
//! weighted terms left out, not on a depth factor relative to the largest: the lowest
//! components carry almost no energy, and a bound on what is left out is what matters.) K and I
//! are tabulated every [`DEPTH_STEP`] (1 m) from the surface to the seabed in whole chunks of
//! four, each entry from the tail at the top of its metre and the RMS and image terms at its
//! bottom, so the bound holds at every depth within it; the kinematics jump by at most twice
//! that where an entry changes. For Hs 2 m, Tp 10 s, h 325 m: K = 300 at the surface and at
//! 10 m, 132 at 25 m, 68 at 50 m, 48 at 75 m, 28 at 150 m, 16 at the seabed; the largest
//! error measured against the full sum at those depths is 4.1e-7 of the RMS velocity and
//! 5.1e-7 of the RMS acceleration (a unit test). At the seabed the vertical velocity is zero
//! but for the images left out (below 1e-6 of the RMS).

use crate::physics::constants::GRAVITY;
use nalgebra::Vector3;
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;
use std::sync::Mutex;

/// Number of wave components.
pub const COMPONENTS: usize = 300;
/// Lower end of the band in units of the peak frequency 1/Tp.
pub const BAND_LOW: f64 = 0.5;
/// Upper end of the band in units of the peak frequency 1/Tp.
pub const BAND_HIGH: f64 = 6.0;
/// Bound on the kinematics left out below the surface, relative to the local RMS.
pub const CUTOFF: f64 = 1e-6;
/// Depth resolution of the tables of components kept [m].
pub const DEPTH_STEP: f64 = 1.0;
/// Times whose phasors are kept: an RK4 step samples three (t, t + h/2, t + h).
pub const CACHE_SLOTS: usize = 4;
/// Components evaluated side by side, in separate Horner chains; the kept counts are whole
/// multiples of it.
const LANES: usize = 4;
const _: () = assert!(COMPONENTS.is_multiple_of(LANES));
const CHUNKS: usize = COMPONENTS / LANES;
/// Largest accepted peak enhancement γ.
const GAMMA_MAX: f64 = 20.0;

/// A value for each of LANES consecutive components.
type Lanes = [f64; LANES];

/// Complex numbers as (re, im).
type Complex = [f64; 2];

/// What a sea is generated for. The sea is a deterministic function of these values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WaveSpec {
    /// Hs, the significant wave height 4√m₀ [m], > 0.
    pub significant_height: f64,
    /// Tp, the peak period [s], > 0.
    pub peak_period: f64,
    /// JONSWAP peak enhancement γ, 1 (Pierson–Moskowitz) … 20.
    pub gamma: f64,
    /// Direction the waves travel towards, from +x towards +y [rad].
    pub heading: f64,
    /// Seed of the ChaCha8 stream of phases.
    pub seed: u64,
    /// h, the depth of the seabed [m], > 0.
    pub water_depth: f64,
}

/// One component of the sea: η_n = amplitude·cos(wavenumber·s − 2π·frequency·t + phase).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaveComponent {
    /// [Hz]
    pub frequency: f64,
    /// [m]
    pub amplitude: f64,
    /// [rad/m]
    pub wavenumber: f64,
    /// [rad], in [0, 2π)
    pub phase: f64,
}

/// A generated sea: the spec, the components and what evaluation needs of them.
pub struct Waves {
    spec: WaveSpec,
    /// Grid spacing Δk [rad/m]; component n has k = (m0 + n)·Δk.
    dk: f64,
    m0: usize,
    /// (cos β, sin β)
    direction: [f64; 2],
    omega: Vec<f64>,
    phase: Vec<f64>,
    /// The weights of the three sums, LANES components a chunk: a_n for η; a_n ω_n / (1 −
    /// e^{−2k_n h}) for the velocity (its amplitude without the depth factor); that times ω_n
    /// for the acceleration.
    amplitude: Vec<Lanes>,
    speed: Vec<Lanes>,
    accel: Vec<Lanes>,
    /// For the velocity and for the acceleration at depths [j·DEPTH_STEP, (j + 1)·DEPTH_STEP),
    /// the chunks summed and how many of them with the seabed's image (`cutoff_tables`).
    cut_speed: Vec<[u16; 2]>,
    cut_accel: Vec<[u16; 2]>,
    /// The RMS of the horizontal orbital velocity at j·DEPTH_STEP [m/s] (`cutoff_tables`).
    speed_rms: Vec<f64>,
    cache: Mutex<PhasorCache>,
}

/// By hand because a Mutex is not Clone: the clone's cache starts empty, which changes no
/// result.
impl Clone for Waves {
    fn clone(&self) -> Self {
        Waves {
            spec: self.spec.clone(),
            dk: self.dk,
            m0: self.m0,
            direction: self.direction,
            omega: self.omega.clone(),
            phase: self.phase.clone(),
            amplitude: self.amplitude.clone(),
            speed: self.speed.clone(),
            accel: self.accel.clone(),
            cut_speed: self.cut_speed.clone(),
            cut_accel: self.cut_accel.clone(),
            speed_rms: self.speed_rms.clone(),
            cache: Mutex::new(PhasorCache::new()),
        }
    }
}

impl std::fmt::Debug for Waves {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.omega.len();
        f.debug_struct("Waves")
            .field("spec", &self.spec)
            .field("components", &n)
            .field(
                "band",
                &format_args!(
                    "{:.4} … {:.4} Hz",
                    self.omega[0] / TAU,
                    self.omega[n - 1] / TAU
                ),
            )
            .field("dk", &self.dk)
            .finish()
    }
}

/// Seas compare by their specs: the spec determines the sea.
impl PartialEq for Waves {
    fn eq(&self, other: &Self) -> bool {
        self.spec == other.spec
    }
}

/// One-sided JONSWAP variance density S(f) [m²/Hz] at f [Hz] for Hs [m], Tp [s] and γ
/// (DNV-RP-C205 §3.5.5 per Hz; 0 for f ≤ 0).
pub fn jonswap(f: f64, hs: f64, tp: f64, gamma: f64) -> f64 {
    if f <= 0.0 {
        return 0.0;
    }
    // In f the 2π's of S(ω) and of dω = 2π df cancel: ω/ωp = f/fp.
    let fp = 1.0 / tp;
    let x = f / fp;
    let pm = 5.0 / 16.0 * hs * hs * fp.powi(4) * f.powi(-5) * (-1.25 / x.powi(4)).exp();
    let sigma = if x <= 1.0 { 0.07 } else { 0.09 };
    let peak = gamma.powf((-(x - 1.0).powi(2) / (2.0 * sigma * sigma)).exp());
    (1.0 - 0.287 * gamma.ln()) * pm * peak
}

/// The wavenumber k [rad/m] of angular frequency ω [rad/s] in water of depth h [m]:
/// ω² = g·k·tanh(k·h) by Newton's method from Eckart's k = (ω²/g)/√tanh(ω²h/g) (within 5 %
/// of the root), to 1e-12 relative.
fn wavenumber(omega: f64, h: f64) -> f64 {
    let deep = omega * omega / GRAVITY;
    let mut k = deep / (deep * h).tanh().sqrt();
    for _ in 0..50 {
        let t = (k * h).tanh();
        let residual = GRAVITY * k * t - omega * omega;
        let slope = GRAVITY * (t + k * h * (1.0 - t * t));
        let step = residual / slope;
        k -= step;
        if step.abs() <= 1e-12 * k {
            break;
        }
    }
    k
}

/// ω(k) on depth h [rad/s].
fn frequency(k: f64, h: f64) -> f64 {
    (GRAVITY * k * (k * h).tanh()).sqrt()
}

/// e^{i(φ − ω t)}: the one function both the cache and an uncached call use.
#[inline]
fn time_phasor(omega: f64, phase: f64, t: f64) -> Complex {
    let (s, c) = (phase - omega * t).sin_cos();
    [c, s]
}

#[inline(always)]
fn mul(a: Complex, b: Complex) -> Complex {
    [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]]
}

/// z^m by squaring.
fn power(mut z: Complex, mut m: usize) -> Complex {
    let mut out = [1.0, 0.0];
    while m > 0 {
        if m & 1 == 1 {
            out = mul(out, z);
        }
        z = mul(z, z);
        m >>= 1;
    }
    out
}

/// The time phasors of LANES consecutive components.
#[derive(Clone, Copy, Default)]
struct Phasors {
    re: Lanes,
    im: Lanes,
}

/// Time phasors of recent times, each filled as far as a call has needed.
struct PhasorCache {
    slots: [Slot; CACHE_SLOTS],
    /// The slot a new time replaces (round robin).
    next: usize,
}

struct Slot {
    /// `t.to_bits()` of the time the phasors are for.
    time: u64,
    /// Chunks 0 … filled − 1 are valid.
    filled: usize,
    phasors: Box<[Phasors; CHUNKS]>,
}

impl PhasorCache {
    fn new() -> Self {
        PhasorCache {
            slots: std::array::from_fn(|_| Slot {
                time: 0,
                filled: 0,
                phasors: Box::new([Phasors::default(); CHUNKS]),
            }),
            next: 0,
        }
    }

    /// The phasors at `t` of the first `chunks` chunks of components.
    fn phasors(&mut self, t: f64, chunks: usize, omega: &[f64], phase: &[f64]) -> &[Phasors] {
        let bits = t.to_bits();
        let i = match self.slots.iter().position(|s| s.time == bits) {
            Some(i) => i,
            None => {
                let i = self.next;
                self.next = (i + 1) % CACHE_SLOTS;
                self.slots[i].time = bits;
                self.slots[i].filled = 0;
                i
            }
        };
        let slot = &mut self.slots[i];
        if slot.filled < chunks {
            fill(
                &mut slot.phasors[slot.filled..chunks],
                slot.filled,
                omega,
                phase,
                t,
            );
            slot.filled = chunks;
        }
        &slot.phasors[..chunks]
    }
}

/// The phasors at `t` of the chunks from `first` on.
fn fill(out: &mut [Phasors], first: usize, omega: &[f64], phase: &[f64], t: f64) {
    for (c, p) in out.iter_mut().enumerate() {
        for j in 0..LANES {
            let n = (first + c) * LANES + j;
            [p.re[j], p.im[j]] = time_phasor(omega[n], phase[n], t);
        }
    }
}

/// Σ_n w_n·P_n·ζ^n over the chunks given, for each of the M weight sets `w`, by Horner's rule
/// in y = ζ^LANES on LANES independent chains, chain j taking components j, j + LANES, …
/// (so that each step need not wait for the one before): each chain's (re, im), which `join`
/// joins.
#[inline(always)]
fn horner<const M: usize>(w: [&[Lanes]; M], phasors: &[Phasors], y: Complex) -> [[Lanes; 2]; M] {
    let mut acc = [[[0.0; LANES]; 2]; M];
    for (c, p) in phasors.iter().enumerate().rev() {
        for (m, [re, im]) in acc.iter_mut().enumerate() {
            let wc = &w[m][c];
            for j in 0..LANES {
                (re[j], im[j]) = (
                    re[j] * y[0] - im[j] * y[1] + wc[j] * p.re[j],
                    re[j] * y[1] + im[j] * y[0] + wc[j] * p.im[j],
                );
            }
        }
    }
    acc
}

/// ζ^m0·Σ_j ζ^j·chain_j: the sum from the Horner chains.
#[inline(always)]
fn join(chains: [Lanes; 2], z: Complex, z_m0: Complex) -> Complex {
    let [re, im] = chains;
    let mut sum = [0.0, 0.0];
    let mut zj = z_m0;
    for (r, i) in re.into_iter().zip(im) {
        let c = mul(zj, [r, i]);
        sum = [sum[0] + c[0], sum[1] + c[1]];
        zj = mul(zj, z);
    }
    sum
}

impl Waves {
    /// Generates the sea of `spec` (under a millisecond for the site's 325 m; the tables grow
    /// with the water depth).
    pub fn generate(spec: &WaveSpec) -> Result<Self, String> {
        let check = |ok: bool, what: &str, value: f64| {
            if ok {
                Ok(())
            } else {
                Err(format!("wave {what}, got {value}"))
            }
        };
        let hs = spec.significant_height;
        let tp = spec.peak_period;
        let h = spec.water_depth;
        check(
            hs.is_finite() && hs > 0.0,
            "significant height must be finite and > 0 m",
            hs,
        )?;
        check(
            tp.is_finite() && tp > 0.0,
            "peak period must be finite and > 0 s",
            tp,
        )?;
        check(
            (1.0..=GAMMA_MAX).contains(&spec.gamma),
            "peak enhancement gamma must be in [1, 20]",
            spec.gamma,
        )?;
        check(
            spec.heading.is_finite(),
            "heading must be finite",
            spec.heading,
        )?;
        check(
            h.is_finite() && h > 0.0,
            "water depth must be finite and > 0 m",
            h,
        )?;

        // Cells of width Δk centred on integer multiples of Δk; the top cell ends at k_hi and
        // the lowest holds k_lo. Δk depends on how many cells lie below k_lo, so search for
        // the number of cells M up to the top that leaves exactly COMPONENTS in the band.
        let fp = 1.0 / tp;
        let k_lo = wavenumber(TAU * BAND_LOW * fp, h);
        let k_hi = wavenumber(TAU * BAND_HIGH * fp, h);
        let below = |m: usize| ((k_lo * (m as f64 + 0.5) / k_hi).round() as usize).max(1);
        let top = (COMPONENTS..)
            .find(|&m| m + 1 - below(m) == COMPONENTS)
            .expect("each further cell adds at most one to the count");
        let dk = k_hi / (top as f64 + 0.5);
        let m0 = below(top);

        let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
        let mut omega = Vec::with_capacity(COMPONENTS);
        let mut phase = Vec::with_capacity(COMPONENTS);
        let mut amplitude = Vec::with_capacity(COMPONENTS);
        let mut speed = Vec::with_capacity(COMPONENTS);
        for n in 0..COMPONENTS {
            let m = (m0 + n) as f64;
            let k = m * dk;
            let w = frequency(k, h);
            let df = (frequency((m + 0.5) * dk, h) - frequency((m - 0.5) * dk, h)) / TAU;
            let a = (2.0 * jonswap(w / TAU, hs, tp, spec.gamma) * df).sqrt();
            omega.push(w);
            phase.push(TAU * ((rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)));
            amplitude.push(a);
            speed.push(a * w / -(-2.0 * k * h).exp_m1());
        }
        let accel: Vec<f64> = speed.iter().zip(&omega).map(|(s, w)| s * w).collect();
        if !(dk.is_finite() && dk > 0.0 && accel.iter().all(|a| a.is_finite())) {
            return Err(format!(
                "waves of significant height {hs:e} m and peak period {tp:e} s on {h:e} m of \
                 water overflow"
            ));
        }

        let ([cut_speed, cut_accel], [speed_rms, _]) = cutoff_tables(dk, m0, [&speed, &accel], h);
        let chunks = |v: &[f64]| -> Vec<Lanes> {
            v.chunks_exact(LANES)
                .map(|c| c.try_into().expect("LANES values"))
                .collect()
        };
        Ok(Waves {
            spec: spec.clone(),
            dk,
            m0,
            direction: [spec.heading.cos(), spec.heading.sin()],
            cut_speed,
            cut_accel,
            speed_rms,
            amplitude: chunks(&amplitude),
            speed: chunks(&speed),
            accel: chunks(&accel),
            omega,
            phase,
            cache: Mutex::new(PhasorCache::new()),
        })
    }

    /// What the sea was generated for.
    pub fn spec(&self) -> &WaveSpec {
        &self.spec
    }

    /// The components, in ascending wavenumber (the order the phases were drawn in).
    pub fn components(&self) -> impl Iterator<Item = WaveComponent> + '_ {
        (0..self.omega.len()).map(move |n| WaveComponent {
            frequency: self.omega[n] / TAU,
            amplitude: self.amplitude[n / LANES][n % LANES],
            wavenumber: (self.m0 + n) as f64 * self.dk,
            phase: self.phase[n],
        })
    }

    /// How many components a point at `depth` [m] sums for its velocity and acceleration
    /// (see "Cutoff" above).
    pub fn components_at(&self, depth: f64) -> usize {
        self.cut_both(depth)[0] * LANES
    }

    /// The RMS of the horizontal orbital velocity at `depth` [m/s], as at the top of its
    /// `DEPTH_STEP` (the larger: it falls with depth).
    pub fn speed_rms(&self, depth: f64) -> f64 {
        self.speed_rms[self.depth_index(depth)]
    }

    /// The larger of the velocity's and the acceleration's cuts at `depth`.
    fn cut_both(&self, depth: f64) -> [usize; 2] {
        let j = self.depth_index(depth);
        let ([a, b], [c, d]) = (self.cut_speed[j], self.cut_accel[j]);
        [a.max(c) as usize, b.max(d) as usize]
    }

    fn depth_index(&self, depth: f64) -> usize {
        let d = depth.clamp(0.0, self.spec.water_depth);
        // NaN casts to 0: the surface's count, and the NaN carries on into the result.
        ((d * (1.0 / DEPTH_STEP)) as usize).min(self.cut_speed.len() - 1)
    }

    /// η [m], up, at earth (x, y) and time t [s].
    pub fn elevation(&self, x: f64, y: f64, t: f64) -> f64 {
        let s = x * self.direction[0] + y * self.direction[1];
        let (sin, cos) = (self.dk * s).sin_cos();
        let z = [cos, sin];
        self.with_phasors(t, CHUNKS, |phasors| {
            let [chains] = horner([&self.amplitude], phasors, power(z, LANES));
            join(chains, z, power(z, self.m0))[0]
        })
    }

    /// The water's velocity [m/s] in the earth frame (x, y, down) at earth point `p` and time
    /// `t` [s]. Does not allocate.
    pub fn velocity(&self, p: &Vector3<f64>, t: f64) -> Vector3<f64> {
        let cut = self.cut_speed[self.depth_index(p.z)].map(usize::from);
        let [v] = self.sums([&self.speed], cut, p, t);
        self.earth(along_up(v))
    }

    /// The water's local acceleration ∂v/∂t [m/s²] in the earth frame at `p` and `t`.
    pub fn acceleration(&self, p: &Vector3<f64>, t: f64) -> Vector3<f64> {
        let cut = self.cut_accel[self.depth_index(p.z)].map(usize::from);
        let [a] = self.sums([&self.accel], cut, p, t);
        self.earth(rates(a))
    }

    /// Velocity and local acceleration together, for less than the price of two.
    pub fn kinematics(&self, p: &Vector3<f64>, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let [v, a] = self.sums([&self.speed, &self.accel], self.cut_both(p.z), p, t);
        (self.earth(along_up(v)), self.earth(rates(a)))
    }

    /// The earth vector of (`along` the heading, `up`).
    fn earth(&self, (along, up): (f64, f64)) -> Vector3<f64> {
        Vector3::new(along * self.direction[0], along * self.direction[1], -up)
    }

    /// Runs `f` on the time phasors of the first `chunks` chunks of components at `t`: the
    /// cache's if it is free, else computed on the stack (the same values).
    #[inline]
    fn with_phasors<R>(&self, t: f64, chunks: usize, f: impl FnOnce(&[Phasors]) -> R) -> R {
        if let Ok(mut cache) = self.cache.try_lock() {
            return f(cache.phasors(t, chunks, &self.omega, &self.phase));
        }
        let mut own = [Phasors::default(); CHUNKS];
        fill(&mut own[..chunks], 0, &self.omega, &self.phase, t);
        f(&own[..chunks])
    }

    /// For each set of weights `w` (`speed`, `accel`) at point `p` and time `t`, summed over
    /// the first `chunks` chunks, A = Σ w_n P_n ζ^{m_n}, and over the first `images`,
    /// B = Σ w_n P_n ξ^{m_n}: P_n the time phasor, ζ = e^{Δk(−d + is)} and ξ =
    /// e^{Δk(d − 2h + is)}, so that w_n (D⁻_n ± D⁺_n) e^{iθ_n} = w_n P_n (ζ^{m_n} ± ξ^{m_n})
    /// with D⁻ = e^{−kd} and D⁺ = e^{−k(2h−d)}: two polynomials (`along_up`, `rates`).
    #[inline(always)]
    fn sums<const M: usize>(
        &self,
        w: [&[Lanes]; M],
        [chunks, images]: [usize; 2],
        p: &Vector3<f64>,
        t: f64,
    ) -> [(Complex, Complex); M] {
        let d = p.z.clamp(0.0, self.spec.water_depth);
        let s = p.x * self.direction[0] + p.y * self.direction[1];
        let (sin, cos) = (self.dk * s).sin_cos();
        let decay = (-self.dk * d).exp();
        let zeta = [decay * cos, decay * sin];
        let (zeta_lanes, zeta_m0) = (power(zeta, LANES), power(zeta, self.m0));

        self.with_phasors(t, chunks, |phasors| {
            let a = horner(w, phasors, zeta_lanes).map(|c| join(c, zeta, zeta_m0));
            if images == 0 {
                return a.map(|a| (a, [0.0; 2]));
            }
            // ξ = q·ζ with q = e^{−2Δk(h−d)} real (not e^{−2Δkh}/decay², which is 0/0 where
            // both underflow).
            let q = (-2.0 * self.dk * (self.spec.water_depth - d)).exp();
            let scale = |z: Complex, f: f64| [z[0] * f, z[1] * f];
            let (xi, xi_lanes) = (scale(zeta, q), scale(zeta_lanes, q.powi(LANES as i32)));
            let xi_m0 = scale(zeta_m0, q.powi(self.m0 as i32));
            let b = horner(w, &phasors[..images], xi_lanes).map(|c| join(c, xi, xi_m0));
            std::array::from_fn(|m| (a[m], b[m]))
        })
    }
}

/// The velocity along the heading and up from the sums (A, B) of `Waves::sums` with the
/// weights `speed`: Σ w (D⁻ + D⁺) cos θ = Re(A + B), Σ w (D⁻ − D⁺) sin θ = Im(A − B).
fn along_up((a, b): (Complex, Complex)) -> (f64, f64) {
    (a[0] + b[0], a[1] - b[1])
}

/// Their time derivatives from the sums with the weights `accel` (ω·speed): ∂θ/∂t = −ω, so
/// Σ ω w (D⁻ + D⁺) sin θ = Im(A + B) and −Σ ω w (D⁻ − D⁺) cos θ = −Re(A − B).
fn rates((a, b): (Complex, Complex)) -> (f64, f64) {
    (a[1] + b[1], b[0] - a[0])
}

/// For each depth d_j = j·DEPTH_STEP from 0 to h, the chunks of components to sum and how
/// many of them with the image term, for each set of weights `w`: the fewest components K
/// whose tail Σ_{n≥K} w_n (D⁻_n + D⁺_n)(d_j) is at most CUTOFF/2 times the RMS at d_{j+1},
/// √(Σ w_n² (D⁻_n + D⁺_n)²(d_{j+1})/2), and the fewest I ≤ K whose image terms left out,
/// Σ_{I≤n<K} w_n D⁺_n(d_{j+1}), are at most the same. D⁻ + D⁺ falls with depth and D⁺ rises,
/// so the two bounds hold on all of [d_j, d_{j+1}], and what is left out is at most CUTOFF
/// times the RMS there. Each weight's RMS at d_j, √(Σ w_n² (D⁻_n + D⁺_n)²(d_j)/2), comes back
/// too.
fn cutoff_tables<const M: usize>(
    dk: f64,
    m0: usize,
    w: [&[f64]; M],
    h: f64,
) -> ([Vec<[u16; 2]>; M], [Vec<f64>; M]) {
    let n = w[0].len();
    let depths = (h / DEPTH_STEP).ceil() as usize + 1;
    let depth = |j: usize| (j as f64 * DEPTH_STEP).min(h);
    // D⁻_n = e^{−k_n d} and D⁺_n = e^{−k_n(2h−d)} at depth d, k_n = (m0 + n)·Δk.
    let factors = |d: f64| {
        let ratio = [(-dk * d).exp(), (-dk * (2.0 * h - d)).exp()];
        let mut f = ratio.map(|r| r.powi(m0 as i32));
        (0..n)
            .map(|_| {
                let out = f;
                f = [f[0] * ratio[0], f[1] * ratio[1]];
                out
            })
            .collect::<Vec<_>>()
    };
    let chunks = |n: usize| n.div_ceil(LANES) as u16;
    let mut tables: [Vec<[u16; 2]>; M] = std::array::from_fn(|_| Vec::with_capacity(depths));
    let mut rms: [Vec<f64>; M] = std::array::from_fn(|_| Vec::with_capacity(depths));
    let rms_of = |w: &[f64], f: &[[f64; 2]]| {
        let sum: f64 = (0..n).map(|i| (w[i] * (f[i][0] + f[i][1])).powi(2)).sum();
        (0.5 * sum).sqrt()
    };
    for j in 0..depths {
        let (here, next) = (factors(depth(j)), factors(depth(j + 1)));
        for ((table, rms), w) in tables.iter_mut().zip(rms.iter_mut()).zip(w) {
            rms.push(rms_of(w, &here));
            let budget = 0.5 * CUTOFF * rms_of(w, &next);
            // The count from the top down while the tail stays within the budget.
            let within = |from: usize, term: &dyn Fn(usize) -> f64| {
                let (mut i, mut tail) = (from, 0.0);
                while i > 0 {
                    tail += term(i - 1);
                    if tail > budget {
                        break;
                    }
                    i -= 1;
                }
                i
            };
            let kept = within(n, &|i| w[i] * (here[i][0] + here[i][1]));
            let images = within(kept, &|i| w[i] * next[i][1]);
            table.push([chunks(kept), chunks(images)]);
        }
    }
    (tables, rms)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(seed: u64) -> WaveSpec {
        WaveSpec {
            significant_height: 2.0,
            peak_period: 10.0,
            gamma: 3.3,
            heading: 0.0,
            seed,
            water_depth: 325.0,
        }
    }

    /// The sea of `w` with every component but `j` silenced, all of them evaluated.
    fn single(w: &Waves, j: usize) -> Waves {
        let mut s = w.clone();
        for n in (0..COMPONENTS).filter(|&n| n != j) {
            s.amplitude[n / LANES][n % LANES] = 0.0;
            s.speed[n / LANES][n % LANES] = 0.0;
            s.accel[n / LANES][n % LANES] = 0.0;
        }
        s.cut_speed.fill([CHUNKS as u16; 2]);
        s.cut_accel.fill([CHUNKS as u16; 2]);
        s
    }

    /// Airy's velocity and acceleration written out for each component with cosh and sinh,
    /// summed over all of them.
    fn airy(w: &Waves, p: &Vector3<f64>, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let h = w.spec.water_depth;
        let d = p.z.clamp(0.0, h);
        let (c, s) = (w.spec.heading.cos(), w.spec.heading.sin());
        let (mut v, mut a) = (Vector3::zeros(), Vector3::zeros());
        for q in w.components() {
            let (k, om) = (q.wavenumber, TAU * q.frequency);
            let theta = k * (p.x * c + p.y * s) - om * t + q.phase;
            let ch = (k * (h - d)).cosh() / (k * h).sinh();
            let sh = (k * (h - d)).sinh() / (k * h).sinh();
            let (u, up) = (q.amplitude * om * ch, q.amplitude * om * sh);
            v += Vector3::new(u * c * theta.cos(), u * s * theta.cos(), -up * theta.sin());
            a += om * Vector3::new(u * c * theta.sin(), u * s * theta.sin(), up * theta.cos());
        }
        (v, a)
    }

    /// RMS of the horizontal velocity and of the acceleration at depth d.
    fn rms(w: &Waves, d: f64) -> (f64, f64) {
        let h = w.spec.water_depth;
        let (mut sv, mut sa) = (0.0, 0.0);
        for q in w.components() {
            let k = q.wavenumber;
            let om = TAU * q.frequency;
            let u = q.amplitude * om * (k * (h - d)).cosh() / (k * h).sinh();
            sv += 0.5 * u * u;
            sa += 0.5 * (u * om).powi(2);
        }
        (sv.sqrt(), sa.sqrt())
    }

    /// Welch's estimate (Hann window, segments of `len` samples, half overlapping) of the
    /// one-sided density of `x` sampled every `dt`, up to bin `bins`.
    fn welch(x: &[f64], dt: f64, len: usize, bins: usize) -> Vec<f64> {
        let window: Vec<f64> = (0..len)
            .map(|i| 0.5 - 0.5 * (TAU * i as f64 / len as f64).cos())
            .collect();
        let norm: f64 = window.iter().map(|w| w * w).sum::<f64>();
        let mut out = vec![0.0; bins];
        let mut segments = 0;
        let mut start = 0;
        while start + len <= x.len() {
            let seg = &x[start..start + len];
            let mean = seg.iter().sum::<f64>() / len as f64;
            for (j, o) in out.iter_mut().enumerate() {
                let (mut re, mut im) = (0.0, 0.0);
                for (i, (v, w)) in seg.iter().zip(&window).enumerate() {
                    let arg = TAU * (j * i) as f64 / len as f64;
                    re += (v - mean) * w * arg.cos();
                    im -= (v - mean) * w * arg.sin();
                }
                *o += 2.0 * dt * (re * re + im * im) / norm;
            }
            segments += 1;
            start += len / 2;
        }
        out.iter().map(|v| v / segments as f64).collect()
    }

    #[test]
    fn twenty_minutes_of_sea_have_the_spectrum() {
        for h in [325.0, 50.0] {
            let waves = Waves::generate(&WaveSpec {
                water_depth: h,
                ..spec(1)
            })
            .unwrap();
            let hs = waves.spec.significant_height;
            let var: f64 = waves.components().map(|c| 0.5 * c.amplitude.powi(2)).sum();
            let dt = 0.5;
            let eta: Vec<f64> = (0..2400)
                .map(|i| waves.elevation(0.0, 0.0, i as f64 * dt))
                .collect();
            let mean = eta.iter().sum::<f64>() / eta.len() as f64;
            let std =
                (eta.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / eta.len() as f64).sqrt();
            let len = 512;
            let bin = 1.0 / (len as f64 * dt);
            let density = welch(&eta, dt, len, 128);
            let peak = density
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .unwrap()
                .0 as f64
                * bin;
            let strongest = waves
                .components()
                .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
                .unwrap()
                .frequency;
            let welch_var: f64 = density.iter().sum::<f64>() * bin;
            println!(
                "h {h} m: Σa²/2 / (Hs/4)² = {:.5}; 20-min std {std:.4} m = {:.4}·Hs/4; \
                 Welch peak {peak:.4} Hz (bin {bin:.4} Hz), strongest component {strongest:.4} Hz, \
                 Welch variance / Σa²/2 = {:.3}",
                var / (hs / 4.0).powi(2),
                std / (hs / 4.0),
                welch_var / var
            );
            assert!((var / (hs / 4.0).powi(2) - 1.0).abs() < 0.01);
            assert!((std / (hs / 4.0) - 1.0).abs() < 0.10);
            assert!((peak - 0.1).abs() <= bin, "{peak}");
            assert!((strongest - 0.1).abs() <= bin, "{strongest}");
        }
    }

    #[test]
    fn the_band_holds_all_but_a_tenth_of_a_percent() {
        // Simpson on a log grid: S is smooth in ln f.
        let integral = |lo: f64, hi: f64, gamma: f64| {
            let n = 20_000;
            let (a, b) = (lo.ln(), hi.ln());
            let hstep = (b - a) / n as f64;
            let g = |i: usize| {
                let f = (a + i as f64 * hstep).exp();
                jonswap(f, 2.0, 10.0, gamma) * f
            };
            let odd: f64 = (1..n).step_by(2).map(g).sum();
            let even: f64 = (2..n).step_by(2).map(g).sum();
            hstep / 3.0 * (g(0) + g(n) + 4.0 * odd + 2.0 * even)
        };
        for (gamma, most) in [(1.0, 0.0010), (3.3, 0.0007)] {
            let all = integral(1e-3, 50.0, gamma);
            let band = integral(0.05, 0.6, gamma);
            let below = integral(1e-3, 0.05, gamma) / all;
            println!(
                "γ {gamma}: outside [0.5, 6] fp {:.3e} of the variance, below 0.5 fp {below:.1e}",
                1.0 - band / all
            );
            assert!(1.0 - band / all < most && below < 1e-8);
        }
        // And the generated band: from the cell holding 0.5 fp to the edge at 6 fp.
        let waves = Waves::generate(&spec(1)).unwrap();
        let c: Vec<_> = waves.components().collect();
        let (dk, h) = (waves.dk, 325.0);
        let low_edge = frequency(c[0].wavenumber - 0.5 * dk, h) / TAU;
        let high_edge = frequency(c[COMPONENTS - 1].wavenumber + 0.5 * dk, h) / TAU;
        println!(
            "{} components, Δk {dk:.5} rad/m, cells {low_edge:.4} … {high_edge:.4} Hz, \
             centres {:.4} … {:.4} Hz",
            c.len(),
            c[0].frequency,
            c[COMPONENTS - 1].frequency
        );
        assert_eq!(c.len(), COMPONENTS);
        assert!(low_edge <= 0.05 && 0.05 <= frequency(c[0].wavenumber + 0.5 * dk, h) / TAU);
        assert!((high_edge - 0.6).abs() < 1e-12);
    }

    #[test]
    fn jonswap_integrates_to_hs_squared_over_sixteen() {
        for (gamma, within) in [(1.0, 1e-6), (3.3, 0.01), (7.0, 0.02)] {
            // Trapezoids on a fine grid; the ends hold nothing.
            let (n, lo, hi) = (400_000, 1e-3, 40.0);
            let df = (hi - lo) / n as f64;
            let m0: f64 = (0..=n)
                .map(|i| {
                    let w = if i == 0 || i == n { 0.5 } else { 1.0 };
                    w * jonswap(lo + i as f64 * df, 2.0, 10.0, gamma)
                })
                .sum::<f64>()
                * df;
            let ratio = m0 / 0.25;
            println!("γ {gamma}: ∫S df / (Hs²/16) = {ratio:.6}");
            assert!((ratio - 1.0).abs() < within, "{ratio}");
        }
        assert_eq!(jonswap(0.0, 2.0, 10.0, 3.3), 0.0);
        assert_eq!(jonswap(-1.0, 2.0, 10.0, 3.3), 0.0);
        // Peak enhancement: at fp, S_J / S_PM = γ·A_γ.
        let ratio = jonswap(0.1, 2.0, 10.0, 3.3) / jonswap(0.1, 2.0, 10.0, 1.0);
        assert!((ratio - 3.3 * (1.0 - 0.287 * 3.3f64.ln())).abs() < 1e-12);
    }

    #[test]
    fn the_dispersion_relation_is_solved() {
        for h in [1.0, 10.0, 50.0, 325.0, 5000.0] {
            for period in [2.0, 5.0, 10.0, 20.0, 60.0] {
                let om = TAU / period;
                let k = wavenumber(om, h);
                let r = GRAVITY * k * (k * h).tanh() / (om * om) - 1.0;
                assert!(r.abs() < 1e-12, "h {h}, T {period}: {r:e}");
                assert!((frequency(k, h) / om - 1.0).abs() < 1e-12);
            }
        }
        // Deep and shallow limits.
        let om = TAU / 8.0;
        assert!((wavenumber(om, 2000.0) / (om * om / GRAVITY) - 1.0).abs() < 1e-14);
        let shallow = wavenumber(TAU / 600.0, 10.0);
        assert!((shallow / (TAU / 600.0 / (GRAVITY * 10.0).sqrt()) - 1.0).abs() < 1e-4);
    }

    #[test]
    fn single_components_follow_airy() {
        for (h, j) in [(325.0, 0), (325.0, 60), (325.0, 299), (50.0, 0), (50.0, 60)] {
            let sea = Waves::generate(&WaveSpec {
                water_depth: h,
                heading: 0.7,
                ..spec(5)
            })
            .unwrap();
            let one = single(&sea, j);
            let q = one.components().nth(j).unwrap();
            assert_eq!(q, sea.components().nth(j).unwrap());
            let om = TAU * q.frequency;
            let (vs, as_) = (q.amplitude * om, q.amplitude * om * om);
            let mut worst = (0.0f64, 0.0f64, 0.0f64);
            for d in [0.0, 3.0, 10.0, 25.0, 49.5, 50.0, 75.0, 200.0, 325.0] {
                if d > h {
                    continue;
                }
                for i in 0..40 {
                    let t = 17.3 * i as f64;
                    let p = Vector3::new(550.0 + 3.1 * i as f64, -20.0 + i as f64, d);
                    let (v, a) = one.kinematics(&p, t);
                    let (v_ref, a_ref) = airy(&one, &p, t);
                    worst.0 = worst.0.max((v - v_ref).amax() / vs);
                    worst.1 = worst.1.max((a - a_ref).amax() / as_);
                    let dt = 1e-4;
                    let fd = (one.velocity(&p, t + dt) - one.velocity(&p, t - dt)) / (2.0 * dt);
                    worst.2 = worst.2.max((fd - a).amax() / as_);
                    let eta = one.elevation(p.x, p.y, t);
                    let theta =
                        q.wavenumber * (p.x * 0.7f64.cos() + p.y * 0.7f64.sin()) - om * t + q.phase;
                    assert!((eta - q.amplitude * theta.cos()).abs() < 1e-12 * q.amplitude);
                }
            }
            println!(
                "h {h} m, component {j} ({:.4} Hz, kh {:.2}): velocity {:.1e}, acceleration \
                 {:.1e} of aω, aω²; central difference in time {:.1e}",
                q.frequency,
                q.wavenumber * h,
                worst.0,
                worst.1,
                worst.2
            );
            assert!(
                worst.0 < 1e-9 && worst.1 < 1e-9 && worst.2 < 1e-6,
                "{worst:?}"
            );
        }
    }

    #[test]
    fn the_cutoff_leaves_out_less_than_a_millionth_of_the_rms() {
        for h in [325.0, 50.0] {
            let sea = Waves::generate(&WaveSpec {
                water_depth: h,
                heading: -0.4,
                ..spec(2)
            })
            .unwrap();
            for d in [0.0, 0.5, 10.0, 25.0, 50.0, 74.9, 75.0, 150.0, 325.0] {
                if d > h {
                    continue;
                }
                let (sv, sa) = rms(&sea, d);
                let (mut ev, mut ea) = (0.0f64, 0.0f64);
                for i in 0..400 {
                    let t = 3.7 * i as f64;
                    let p = Vector3::new(557.0 + 0.9 * i as f64, 10.0 - 0.05 * i as f64, d);
                    let (v, a) = sea.kinematics(&p, t);
                    let (v_ref, a_ref) = airy(&sea, &p, t);
                    ev = ev.max((v - v_ref).amax() / sv);
                    ea = ea.max((a - a_ref).amax() / sa);
                }
                let j = sea.depth_index(d);
                println!(
                    "h {h}, d {d:5.1}: {:3} components ({:?} chunks for the velocity, {:?} for \
                     the acceleration: summed, with images), RMS {sv:.3e} m/s, {sa:.3e} m/s²; \
                     largest error {ev:.1e}, {ea:.1e} of them",
                    sea.components_at(d),
                    sea.cut_speed[j],
                    sea.cut_accel[j]
                );
                assert!(ev < CUTOFF && ea < CUTOFF, "{ev:e} {ea:e}");
            }
        }
    }

    #[test]
    fn the_flow_is_free_of_divergence_and_curl() {
        let sea = Waves::generate(&WaveSpec {
            heading: 0.5,
            water_depth: 80.0,
            ..spec(3)
        })
        .unwrap();
        // Central differences within one metre of the cutoff table, whose entries may differ
        // by up to CUTOFF·σ; their own error is (k·e)²/6 ≤ 4e-7 for the shortest wave.
        let e = 1e-3;
        for d in [2.5, 30.5, 60.5] {
            let (sv, _) = rms(&sea, d);
            // The gradients' scale: the RMS velocity times the peak's wavenumber.
            let scale = sv * wavenumber(TAU * 0.1, 80.0);
            let (mut div, mut curl) = (0.0f64, 0.0f64);
            for i in 0..50 {
                let t = 11.0 * i as f64;
                let p = Vector3::new(100.0 + 7.0 * i as f64, 3.0 * i as f64, d);
                let grad = |axis: usize| {
                    let mut dp = Vector3::zeros();
                    dp[axis] = e;
                    (sea.velocity(&(p + dp), t) - sea.velocity(&(p - dp), t)) / (2.0 * e)
                };
                let (gx, gy, gz) = (grad(0), grad(1), grad(2));
                div = div.max((gx.x + gy.y + gz.z).abs() / scale);
                let c = Vector3::new(gy.z - gz.y, gz.x - gx.z, gx.y - gy.x);
                curl = curl.max(c.amax() / scale);
            }
            println!("d {d}: |div v|, |curl v| up to {div:.1e}, {curl:.1e} of σ_u·k_p");
            assert!(div < 1e-6 && curl < 1e-6, "{div:e} {curl:e}");
        }
    }

    #[test]
    fn the_seed_determines_the_sea() {
        let (a, b) = (
            Waves::generate(&spec(7)).unwrap(),
            Waves::generate(&spec(7)).unwrap(),
        );
        let c = Waves::generate(&spec(8)).unwrap();
        assert!(a.components().eq(b.components()));
        let p = Vector3::new(557.0, -3.0, 75.0);
        for t in [0.0, 0.1, 999.9] {
            assert_eq!(a.kinematics(&p, t), b.kinematics(&p, t));
            assert_eq!(
                a.elevation(1.0, 2.0, t).to_bits(),
                b.elevation(1.0, 2.0, t).to_bits()
            );
            assert_ne!(a.velocity(&p, t), c.velocity(&p, t));
        }
        let same = a
            .components()
            .zip(c.components())
            .filter(|(x, y)| x.phase == y.phase)
            .count();
        assert_eq!(same, 0);
        // Only the phases differ.
        assert!(a
            .components()
            .zip(c.components())
            .all(|(x, y)| x.amplitude == y.amplitude && x.frequency == y.frequency));
        // The first phase is the stream's first draw.
        let first = ChaCha8Rng::seed_from_u64(7).next_u64() >> 11;
        assert_eq!(
            a.components().next().unwrap().phase,
            TAU * first as f64 / (1u64 << 53) as f64
        );
        assert!(a.components().all(|q| (0.0..TAU).contains(&q.phase)));
    }

    #[test]
    fn the_cache_never_changes_a_result() {
        let sea = Waves::generate(&spec(4)).unwrap();
        let points: Vec<Vector3<f64>> = (0..12)
            .map(|i| Vector3::new(540.0 + 3.0 * i as f64, 0.0, [75.0, 0.0, 30.0, 200.0][i % 4]))
            .collect();
        let times = [0.0, 0.05, 0.05, 0.1, 0.1, 1e5, -3.0, 0.05, 0.15, 0.2, 0.0];
        // Each value from a fresh sea (empty cache) …
        let fresh: Vec<_> = times
            .iter()
            .flat_map(|&t| points.iter().map(move |p| (*p, t)))
            .map(|(p, t)| sea.clone().kinematics(&p, t))
            .collect();
        // … equals the value in a long run through the cache, deep points first …
        let mut i = 0;
        for &t in &times {
            for p in &points {
                assert_eq!(sea.kinematics(p, t), fresh[i], "t {t}, {p:?}");
                i += 1;
            }
        }
        // … and with the cache held elsewhere (another thread's call).
        let held = sea.cache.lock().unwrap();
        assert_eq!(
            sea.kinematics(&points[1], times[1]),
            fresh[points.len() + 1]
        );
        drop(held);
        let s = sea.clone();
        assert_eq!(
            s.elevation(3.0, 4.0, 12.5).to_bits(),
            sea.elevation(3.0, 4.0, 12.5).to_bits()
        );
    }

    #[test]
    fn above_the_surface_is_the_surface_and_below_the_seabed_the_seabed() {
        let sea = Waves::generate(&WaveSpec {
            water_depth: 60.0,
            ..spec(6)
        })
        .unwrap();
        let at = |z: f64| sea.kinematics(&Vector3::new(10.0, 2.0, z), 33.0);
        assert_eq!(at(-2.0), at(0.0));
        assert_eq!(at(61.0), at(60.0));
        // At the seabed the water moves along it only (but for what the cutoff leaves out).
        let (sigma, _) = rms(&sea, 60.0);
        let bed = at(60.0).0;
        println!(
            "at the seabed: w {:.1e} m/s, u {:.1e} m/s, RMS {sigma:.1e} m/s",
            bed.z, bed.x
        );
        assert!(bed.z.abs() < CUTOFF * sigma && bed.x.abs() > 1e-2 * sigma);
        // Non-finite input: NaN, no panic.
        let p = Vector3::new(f64::NAN, 0.0, 10.0);
        assert!(sea.velocity(&p, 0.0).x.is_nan());
        assert!(sea
            .velocity(&Vector3::new(0.0, 0.0, f64::NAN), 0.0)
            .x
            .is_nan());
        assert!(sea
            .acceleration(&Vector3::zeros(), f64::INFINITY)
            .x
            .is_nan());
        assert!(sea.elevation(0.0, 0.0, f64::NAN).is_nan());
        // Short waves over deep water vanish at the seabed: zero, not NaN from underflow.
        let deep = Waves::generate(&WaveSpec {
            peak_period: 2.0,
            water_depth: 5000.0,
            ..spec(6)
        })
        .unwrap();
        for z in [0.0, 5.0, 100.0, 4999.5, 5000.0] {
            let (v, a) = deep.kinematics(&Vector3::new(1.0, 2.0, z), 7.0);
            assert!(
                v.iter().chain(a.iter()).all(|x| x.is_finite()),
                "{z}: {v} {a}"
            );
        }
        assert_eq!(
            deep.velocity(&Vector3::new(1.0, 2.0, 5000.0), 7.0),
            Vector3::zeros()
        );
        let dbg = format!("{sea:?}");
        assert!(
            dbg.contains(&format!("components: {COMPONENTS}")) && dbg.len() < 400,
            "{dbg}"
        );
    }

    #[test]
    fn bad_specs_are_refused_naming_the_value() {
        let ok = spec(1);
        let cases = [
            (
                WaveSpec {
                    significant_height: 0.0,
                    ..ok.clone()
                },
                "significant height",
                "got 0",
            ),
            (
                WaveSpec {
                    significant_height: -1.5,
                    ..ok.clone()
                },
                "significant height",
                "got -1.5",
            ),
            (
                WaveSpec {
                    significant_height: f64::INFINITY,
                    ..ok.clone()
                },
                "significant height",
                "got inf",
            ),
            (
                WaveSpec {
                    peak_period: 0.0,
                    ..ok.clone()
                },
                "peak period",
                "got 0",
            ),
            (
                WaveSpec {
                    peak_period: f64::NAN,
                    ..ok.clone()
                },
                "peak period",
                "got NaN",
            ),
            (
                WaveSpec {
                    gamma: 0.9,
                    ..ok.clone()
                },
                "gamma",
                "got 0.9",
            ),
            (
                WaveSpec {
                    gamma: 20.5,
                    ..ok.clone()
                },
                "gamma",
                "got 20.5",
            ),
            (
                WaveSpec {
                    gamma: f64::NAN,
                    ..ok.clone()
                },
                "gamma",
                "got NaN",
            ),
            (
                WaveSpec {
                    heading: f64::NEG_INFINITY,
                    ..ok.clone()
                },
                "heading",
                "got -inf",
            ),
            (
                WaveSpec {
                    water_depth: 0.0,
                    ..ok.clone()
                },
                "water depth",
                "got 0",
            ),
            (
                WaveSpec {
                    water_depth: -325.0,
                    ..ok.clone()
                },
                "water depth",
                "got -325",
            ),
        ];
        for (s, what, value) in cases {
            let e = Waves::generate(&s).unwrap_err();
            assert!(e.contains(what) && e.ends_with(value), "{e}");
        }
        for gamma in [1.0, 20.0] {
            assert!(Waves::generate(&WaveSpec {
                gamma,
                ..ok.clone()
            })
            .is_ok());
        }
        let huge = WaveSpec {
            significant_height: 1e300,
            ..ok.clone()
        };
        let e = Waves::generate(&huge).unwrap_err();
        assert!(e.contains("1e300 m") && e.ends_with("overflow"), "{e}");
    }
}
