//! A seeded, frozen, periodic 3-D turbulence field after Veers (*Three-dimensional wind
//! simulation*, SAND88-0152, 1988), as TurbSim builds it, with the FAU model's definitions
//! (docs/sources.md §7; the FAU model's `turbulence_constants_v3.m`), stored on two grids: a
//! coarse one over everywhere the moored turbine can go, for the slow part of the spectrum, and
//! a fine one that follows the rotors, for the fast part.
//!
//! **Intensity.** The FAU TI is the three-component one over the record,
//! TI = √(σu² + σv² + σw²)/U, and the field is isotropic, so each component has
//! σ = TI/√3 in units of the mean speed (the FAU value 37 % is about 21 % per component).
//!
//! **Spectrum.** One-sided S(f) = C·f^(−5/3) on the lines f_k = k/T of the record T
//! ([`TurbulenceSpec::record`], the FAU hour by default), from 1/T up to (not including)
//! [`F_HI`] = 2 Hz, the Nyquist frequency of the fine series' step [`DT`] = 0.25 s (the line at
//! exactly 2 Hz could carry only a cosine, whose variance would depend on its phase). C is set
//! by the discrete sum, Σ_k S(f_k)·Δf = σ² with Δf = 1/T. The lowest line alone holds 47 % of
//! the hour's variance, so the variance a point realises over the record is a random number;
//! each stored series is therefore scaled by one constant so that its variance over the record
//! is exactly its part of σ² (like TurbSim's ScaleIEC = 2). The FAU model runs its spectrum
//! to 10 Hz; of the f^(−5/3) variance between 1/3600 and 10 Hz, 0.177 % lies above 2 Hz.
//!
//! **Coherence.** Veers' isotropic form, the same for all three components, the components
//! mutually independent: Coh(r, f) = exp(−27·r·f/U_ref), r the distance across the flow,
//! U_ref = [`TurbulenceSpec::mean_speed`]. Its reach U/(27 f) is 213 m at 1/3600 Hz, 6 m at
//! 0.01 Hz and 0.6 m at 0.1 Hz: a grid can carry a frequency only where its spacing is well
//! below that reach, which is why there are two.
//!
//! **Two bands.** Each line's variance is split between the grids by a weight w(f): 1 up to
//! [`SPLIT`]\[0\] = 0.002 Hz, falling as cos² to 0 at [`SPLIT`]\[1\] = 0.004 Hz. The coarse grid
//! carries w·S, the fine one (1 − w)·S, each with the full Veers coherence between its nodes;
//! the field is their sum, so a point inside both sees S(f) on every line, and the two parts,
//! on different lines, are uncorrelated over the record.
//! - *Coarse grid*, fixed in the water: [`COARSE_SPACING`] = 8 m across and in depth, ±192 m
//!   across the start's mean flow and ±80 m in depth around its rotor axis (49 × 21 nodes), at
//!   [`COARSE_DT`] = 10 s (linear interpolation in time loses 1 % of the variance at
//!   0.004 Hz; the record is therefore a multiple of 10 s). Over 8 m the slow lines' coherence is 0.96 at 1/3600 Hz and 0.58 at 0.004 Hz.
//!   Beyond its edges a point takes the nearest edge's values (no mirrored copy of the field).
//!   The turbine wandered within −116…+86 m across and ±60 m in depth in 8 hours at TI 10 %.
//! - *Fine grid*, following the rotors: its nodes are spaced the hubs' half distance over
//!   round(that/4 m) (3.82 m for the seed design, so each hub sits on a node when the body is
//!   level and faces the field's direction), and it reaches 5 % past the rotor tips across and
//!   in depth (17 × 7 nodes for the seed), centred at every sub-step on the hubs' midpoint
//!   ([`Flow::follow`](super::Flow::follow)). Beyond its edges its contribution falls linearly
//!   to zero over one spacing. Its series are every [`DT`] = 0.25 s.
//!
//! The fast part moves with the rotors: a rotor meets it as if it held its mean place, which
//! gives its hub the spec's point spectrum and the two hubs the spec's coherence wherever the
//! turbine goes. What it leaves out is the frequency shift a frozen field's small eddies would
//! show a rotor drifting sideways through them, and the fast part seen by points far from the
//! rotors (the cable below the body, far probes): they meet the slow part only.
//!
//! **Synthesis** (`synthesis.rs`): per line the coefficients of all nodes of a grid with the
//! Veers coherence between them, by circulant embedding (2-D FFTs in f64 by rustfft's scalar
//! planner; no Cholesky factor), then each series by an inverse FFT in f32 (its rounding, about
//! 1e-6 of the series' RMS, is that of the f32 storage) by rustfft's planner, which takes its
//! AVX plans where the processor has AVX and FMA (1.5–2 times faster than the scalar plan),
//! stored as f32.
//!
//! **Random numbers.** `rand_chacha::ChaCha8Rng::seed_from_u64(seed)`, whose stream is the
//! same on every machine, six phases of ten bits from each `next_u64` (`synthesis::Phases`):
//! first the coarse grid's lines, then the fine grid's, each in the order
//! `synthesis::synthesize` states. No thread-local or OS randomness: the same
//! [`TurbulenceSpec`] gives a bit-identical field on the same build and on every machine with
//! AVX and FMA (the same FFT plans and arithmetic; only the platform's `exp`, `sin`, `cos` could
//! differ in a last bit, which the f32 storage almost always hides). A processor without them
//! runs the scalar plan, whose f32 rounding moves stored values by an ulp (1e-7 of their RMS).
//!
//! **Sampling** ([`TurbulenceField::sample`]). Taylor's frozen turbulence: the field is
//! advected with U_ref along its x axis, so the point p at time t reads the series at
//! τ = t − (p.x − x0)/U_ref, wrapped into [0, T), linearly interpolated in τ and bilinearly
//! across. The result is the fluctuation (u', v', w') in the field's frame in units of the
//! mean speed: the caller multiplies by the local mean speed. The field is frozen: it does not
//! evolve as it is carried along, and it repeats after one record.

