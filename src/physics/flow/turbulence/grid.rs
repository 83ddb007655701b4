//! One stored part of the field: a regular grid of nodes in the field's cross-flow plane, each
//! with the three components' periodic series, and its interpolation.

use crate::physics::numeric::floor_i64;

/// Nodes, spacing and series of one grid. Node (iy, iz) is number iz·ny + iy; the three
/// components of a node are stored side by side for each sample,
/// `data[(node·samples + n)·3 + c]`, so that the two samples a time interpolation reads of all
/// three components are six neighbouring values, one or two cache lines.
#[derive(Clone)]
pub(super) struct Grid {
    pub ny: usize,
    pub nz: usize,
    pub spacing: f64,
    inv_spacing: f64,
    pub samples: usize,
    pub dt: f64,
    inv_dt: f64,
    inv_samples: f64,
    /// The series, then one padding value for [`Grid::value`]'s four-lane reads.
    pub data: Vec<f32>,
}

/// Where a point falls in a grid: the first node of its cell, the fractions within it, and the
/// weight the grid's values take there (1 inside; see [`Grid::locate_tapered`]).
#[derive(Clone, Copy)]
pub(super) struct Place {
    node: usize,
    fy: f64,
    fz: f64,
    pub weight: f64,
}

/// The grid coordinate `g` (in spacings from the first node) held within [0, cells]: the cell
/// and the fraction in it, and how far outside `g` was [spacings]. NaN stays NaN in the
/// fraction (and casts to cell 0).
#[inline(always)]
fn hold(g: f64, cells: i64, len: f64) -> (usize, f64, f64) {
    let m = g.clamp(0.0, len);
    // Signed: a cast the processor does in one instruction, where usize's takes several.
    let i = (m as i64).min(cells - 1);
    let outside = (-g).max(g - len).max(0.0);
    (i as usize, m - i as f64, outside)
}

impl Grid {
    /// A grid of `ny` × `nz` nodes `spacing` apart with `samples` samples `dt` apart, zero.
    pub fn zeros(ny: usize, nz: usize, spacing: f64, samples: usize, dt: f64) -> Grid {
        Grid {
            ny,
            nz,
            spacing,
            inv_spacing: 1.0 / spacing,
            samples,
            dt,
            inv_dt: 1.0 / dt,
            inv_samples: 1.0 / samples as f64,
            data: vec![0.0; ny * nz * samples * 3 + 1],
        }
    }

    pub fn nodes(&self) -> usize {
        self.ny * self.nz
    }

    /// Bytes of the stored series.
    pub fn bytes(&self) -> usize {
        self.data.len() * std::mem::size_of::<f32>()
    }

    /// The place of grid coordinates (gy, gz) [m from node (0, 0)], held at the edges: outside
    /// the grid a point takes the nearest edge's values.
    #[inline(always)]
    pub fn locate(&self, gy: f64, gz: f64) -> Place {
        self.held(gy, gz).0
    }

    /// As [`Grid::locate`], with a weight that falls linearly from 1 at the edge to 0 one
    /// spacing outside it, so that the grid's contribution fades out continuously.
    #[inline(always)]
    pub fn locate_tapered(&self, gy: f64, gz: f64) -> Place {
        let (place, [oy, oz]) = self.held(gy, gz);
        Place {
            weight: (1.0 - oy).max(0.0) * (1.0 - oz).max(0.0),
            ..place
        }
    }

    /// The held place of (gy, gz) and how far outside the grid it was across and in depth
    /// [spacings].
    #[inline(always)]
    fn held(&self, gy: f64, gz: f64) -> (Place, [f64; 2]) {
        let (cy, cz) = (self.ny as i64 - 1, self.nz as i64 - 1);
        let (iy, fy, oy) = hold(gy * self.inv_spacing, cy, cy as f64);
        let (iz, fz, oz) = hold(gz * self.inv_spacing, cz, cz as f64);
        let place = Place {
            node: iz * self.ny + iy,
            fy,
            fz,
            weight: 1.0,
        };
        (place, [oy, oz])
    }

    /// The series' value at `place` and series time `tau` [s] (any real; the series is
    /// periodic): linear in time, bilinear in space, times the place's weight.
    #[inline(always)]
    pub fn value(&self, place: &Place, tau: f64) -> [f64; 3] {
        let s = tau * self.inv_dt;
        let fl = floor_i64(s);
        let ft = s - fl as f64; // exact; NaN for non-finite input
        let n0 = self.wrap(fl, s);
        let n1 = if n0 + 1 == self.samples { 0 } else { n0 + 1 };
        // In f32, the storage's precision: the weights' rounding (6e-8) is far below it.
        let (fy, fz, ft) = (place.fy as f32, place.fz as f32, ft as f32);
        let m = place.node;
        let corners = [
            (m, (1.0 - fy) * (1.0 - fz)),
            (m + 1, fy * (1.0 - fz)),
            (m + self.ny, (1.0 - fy) * fz),
            (m + self.ny + 1, fy * fz),
        ];
        // Every index below is at most the last corner's at the later sample: one check of
        // that one (true for every place `held` makes) bounds them all.
        let last = ((m + self.ny + 1) * self.samples + n0.max(n1)) * 3 + 3;
        if last >= self.data.len() {
            return [0.0; 3];
        }
        // Four lanes, the three components and the next value, which the weights carry along
        // unused: one vector load per sample instead of three scalar ones.
        let mut out = [0f32; 4];
        for (node, w) in corners {
            let base = node * self.samples;
            // SAFETY: base + n ≤ the last index's sample, so its four values are in `data`.
            let (a, b) = unsafe { (self.quad((base + n0) * 3), self.quad((base + n1) * 3)) };
            for c in 0..4 {
                out[c] += w * (a[c] + ft * (b[c] - a[c]));
            }
        }
        let k = place.weight;
        [out[0] as f64 * k, out[1] as f64 * k, out[2] as f64 * k]
    }

    /// Sample number `fl` (≈ `s`) taken into 0..samples, periodically, without a division.
    #[inline(always)]
    fn wrap(&self, fl: i64, s: f64) -> usize {
        let n = self.samples as i64;
        let mut r = fl.wrapping_sub(floor_i64(s * self.inv_samples).wrapping_mul(n));
        // The product's rounding can put r one period out either way.
        if r < 0 {
            r += n;
        } else if r >= n {
            r -= n;
        }
        // Only a non-finite time, whose fraction is NaN already, can still be out.
        if (0..n).contains(&r) {
            r as usize
        } else {
            0
        }
    }

    /// The four values from `i` on (the last one's fourth is the padding).
    ///
    /// # Safety
    /// `i + 3 < self.data.len()`.
    #[inline(always)]
    unsafe fn quad(&self, i: usize) -> [f32; 4] {
        // SAFETY: the caller's bound; an unaligned read of four f32.
        unsafe { std::ptr::read_unaligned(self.data.as_ptr().add(i) as *const [f32; 4]) }
    }

    /// Component `c` of node `node` at sample `n`.
    #[inline]
    pub fn at(&self, node: usize, n: usize, c: usize) -> f32 {
        self.data[(node * self.samples + n) * 3 + c]
    }
}
