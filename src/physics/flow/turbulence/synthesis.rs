//! Veers' method on one grid: for each spectral line, Fourier coefficients at the nodes with
//! the Veers coherence between them; then each node's series by an inverse FFT over the lines.
//!
//! The coherence of line k between two nodes is exp(−a_k·r), a function of their distance r
//! alone, so on a regular grid the coherence matrix is block-Toeplitz: it is embedded in a
//! circulant one on a torus of My × Mz ≥ 2(ny − 1) × 2(nz − 1) nodes, whose eigenvalues λ are
//! the 2-D FFT of the coherence on the torus, and the coefficients are the FFT of √(λ/M)·e^{iφ}
//! with one random phase φ per torus node, read at the grid's nodes (Dietrich & Newsam 1997;
//! Chan & Wood 1997). Their covariance is exactly the coherence wherever λ ≥ 0. Where the
//! exponential's reach is long against the torus some λ are negative; the torus is then padded
//! until the negative part is at most [`EMBEDDING_TOLERANCE`] of the trace, and what is left is
//! set to zero, which changes no coherence between the nodes by more than that (a unit test
//! measures it for every line of the default field). This costs two small 2-D FFTs per line
//! and component instead of a Cholesky factor of the nodes' matrix.

use super::grid::Grid;
use rand_chacha::rand_core::Rng;
use rand_chacha::ChaCha8Rng;
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlannerScalar};
use std::f64::consts::TAU;
use std::sync::Arc;

/// Below this coherence of the nearest nodes a line's coherence matrix is taken as the
/// identity: one independent phase per node. Against 1e-8 the stored values of the former
/// 8 m grid moved by at most 1.3e-6 of the mean speed (their RMS is 0.058).
const IDENTITY_COHERENCE: f64 = 1e-4;
/// The largest negative part of a circulant embedding's eigenvalues, relative to their sum,
/// left to be set to zero.
pub(super) const EMBEDDING_TOLERANCE: f64 = 1e-3;
/// Lines whose coefficients are written to the series together.
const BLOCK: usize = 64;