mod grid;
mod synthesis;
#[cfg(test)]
pub(crate) mod tests;

use grid::Grid;
use nalgebra::{Vector2, Vector3};
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rustfft::FftPlannerScalar;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// Time step of the fine grid's series [s].
pub const DT: f64 = 0.25;
/// Upper end of the spectrum [Hz] (the Nyquist frequency of DT, itself left out).
pub const F_HI: f64 = 2.0;
/// Veers' coherence decrement a in exp(−a·r·f/U).
pub const COHERENCE_DECAY: f64 = 27.0;
/// The FAU model's record, the default [s].
pub const DEFAULT_RECORD: f64 = 3600.0;
/// The shortest and the longest record a field is made for [s].
pub const RECORD_RANGE: [f64; 2] = [60.0, 21_600.0];
/// The band between the grids [Hz]: below the first all the variance is the coarse grid's,
/// above the second all the fine grid's.
pub const SPLIT: [f64; 2] = [0.002, 0.004];
/// The coarse grid's spacing [m], its half widths across and in depth [nodes], its time step
/// [s], which divides the record.
pub const COARSE_SPACING: f64 = 8.0;
pub const COARSE_HALF_NODES: [usize; 2] = [24, 10];
pub const COARSE_DT: f64 = 10.0;
/// Fine samples per coarse one.
const COARSE_STEPS: usize = 40;
const _: () = assert!(COARSE_STEPS as f64 * DT == COARSE_DT);
/// The fine grid's spacing is the hubs' half distance over a whole number of cells near this
/// [m].
pub const FINE_SPACING_TARGET: f64 = 4.0;
/// The fine grid reaches this far past the rotor tips, in tip radii.
pub const FINE_REACH: f64 = 1.05;

/// What a field is generated for. The field is a deterministic function of these values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TurbulenceSpec {
    /// FAU three-component turbulence intensity √(σu²+σv²+σw²)/U over the record [-], ≥ 0.
    pub intensity: f64,
    /// Seed of the ChaCha8 stream of phases.
    pub seed: u64,
    /// U_ref, the mean speed the field is generated for and advected with [m/s], > 0.
    pub mean_speed: f64,
    /// The coordinate along `direction` at which the series time equals the simulation
    /// time [m] (the earth x for direction 0).
    pub x0: f64,
    /// Depth of the coarse grid's centre [m] (earth z, down).
    pub centre_depth: f64,
    /// The direction the field is carried along, from earth +x towards +y [rad]: the field's
    /// x axis. The field itself knows nothing of it; [`super::Flow`] samples it in that frame.
    pub direction: f64,
    /// The record's length, the field's period [s]: a multiple of [`COARSE_DT`] within
    /// [`RECORD_RANGE`].
    pub record: f64,
    /// Each hub's distance across from the hubs' midpoint [m], > 0.
    pub hub_offset: f64,
    /// The rotors' tip radius [m], > 0.
    pub rotor_radius: f64,
}

/// The two stored grids, for statistics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    Coarse,
    Fine,
}

/// A generated field: the spec and the two grids.
#[derive(Clone)]
pub struct TurbulenceField {
    spec: TurbulenceSpec,
    inv_speed: f64,
    coarse: Grid,
    /// Field-frame (y, z) of the coarse grid's node (0, 0) [m].
    coarse_origin: Vector2<f64>,
    fine: Grid,
    /// (y, z) of the fine grid's centre from its node (0, 0) [m].
    fine_half: Vector2<f64>,
    /// The largest negative part of an embedding set to zero (see `synthesis.rs`).
    clipped: f64,
}

