//! A rotor blade as the BEM solver sees it: the rotor's geometry, and the blade cut into
//! elements, each with its chord, pretwist and its own polar.
//!
//! Elements are the midpoints of equal-width annuli between hub and tip. An element's chord and
//! pretwist interpolate the blade's station table linearly in radius; its polar blends the two
//! neighbouring stations' tables linearly in radius. Each element's blended table is resampled
//! once, at construction, onto a uniform grid, so that its [`Polar`] lookup in the solver is a
//! direct index.

use crate::physics::polar::Polar;

/// Rotor geometry the element equations need.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotorGeometry {
    pub blades: usize,
    /// Hub and tip radius [m].
    pub hub: f64,
    pub tip: f64,
}

/// One row of a blade's station table.
#[derive(Clone, Debug, PartialEq)]
pub struct Station {
    /// Radius [m], chord [m] and pretwist [rad], positive turning the leading edge into the
    /// inflow.
    pub radius: f64,
    pub chord: f64,
    pub twist: f64,
}

/// Grid of the resampled element polars [deg]: fine enough that linear interpolation on it
/// reproduces the stations' own linear interpolation to well under 0.1 % in the attached range.
const GRID_STEP_DEG: f64 = 0.25;

/// One blade element with its own polar on a uniform grid.
#[derive(Clone, Debug, PartialEq)]
pub struct BladeElement {
    /// Radius of the element's midpoint and its width [m].
    pub radius: f64,
    pub width: f64,
    pub chord: f64,
    /// Pretwist [rad], positive turning the leading edge into the inflow.
    pub twist: f64,
    polar: Polar,
}

impl BladeElement {
    /// Lift and drag coefficients at angle of attack `alpha` [rad], any value (wrapped).
    #[inline]
    pub fn coefficients(&self, alpha: f64) -> (f64, f64) {
        let (cl, cd, _) = self.polar.coefficients(alpha);
        (cl, cd)
    }
}

/// The blade of `stations` (radii increasing) and their `polars`, one each, cut into `count`
/// elements between `hub` and `tip`.
pub fn elements(
    stations: &[Station],
    polars: &[Polar],
    hub: f64,
    tip: f64,
    count: usize,
) -> Result<Vec<BladeElement>, String> {
    if count == 0 {
        return Err("a blade needs at least one element".into());
    }
    if stations.len() < 2 || stations.windows(2).any(|w| w[1].radius <= w[0].radius) {
        return Err("blade table: radii must increase over at least two stations".into());
    }
    if polars.len() != stations.len() {
        return Err(format!(
            "blade table: {} stations but {} polars",
            stations.len(),
            polars.len()
        ));
    }
    let (st, pol) = (stations, polars);
    let width = (tip - hub) / count as f64;
    let grid = (360.0 / GRID_STEP_DEG).round() as usize + 1;
    (0..count)
        .map(|k| {
            let r = hub + (k as f64 + 0.5) * width;
            // Neighbouring stations and the weight of the outer one, clamped at the ends.
            let j = st.partition_point(|s| s.radius < r).clamp(1, st.len() - 1);
            let w = ((r - st[j - 1].radius) / (st[j].radius - st[j - 1].radius)).clamp(0.0, 1.0);
            let lerp = |a: f64, b: f64| a + w * (b - a);
            let angles: Vec<f64> = (0..grid)
                .map(|g| -180.0 + g as f64 * GRID_STEP_DEG)
                .collect();
            let (mut cl, mut cd) = (Vec::with_capacity(grid), Vec::with_capacity(grid));
            for a in &angles {
                let (l0, d0, _) = pol[j - 1].coefficients(a.to_radians());
                let (l1, d1, _) = pol[j].coefficients(a.to_radians());
                cl.push(lerp(l0, l1));
                cd.push(lerp(d0, d1));
            }
            let zeros = vec![0.0; grid];
            Ok(BladeElement {
                radius: r,
                width,
                chord: lerp(st[j - 1].chord, st[j].chord),
                twist: lerp(st[j - 1].twist, st[j].twist),
                polar: Polar::from_table(angles, cl, cd, zeros)?,
            })
        })
        .collect()
}