/// The smallest n' ≥ n whose only prime factors are 2, 3 and 5: sizes rustfft transforms fast.
fn smooth_size(n: usize) -> usize {
    let mut m = n.max(1);
    loop {
        let mut r = m;
        for p in [2, 3, 5] {
            while r.is_multiple_of(p) {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 1;
    }
}

/// The torus a line with coherence decay `decay` [1/m] is embedded in, the square roots of its
/// eigenvalues over M laid out [kz][ky], and the negative part set to zero (relative).
struct Embedding {
    pub my: usize,
    pub mz: usize,
    root: Vec<f64>,
    pub clipped: f64,
}

/// 2-D FFTs on tori of one size, with their buffers.
struct Torus {
    my: usize,
    mz: usize,
    /// The distance of each torus node from node (0, 0) over the torus [spacings], [z][y].
    distance: Vec<f64>,
    fy: Arc<dyn Fft<f64>>,
    fz: Arc<dyn Fft<f64>>,
    a: Vec<Complex<f64>>,
    b: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

impl Torus {
    fn new(planner: &mut FftPlannerScalar<f64>, my: usize, mz: usize) -> Torus {
        let fy = planner.plan_fft_forward(my);
        let fz = planner.plan_fft_forward(mz);
        let len = fy
            .get_inplace_scratch_len()
            .max(fz.get_inplace_scratch_len());
        let distance = (0..my * mz)
            .map(|i| {
                let (iy, iz) = (i % my, i / my);
                (iy.min(my - iy) as f64).hypot(iz.min(mz - iz) as f64)
            })
            .collect();
        Torus {
            my,
            mz,
            distance,
            fy,
            fz,
            a: vec![Complex::new(0.0, 0.0); my * mz],
            b: vec![Complex::new(0.0, 0.0); my * mz],
            scratch: vec![Complex::new(0.0, 0.0); len],
        }
    }

    /// The 2-D DFT of `a` laid out [z][y] into `b` laid out [ky][kz].
    fn transform(&mut self) {
        let (my, mz) = (self.my, self.mz);
        self.fy.process_with_scratch(&mut self.a, &mut self.scratch);
        for iz in 0..mz {
            for iy in 0..my {
                self.b[iy * mz + iz] = self.a[iz * my + iy];
            }
        }
        self.fz.process_with_scratch(&mut self.b, &mut self.scratch);
    }
}

/// Synthesises `grid`'s series: line k = 1 … amp.len() − 1 with amplitude `amp[k]` (the
/// √(S_k·Δf/2) of a lone node; 0: the grid carries no such line) and coherence decay
/// `decay·k` per metre between nodes; each series then scaled so that its variance over the
/// record is exactly `variance`. The phases ([`Phases`]) are drawn from `rng` line by line, u, v, w, and
/// within a component node by node (or torus node by torus node, z outer, y inner). Returns
/// the largest negative part of an embedding that was set to zero.
pub(super) fn synthesize(
    grid: &mut Grid,
    amp: &[f64],
    decay: f64,
    variance: f64,
    rng: &mut ChaCha8Rng,
    planner: &mut FftPlannerScalar<f64>,
) -> Result<f64, String> {
    let n = grid.samples;
    let nodes = grid.nodes();
    if amp.len() > n / 2 {
        return Err(format!(
            "{} lines do not fit a series of {n} samples",
            amp.len() - 1
        ));
    }
    let mut phases = Phases::new(rng);
    let (ny, nz, spacing) = (grid.ny, grid.nz, grid.spacing);
    // Series s = 3·node + component keeps its coefficients X(k) as f32 pairs in its own stretch
    // of the output, data[s·N + 2(k − 1)…], until its FFT replaces them by the series (no second
    // array, whose first touch by the OS cost more than the arithmetic). They are made line by
    // line for all series, and written BLOCK lines at a time, so that each series' stretch is
    // touched once per block, not once per line. Each series' energy Σ|X_k|² is summed on the
    // way: by Parseval its mean square is 2·Σ|X_k|².
    let series = 3 * nodes;
    let mut energy = vec![0.0; series];
    let mut block = vec![Complex::<f32>::new(0.0, 0.0); BLOCK * series];
    let mut tori: Vec<Torus> = Vec::new();
    let mut worst_clipped = 0.0f64;
    let lines = amp.len().saturating_sub(1);
    for first in (1..=lines).step_by(BLOCK) {
        let count = BLOCK.min(lines + 1 - first);
        for row in 0..count {
            let k = first + row;
            let a = amp[k];
            if a <= 0.0 {
                block[row * series..(row + 1) * series].fill(Complex::new(0.0, 0.0));
                continue;
            }
            let out = &mut block[row * series..(row + 1) * series];
            let mut put = |j: usize, c: usize, x: Complex<f64>| {
                out[3 * j + c] = Complex::new(x.re as f32, x.im as f32);
            };
            let d = decay * k as f64;
            if (-d * spacing).exp() < IDENTITY_COHERENCE {
                for c in 0..3 {
                    for j in 0..nodes {
                        put(j, c, phases.next() * a);
                    }
                }
                continue;
            }
            let e = embed([ny, nz], spacing, d, planner, &mut tori);
            worst_clipped = worst_clipped.max(e.clipped);
            let t = tori
                .iter_mut()
                .find(|t| t.my == e.my && t.mz == e.mz)
                .expect("embed made this torus");
            for c in 0..3 {
                for (z, root) in t.a.iter_mut().zip(&e.root) {
                    *z = phases.next() * *root;
                }
                t.transform();
                for iz in 0..nz {
                    for iy in 0..ny {
                        put(iz * ny + iy, c, t.b[iy * t.mz + iz] * a);
                    }
                }
            }
        }
        // Row by row: each row is read in order, and the few cache lines of every series'
        // stretch it writes stay cached from one row to the next.
        for row in 0..count {
            let at = 2 * (first - 1 + row);
            for ((s, e), x) in energy
                .iter_mut()
                .enumerate()
                .zip(&block[row * series..(row + 1) * series])
            {
                grid.data[s * n + at] = x.re;
                grid.data[s * n + at + 1] = x.im;
                *e += (x.re as f64).powi(2) + (x.im as f64).powi(2);
            }
        }
    }
    to_series(grid, &energy, variance);
    Ok(worst_clipped)
}

/// The circulant embedding of coherence decay `d` [1/m] on a grid of `nodes` (across, in
/// depth) `spacing` apart: the smallest torus (among padding by 0, ½, 1, 2 and 4 reaches 1/d
/// each side) whose negative eigenvalues stay within [`EMBEDDING_TOLERANCE`], else the largest.
fn embed(
    [ny, nz]: [usize; 2],
    spacing: f64,
    d: f64,
    planner: &mut FftPlannerScalar<f64>,
    tori: &mut Vec<Torus>,
) -> Embedding {
    let reach = 1.0 / (d * spacing); // in spacings
    let mut best = None;
    for pad in [0.0, 0.5, 1.0, 2.0, 4.0] {
        let p = (pad * reach).ceil() as usize;
        let my = smooth_size(2 * (ny - 1) + 2 * p);
        let mz = smooth_size(2 * (nz - 1) + 2 * p);
        if !tori.iter().any(|t| t.my == my && t.mz == mz) {
            tori.push(Torus::new(planner, my, mz));
        }
        let t = tori
            .iter_mut()
            .find(|t| t.my == my && t.mz == mz)
            .expect("just made");
        let ds = d * spacing;
        for (z, r) in t.a.iter_mut().zip(&t.distance) {
            *z = Complex::new((-ds * r).exp(), 0.0);
        }
        t.transform();
        let m = (my * mz) as f64;
        let negative: f64 = t.b.iter().map(|l| (-l.re).max(0.0)).sum::<f64>() / m;
        let mut root = vec![0.0; my * mz];
        for ky in 0..my {
            for kz in 0..mz {
                root[kz * my + ky] = (t.b[ky * mz + kz].re.max(0.0) / m).sqrt();
            }
        }
        best = Some(Embedding {
            my,
            mz,
            root,
            clipped: negative,
        });
        if negative <= EMBEDDING_TOLERANCE {
            break;
        }
    }
    best.expect("at least one padding tried")
}

/// Replaces each node's coefficients by its three series, interleaved (see [`Grid`]), each
/// scaled to `variance` over the record. Two real series per complex inverse FFT: x_a + i x_b
/// from A + iB on the lines and conj(A) + i conj(B) on their mirrors (lines 0 and N/2 zero):
/// nodes are taken two at a time, (u, v) of each and the w of both.
fn to_series(grid: &mut Grid, energy: &[f64], variance: f64) {
    let n = grid.samples;
    let nodes = grid.nodes();
    let lines = n / 2; // lines 1 … lines − 1 can be present
    let fft = rustfft::FftPlanner::<f32>::new().plan_fft_inverse(n);
    let mut scratch = vec![Complex::<f32>::new(0.0, 0.0); fft.get_inplace_scratch_len()];
    let zero = Complex::<f32>::new(0.0, 0.0);
    let mut bufs = [vec![zero; n], vec![zero; n], vec![zero; n]];
    let sigma = variance.max(0.0).sqrt();
    let scale = |e: f64| {
        if e > 0.0 {
            (sigma / (2.0 * e).sqrt()) as f32
        } else {
            0.0
        }
    };
    let data = &mut grid.data;
    for j in (0..nodes).step_by(2) {
        let second = j + 1 < nodes;
        // (series a, series b) of each buffer, as 3·node + component; None: no series.
        let pairs = [
            (3 * j, Some(3 * j + 1)),
            (3 * j + 2, second.then_some(3 * j + 5)),
            (3 * j + 3, Some(3 * j + 4)),
        ];
        let used = if second { 3 } else { 2 };
        for (buf, &(a, b)) in bufs.iter_mut().zip(&pairs).take(used) {
            let xa = &data[a * n..][..2 * (lines - 1)];
            let xb = b.map(|b| &data[b * n..][..2 * (lines - 1)]);
            for k in 1..lines {
                let (ar, ai) = (xa[2 * k - 2], xa[2 * k - 1]);
                let (br, bi) = xb.map_or((0.0, 0.0), |x| (x[2 * k - 2], x[2 * k - 1]));
                buf[k] = Complex::new(ar - bi, ai + br);
                buf[n - k] = Complex::new(ar + bi, br - ai);
            }
            buf[0] = zero;
            buf[lines] = zero;
            // An odd N leaves two bins between the lines and their mirrors.
            buf[n - lines] = zero;
            fft.process_with_scratch(buf, &mut scratch);
        }
        for (buf, &(a, b)) in bufs.iter().zip(&pairs).take(used) {
            let (node, c) = (a / 3, a % 3);
            let ga = scale(energy[a]);
            let out = &mut data[node * 3 * n..][..3 * n];
            for (d, z) in out.chunks_exact_mut(3).zip(buf.iter()) {
                d[c] = z.re * ga;
            }
            if let Some(b) = b {
                let (node, c) = (b / 3, b % 3);
                let gb = scale(energy[b]);
                let out = &mut data[node * 3 * n..][..3 * n];
                for (d, z) in out.chunks_exact_mut(3).zip(buf.iter()) {
                    d[c] = z.im * gb;
                }
            }
        }
    }
}

/// The random phasors e^(iφ): six phases from each `next_u64` of the stream, ten bits each from
/// the lowest up (the top four bits unused), φ = 2π·j/1024 from a table. A phase uniform on
/// 1024 points has E[e^(iφ)] = 0 and independent phases E[e^(iφ)e^(−iφ')] = 0 exactly, which is
/// all the synthesis asks of them; against 53-bit phases through a sine and a cosine this takes
/// a fifth of the stream and no arithmetic.
pub(super) struct Phases<'a> {
    rng: &'a mut ChaCha8Rng,
    table: Vec<Complex<f64>>,
    word: u64,
    left: u32,
}

pub(super) const PHASE_BITS: u32 = 10;
const PHASES_PER_WORD: u32 = 64 / PHASE_BITS;

impl<'a> Phases<'a> {
    pub fn new(rng: &'a mut ChaCha8Rng) -> Self {
        let n = 1usize << PHASE_BITS;
        Phases {
            rng,
            table: (0..n)
                .map(|j| Complex::from_polar(1.0, TAU * j as f64 / n as f64))
                .collect(),
            word: 0,
            left: 0,
        }
    }

    #[inline]
    pub fn next(&mut self) -> Complex<f64> {
        if self.left == 0 {
            self.word = self.rng.next_u64();
            self.left = PHASES_PER_WORD;
        }
        let j = (self.word & ((1 << PHASE_BITS) - 1)) as usize;
        self.word >>= PHASE_BITS;
        self.left -= 1;
        self.table[j]
    }
}