impl std::fmt::Debug for TurbulenceField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let grid = |g: &Grid| {
            format!(
                "{} × {} nodes every {:.3} m, {} samples every {:.3} s",
                g.ny, g.nz, g.spacing, g.samples, g.dt
            )
        };
        f.debug_struct("TurbulenceField")
            .field("spec", &self.spec)
            .field("coarse", &grid(&self.coarse))
            .field("fine", &grid(&self.fine))
            .field("bytes", &self.bytes())
            .finish()
    }
}

/// Fields compare by their specs: the spec determines the field.
impl PartialEq for TurbulenceField {
    fn eq(&self, other: &Self) -> bool {
        self.spec == other.spec
    }
}

/// The coarse grid's share w(f) of a line's variance.
fn coarse_weight(f: f64) -> f64 {
    let [lo, hi] = SPLIT;
    if f <= lo {
        1.0
    } else if f >= hi {
        0.0
    } else {
        (FRAC_PI_2 * (f - lo) / (hi - lo)).cos().powi(2)
    }
}

/// The fine grid of `spec`: its spacing and its half sizes across and in depth [nodes].
fn fine_layout(spec: &TurbulenceSpec) -> (f64, [usize; 2]) {
    let cells = (spec.hub_offset / FINE_SPACING_TARGET).round().max(1.0);
    let spacing = spec.hub_offset / cells;
    let reach = FINE_REACH * spec.rotor_radius;
    let half = [
        ((spec.hub_offset + reach) / spacing).ceil() as usize,
        (reach / spacing).ceil() as usize,
    ];
    (spacing, half)
}

impl TurbulenceSpec {
    fn check(&self) -> Result<(), String> {
        let s = self;
        if !(s.intensity.is_finite() && s.intensity >= 0.0) {
            return Err(format!(
                "turbulence intensity must be finite and ≥ 0, got {}",
                s.intensity
            ));
        }
        if !(s.mean_speed.is_finite() && s.mean_speed > 0.0) {
            return Err(format!(
                "turbulence mean speed must be finite and > 0 m/s, got {}",
                s.mean_speed
            ));
        }
        for (name, v) in [
            ("direction", s.direction),
            ("x0", s.x0),
            ("centre depth", s.centre_depth),
        ] {
            if !v.is_finite() {
                return Err(format!("turbulence {name} must be finite, got {v}"));
            }
        }
        let [lo, hi] = RECORD_RANGE;
        let steps = s.record / COARSE_DT;
        if !(s.record >= lo && s.record <= hi && steps == steps.round()) {
            return Err(format!(
                "turbulence record must be a multiple of {COARSE_DT} s from {lo} to {hi} s, got {} s",
                s.record
            ));
        }
        for (name, v) in [
            ("hub offset", s.hub_offset),
            ("rotor radius", s.rotor_radius),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "turbulence {name} must be finite and > 0 m, got {v}"
                ));
            }
        }
        let (spacing, [hy, hz]) = fine_layout(s);
        if (2 * hy + 1) * (2 * hz + 1) > 2000 {
            return Err(format!(
                "the rotors' turbulence grid would need {} × {} nodes {spacing:.2} m apart: the rotor radius {} m is too large against the hubs' offset {} m",
                2 * hy + 1,
                2 * hz + 1,
                s.rotor_radius,
                s.hub_offset
            ));
        }
        Ok(())
    }
}

impl TurbulenceField {
    /// Time step of the fine series [s].
    pub const DT: f64 = DT;

    /// Generates the field for `spec` (about 60 ms in release for the hour).
    pub fn generate(spec: &TurbulenceSpec) -> Result<Self, String> {
        spec.check()?;
        let u = spec.mean_speed;
        let period = spec.record;
        let samples = (period / DT).round() as usize;
        let lines = samples / 2; // lines k = 1 … lines − 1, f < F_HI
        let sigma2 = spec.intensity.powi(2) / 3.0;
        let df = 1.0 / period;
        let shape = |k: usize| (k as f64 * df).powf(-5.0 / 3.0);
        let shape_sum: f64 = (1..lines).map(shape).sum();
        let level = sigma2 / (shape_sum * df);
        let amp = |k: usize| (level * shape(k) * df / 2.0).sqrt();
        let w = |k: usize| coarse_weight(k as f64 * df);
        let coarse_lines = (1..lines).take_while(|&k| w(k) > 0.0).count();
        let coarse_amp: Vec<f64> = (0..=coarse_lines)
            .map(|k| if k == 0 { 0.0 } else { amp(k) * w(k).sqrt() })
            .collect();
        let fine_amp: Vec<f64> = (0..lines)
            .map(|k| {
                if k == 0 {
                    0.0
                } else {
                    amp(k) * (1.0 - w(k)).sqrt()
                }
            })
            .collect();
        let coarse_share = (1..lines).map(|k| w(k) * shape(k)).sum::<f64>() / shape_sum;
        let decay = COHERENCE_DECAY / (period * u);

        let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
        let mut planner = FftPlannerScalar::new();
        let [cy, cz] = COARSE_HALF_NODES;
        let coarse_samples = samples / COARSE_STEPS;
        let mut coarse = Grid::zeros(
            2 * cy + 1,
            2 * cz + 1,
            COARSE_SPACING,
            coarse_samples,
            COARSE_DT,
        );
        let clip_coarse = synthesis::synthesize(
            &mut coarse,
            &coarse_amp,
            decay,
            sigma2 * coarse_share,
            &mut rng,
            &mut planner,
        )?;
        let (spacing, [hy, hz]) = fine_layout(spec);
        let mut fine = Grid::zeros(2 * hy + 1, 2 * hz + 1, spacing, samples, DT);
        let clip_fine = synthesis::synthesize(
            &mut fine,
            &fine_amp,
            decay,
            sigma2 * (1.0 - coarse_share),
            &mut rng,
            &mut planner,
        )?;
        Ok(TurbulenceField {
            spec: spec.clone(),
            inv_speed: 1.0 / u,
            coarse_origin: Vector2::new(
                -(cy as f64) * COARSE_SPACING,
                spec.centre_depth - cz as f64 * COARSE_SPACING,
            ),
            coarse,
            fine_half: Vector2::new(hy as f64 * spacing, hz as f64 * spacing),
            fine,
            clipped: clip_coarse.max(clip_fine),
        })
    }

    /// What the field was generated for.
    pub fn spec(&self) -> &TurbulenceSpec {
        &self.spec
    }

    /// Bytes of the stored series of both grids.
    pub fn bytes(&self) -> usize {
        self.coarse.bytes() + self.fine.bytes()
    }

    /// The fluctuation (u', v', w') in the field's frame, in units of the mean speed, at the
    /// field-frame point `p` and time `t` [s], with the fine grid centred at the field-frame
    /// (y, z) `centre` [m]. Does not allocate. NaN in any input gives NaN; never a panic.
    #[inline]
    pub fn sample(&self, p: &Vector3<f64>, t: f64, centre: &Vector2<f64>) -> Vector3<f64> {
        let tau = t - (p.x - self.spec.x0) * self.inv_speed;
        let o = self.coarse_origin;
        let slow = self
            .coarse
            .value(&self.coarse.locate(p.y - o.x, p.z - o.y), tau);
        let place = self.fine.locate_tapered(
            p.y - centre.x + self.fine_half.x,
            p.z - centre.y + self.fine_half.y,
        );
        let mut v = Vector3::new(slow[0], slow[1], slow[2]);
        if place.weight > 0.0 {
            let fast = self.fine.value(&place, tau);
            v += Vector3::new(fast[0], fast[1], fast[2]);
        }
        v
    }

    /// Nodes across and in depth, spacing [m], samples and their step [s] of one grid.
    pub fn layout(&self, part: Part) -> (usize, usize, f64, usize, f64) {
        let g = self.grid(part);
        (g.ny, g.nz, g.spacing, g.samples, g.dt)
    }

    /// The stored series of component c (0 u, 1 v, 2 w) at node (iy, iz) of one grid, in
    /// units of the mean speed: for statistics.
    pub fn node_series(&self, part: Part, iy: usize, iz: usize, c: usize) -> Vec<f32> {
        let g = self.grid(part);
        assert!(
            iy < g.ny && iz < g.nz && c < 3,
            "no node ({iy}, {iz}) component {c}"
        );
        (0..g.samples).map(|n| g.at(iz * g.ny + iy, n, c)).collect()
    }

    /// Field-frame (y, z) of node (iy, iz) of a grid [m], the fine one centred at `centre`.
    pub fn node_position(
        &self,
        part: Part,
        iy: usize,
        iz: usize,
        centre: &Vector2<f64>,
    ) -> Vector2<f64> {
        let g = self.grid(part);
        let ij = Vector2::new(iy as f64, iz as f64) * g.spacing;
        match part {
            Part::Coarse => self.coarse_origin + ij,
            Part::Fine => centre - self.fine_half + ij,
        }
    }

    /// The largest negative part of a circulant embedding's eigenvalues that was set to zero,
    /// relative to their sum.
    pub fn clipped(&self) -> f64 {
        self.clipped
    }

    fn grid(&self, part: Part) -> &Grid {
        match part {
            Part::Coarse => &self.coarse,
            Part::Fine => &self.fine,
        }
    }
}
