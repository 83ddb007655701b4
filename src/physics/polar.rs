//! Lift, drag and moment coefficients against angle of attack, from a table over the full circle.
//!
//! The seed design's wing table, `data/wing_polar.csv` (made by `python/tools/make_wing_polar.py`:
//! NeuralFoil NACA 4412 section at Re 7.6e6, lifting-line correction for aspect ratio 6,
//! Viterna-Corrigan beyond stall), is compiled into the binary with the built-in design
//! (`crate::design`), so the FMU needs no data file at run time.
//!
//! Table format: lines starting with `#` are comments; the first other line is the header
//! `alpha_deg,cl,cd,cm`; then one row per angle, strictly increasing from -180 to +180 deg,
//! with equal values at both ends (the table is periodic).

use crate::physics::numeric::floor;

const HEADER: &str = "alpha_deg,cl,cd,cm";
/// Tolerance on the end angles and on the uniform-spacing test [deg].
const ANGLE_TOLERANCE_DEG: f64 = 1e-9;
/// Largest accepted difference between the coefficients at -180 and +180 deg.
const PERIODIC_TOLERANCE: f64 = 1e-12;

#[derive(Clone, Debug, PartialEq)]
pub struct Polar {
    /// Angles of attack [rad], strictly increasing from -pi to pi.
    alpha: Vec<f64>,
    cl: Vec<f64>,
    cd: Vec<f64>,
    cm: Vec<f64>,
    /// `Some(1/step)` [1/rad] when the angles are evenly spaced: a lookup is then a direct index.
    inverse_step: Option<f64>,
}

impl Polar {
    /// Parses a table in the format above. Errors name the offending line (1-based).
    pub fn from_csv(text: &str) -> Result<Self, String> {
        let mut alpha_deg = Vec::new();
        let mut cl = Vec::new();
        let mut cd = Vec::new();
        let mut cm = Vec::new();
        let mut header_seen = false;

        for (index, raw) in text.lines().enumerate() {
            let line_no = index + 1;
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            if !header_seen {
                let header: String = line.chars().filter(|c| !c.is_whitespace()).collect();
                if header != HEADER {
                    return Err(format!(
                        "polar line {line_no}: expected the header `{HEADER}`, found `{line}`"
                    ));
                }
                header_seen = true;
                continue;
            }
            let mut values = [0.0; 4];
            let mut fields = line.split(',');
            for (k, value) in values.iter_mut().enumerate() {
                let field = fields.next().ok_or_else(|| {
                    format!(
                        "polar line {line_no}: expected 4 comma-separated values, found {}",
                        k
                    )
                })?;
                let parsed: f64 = field.trim().parse().map_err(|_| {
                    format!("polar line {line_no}: `{}` is not a number", field.trim())
                })?;
                if !parsed.is_finite() {
                    return Err(format!(
                        "polar line {line_no}: non-finite value `{}`",
                        field.trim()
                    ));
                }
                *value = parsed;
            }
            if fields.next().is_some() {
                return Err(format!("polar line {line_no}: more than 4 values"));
            }
            // Checked here too, so that the error can name the file's line.
            if let Some(&previous) = alpha_deg.last() {
                if values[0] <= previous {
                    return Err(format!(
                        "polar line {line_no}: angle {} deg does not increase (previous {} deg)",
                        values[0], previous
                    ));
                }
            }
            alpha_deg.push(values[0]);
            cl.push(values[1]);
            cd.push(values[2]);
            cm.push(values[3]);
        }

        if !header_seen {
            return Err(format!("polar: no header `{HEADER}` found"));
        }
        Self::from_table(alpha_deg, cl, cd, cm)
    }

    /// A polar from its columns, angles in degrees: they must increase and cover −180…180°
    /// exactly, and the coefficients at ±180° must agree.
    pub fn from_table(
        alpha_deg: Vec<f64>,
        cl: Vec<f64>,
        cd: Vec<f64>,
        cm: Vec<f64>,
    ) -> Result<Self, String> {
        if [cl.len(), cd.len(), cm.len()]
            .iter()
            .any(|&l| l != alpha_deg.len())
        {
            return Err("polar: columns of different lengths".into());
        }
        if let Some(k) = alpha_deg.windows(2).position(|w| w[1] <= w[0]) {
            return Err(format!(
                "polar: angle {} deg in row {} does not increase (previous {} deg)",
                alpha_deg[k + 1],
                k + 2,
                alpha_deg[k]
            ));
        }
        if let Some(v) = alpha_deg
            .iter()
            .chain(&cl)
            .chain(&cd)
            .chain(&cm)
            .find(|v| !v.is_finite())
        {
            return Err(format!("polar: non-finite value {v}"));
        }
        let n = alpha_deg.len();
        if n < 2 {
            return Err(format!("polar: {n} rows; at least 2 are needed"));
        }
        let (first, last) = (alpha_deg[0], alpha_deg[n - 1]);
        if (first + 180.0).abs() > ANGLE_TOLERANCE_DEG || (last - 180.0).abs() > ANGLE_TOLERANCE_DEG
        {
            return Err(format!(
                "polar: angles must cover -180 ... 180 deg exactly, found {first} ... {last} deg"
            ));
        }
        for (name, column) in [("cl", &cl), ("cd", &cd), ("cm", &cm)] {
            if (column[0] - column[n - 1]).abs() > PERIODIC_TOLERANCE {
                return Err(format!(
                    "polar: {name} at -180 deg ({}) differs from {name} at 180 deg ({})",
                    column[0],
                    column[n - 1]
                ));
            }
        }

        let step_deg = (last - first) / (n - 1) as f64;
        let uniform = alpha_deg
            .iter()
            .enumerate()
            .all(|(i, &a)| (a - (first + i as f64 * step_deg)).abs() <= ANGLE_TOLERANCE_DEG);
        let inverse_step = uniform.then(|| 1.0 / step_deg.to_radians());
        // Exact -pi and pi at the ends so that the wrapped angle always falls inside the table.
        let mut alpha: Vec<f64> = alpha_deg.iter().map(|a| a.to_radians()).collect();
        alpha[0] = -std::f64::consts::PI;
        alpha[n - 1] = std::f64::consts::PI;

        Ok(Self {
            alpha,
            cl,
            cd,
            cm,
            inverse_step,
        })
    }

    /// This finite wing's polar, made by lifting-line theory for aspect ratio `from`, carried
    /// to aspect ratio `to` with the same span efficiency `e`: each row's angle moves by the
    /// change of induced angle CL·Δ and its drag by the change of induced drag CL²·Δ, with
    /// Δ = 1/(π e to) − 1/(π e from), and the result is resampled onto this table's angles.
    /// Applied over the whole circle: beyond stall it keeps the table's own (Viterna) form and
    /// moves it by the same induced terms, which is the lifting line's reach, not beyond. The
    /// same aspect ratio gives this polar unchanged.
    pub fn with_aspect_ratio(&self, from: f64, to: f64, e: f64) -> Result<Self, String> {
        use std::f64::consts::{PI, TAU};
        if from == to {
            return Ok(self.clone());
        }
        let delta = 1.0 / (PI * e * to) - 1.0 / (PI * e * from);
        let n = self.alpha.len();
        // One period of the moved rows (without the repeated +180° row), then a row either side
        // from the neighbouring periods, so that every angle of this table falls inside.
        let moved: Vec<f64> = (0..n - 1)
            .map(|i| self.alpha[i] + self.cl[i] * delta)
            .collect();
        if let Some(k) = moved.windows(2).position(|w| w[1] <= w[0]) {
            return Err(format!(
                "the wing polar cannot be carried from aspect ratio {from} to {to}: its angles \
                 cross near {:.1} deg (the lift falls too steeply there for the lifting line)",
                self.alpha[k + 1].to_degrees()
            ));
        }
        let row = |i: usize| -> (f64, f64, f64, f64) {
            let k = i % (n - 1);
            let period = (i / (n - 1)) as f64;
            let (cl, cd, cm) = (self.cl[k], self.cd[k], self.cm[k]);
            (moved[k] + TAU * period, cl, cd + cl * cl * delta, cm)
        };
        // Rows n−1 … 3(n−1) of the periodic sequence, shifted back one period.
        let rows: Vec<(f64, f64, f64, f64)> = (0..3 * (n - 1))
            .map(|i| {
                let (a, cl, cd, cm) = row(i);
                (a - TAU, cl, cd, cm)
            })
            .collect();
        let mut cl = Vec::with_capacity(n);
        let mut cd = Vec::with_capacity(n);
        let mut cm = Vec::with_capacity(n);
        for &a in &self.alpha {
            let j = rows.partition_point(|r| r.0 <= a).clamp(1, rows.len() - 1);
            let (lo, hi) = (rows[j - 1], rows[j]);
            let t = (a - lo.0) / (hi.0 - lo.0);
            cl.push(lo.1 + t * (hi.1 - lo.1));
            cd.push(lo.2 + t * (hi.2 - lo.2));
            cm.push(lo.3 + t * (hi.3 - lo.3));
        }
        // Both ends are the same angle of the circle: make them the same number.
        (cl[n - 1], cd[n - 1], cm[n - 1]) = (cl[0], cd[0], cm[0]);
        let alpha_deg = self.alpha.iter().map(|a| a.to_degrees()).collect();
        Self::from_table(alpha_deg, cl, cd, cm)
    }

    /// `(cl, cd, cm)` at angle of attack `alpha_rad` (any value; wrapped into [-pi, pi)),
    /// linearly interpolated. Does not allocate. A non-finite angle gives non-finite coefficients.
    #[inline]
    pub fn coefficients(&self, alpha_rad: f64) -> (f64, f64, f64) {
        let (i, t) = self.locate(alpha_rad);
        let lerp = |v: &[f64]| v[i] + t * (v[i + 1] - v[i]);
        (lerp(&self.cl), lerp(&self.cd), lerp(&self.cm))
    }

    /// `(cl, cd)` of [`Polar::coefficients`], for the blade elements, which have no use for cm.
    #[inline]
    pub fn lift_drag(&self, alpha_rad: f64) -> (f64, f64) {
        let (i, t) = self.locate(alpha_rad);
        let lerp = |v: &[f64]| v[i] + t * (v[i + 1] - v[i]);
        (lerp(&self.cl), lerp(&self.cd))
    }

    /// The row below `alpha_rad` (wrapped into [-pi, pi)) and the fraction towards the next.
    #[inline(always)]
    fn locate(&self, alpha_rad: f64) -> (usize, f64) {
        use std::f64::consts::{PI, TAU};
        // Inside (-pi, pi) the wrap is the identity: the floor below is of a number in (0, 1).
        let mut a = if alpha_rad.abs() < PI {
            alpha_rad
        } else {
            alpha_rad - TAU * floor((alpha_rad + PI) * (1.0 / TAU))
        };
        // Rounding can leave a hair outside [-pi, pi); the table spans it inclusive, so clamp.
        a = a.clamp(-PI, PI);
        let n = self.alpha.len();
        match self.inverse_step {
            // Rows in steps: the index and the fraction without a division. x ≥ 0, and the
            // cast saturates (NaN gives 0); the min keeps i + 1 inside the table.
            Some(inverse_step) => {
                let x = (a + PI) * inverse_step;
                let i = (x as i64).min(n as i64 - 2) as usize;
                (i, x - i as f64)
            }
            None => {
                let i = self
                    .alpha
                    .partition_point(|&x| x <= a)
                    .saturating_sub(1)
                    .min(n - 2);
                let (a0, a1) = (self.alpha[i], self.alpha[i + 1]);
                (i, (a - a0) / (a1 - a0))
            }
        }
    }

    /// Number of rows of the table.
    pub fn len(&self) -> usize {
        self.alpha.len()
    }

    /// Whether the table has no rows (never, for a parsed table).
    pub fn is_empty(&self) -> bool {
        self.alpha.is_empty()
    }

    /// Whether the angles are evenly spaced, so that a lookup indexes directly.
    pub fn is_uniform(&self) -> bool {
        self.inverse_step.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOLERANCE: f64 = 1e-12;
    const WING_POLAR_CSV: &str = include_str!("../../data/wing_polar.csv");

    fn wing() -> Polar {
        Polar::from_csv(WING_POLAR_CSV).unwrap()
    }

    /// dCL/dα over ±1° about `alpha_deg` [1/rad].
    fn slope(p: &Polar, alpha_deg: f64) -> f64 {
        let at = |d: f64| p.coefficients((alpha_deg + d).to_radians()).0;
        (at(1.0) - at(-1.0)) / 2f64.to_radians()
    }

    #[test]
    fn a_longer_wing_follows_the_lifting_line() {
        use std::f64::consts::PI;
        let p = wing();
        assert_eq!(p.with_aspect_ratio(6.0, 6.0, 0.9).unwrap(), p);
        for to in [4.0, 12.0, 18.0] {
            let q = p.with_aspect_ratio(6.0, to, 0.9).unwrap();
            assert!(q.is_uniform() && q.len() == p.len());
            // 1/a = 1/a0 + 1/(π e AR): the slopes' inverses differ by the change of 1/(π e AR).
            let delta = 1.0 / (PI * 0.9 * to) - 1.0 / (PI * 0.9 * 6.0);
            // The same lift in both: 2° of the table moves by its induced angle's change.
            let moved = 2.0 + (p.coefficients(2f64.to_radians()).0 * delta).to_degrees();
            let (a6, a) = (slope(&p, 2.0), slope(&q, moved));
            assert!(
                ((1.0 / a - 1.0 / a6) / delta - 1.0).abs() < 0.02,
                "AR {to}: slope {a} against {a6}"
            );
            // The induced drag at the same lift changes by CL²·Δ.
            let (cl, cd, _) = p.coefficients(4f64.to_radians());
            let shifted = 4f64.to_radians() + cl * delta;
            let (cl2, cd2, _) = q.coefficients(shifted);
            assert!((cl2 - cl).abs() < 2e-3 && (cd2 - cd - cl * cl * delta).abs() < 2e-4);
            // Still one period: both ends the same.
            let (a, b) = (q.coefficients(-PI), q.coefficients(PI - 1e-12));
            assert!((a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9);
        }
    }

    fn rows(text: &str) -> Vec<[f64; 4]> {
        text.lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#') && *l != HEADER)
            .map(|l| {
                let v: Vec<f64> = l.split(',').map(|f| f.trim().parse().unwrap()).collect();
                [v[0], v[1], v[2], v[3]]
            })
            .collect()
    }

    fn close(a: (f64, f64, f64), b: (f64, f64, f64)) -> bool {
        (a.0 - b.0).abs() < TOLERANCE
            && (a.1 - b.1).abs() < TOLERANCE
            && (a.2 - b.2).abs() < TOLERANCE
    }

    /// A small non-uniform periodic table.
    const UNEVEN: &str =
        "# comment\nalpha_deg,cl,cd,cm\n-180,0,0.1,0\n-90,-1,1.2,0.3\n0,0.5,0.01,-0.1\n\
                          10,1.5,0.02,-0.09\n90,0,1.2,-0.3\n180,0,0.1,0\n";

    #[test]
    fn wing_table_parses_uniform_and_exact_at_every_row() {
        let polar = wing();
        assert!(polar.is_uniform());
        let table = rows(WING_POLAR_CSV);
        assert_eq!(polar.len(), table.len());
        assert_eq!(table.len(), 721);
        for r in &table {
            let got = polar.coefficients(r[0].to_radians());
            assert!(close(got, (r[1], r[2], r[3])), "row {r:?}: got {got:?}");
        }
    }

    #[test]
    fn wing_table_interpolates_linearly_between_rows() {
        let polar = wing();
        let table = rows(WING_POLAR_CSV);
        for w in table.windows(2).step_by(37) {
            let (r0, r1) = (w[0], w[1]);
            let t = 0.3;
            let a = r0[0] + t * (r1[0] - r0[0]);
            let expected = (
                r0[1] + t * (r1[1] - r0[1]),
                r0[2] + t * (r1[2] - r0[2]),
                r0[3] + t * (r1[3] - r0[3]),
            );
            let got = polar.coefficients(a.to_radians());
            assert!(
                close(got, expected),
                "at {a} deg: got {got:?}, expected {expected:?}"
            );
        }
    }

    #[test]
    fn wing_table_is_sane_where_the_turbine_flies() {
        let polar = wing();
        let (cl, cd, cm) = polar.coefficients(4f64.to_radians());
        assert!((0.6..0.8).contains(&cl), "cl(4 deg) = {cl}");
        assert!((0.02..0.05).contains(&cd), "cd(4 deg) = {cd}");
        assert!((-0.12..-0.08).contains(&cm), "cm(4 deg) = {cm}");
        let (cl, cd, _) = polar.coefficients(90f64.to_radians());
        assert!(cl.abs() < 1e-9 && (cd - 1.218).abs() < 1e-6);
    }

    #[test]
    fn non_uniform_table_uses_binary_search() {
        let polar = Polar::from_csv(UNEVEN).unwrap();
        assert!(!polar.is_uniform());
        for r in rows(UNEVEN) {
            let got = polar.coefficients(r[0].to_radians());
            assert!(close(got, (r[1], r[2], r[3])), "row {r:?}: got {got:?}");
        }
        let got = polar.coefficients(5f64.to_radians());
        assert!(close(got, (1.0, 0.015, -0.095)), "{got:?}");
        let got = polar.coefficients(-45f64.to_radians());
        assert!(close(got, (-0.25, 0.605, 0.1)), "{got:?}");
    }

    #[test]
    fn wraps_around_at_plus_minus_180() {
        use std::f64::consts::PI;
        for polar in [wing(), Polar::from_csv(UNEVEN).unwrap()] {
            let at_pi = polar.coefficients(PI);
            assert!(close(at_pi, polar.coefficients(-PI)));
            assert!(close(at_pi, polar.coefficients(3.0 * PI)));
            for deg in [-179.7, -3.3, 0.0, 12.25, 91.0, 179.9] {
                let a = f64::to_radians(deg);
                let base = polar.coefficients(a);
                for turns in [-3.0, -1.0, 1.0, 2.0, 17.0] {
                    let got = polar.coefficients(a + turns * std::f64::consts::TAU);
                    assert!(
                        (got.0 - base.0).abs() < 1e-9
                            && (got.1 - base.1).abs() < 1e-9
                            && (got.2 - base.2).abs() < 1e-9,
                        "{deg} deg + {turns} turns: {got:?} vs {base:?}"
                    );
                }
            }
            // Across the seam: just below +180 deg and just above -180 deg meet at the common end value.
            let just_below = polar.coefficients(f64::to_radians(179.999_999));
            let just_above = polar.coefficients(f64::to_radians(-179.999_999));
            assert!((just_below.0 - just_above.0).abs() < 1e-6);
            assert!((just_below.1 - just_above.1).abs() < 1e-6);
            assert!((just_below.2 - just_above.2).abs() < 1e-6);
            // The blades' lift and drag are the same lookup's.
            for k in -400..400 {
                let a = k as f64 * 0.0251;
                let (cl, cd, _) = polar.coefficients(a);
                assert_eq!(polar.lift_drag(a), (cl, cd), "{a} rad");
            }
        }
    }

    #[test]
    fn non_finite_angle_gives_non_finite_coefficients() {
        let polar = wing();
        let (cl, cd, cm) = polar.coefficients(f64::NAN);
        assert!(cl.is_nan() && cd.is_nan() && cm.is_nan());
        let (cl, _, _) = polar.coefficients(f64::INFINITY);
        assert!(cl.is_nan());
    }

    fn error_of(text: &str) -> String {
        Polar::from_csv(text).expect_err("should be rejected")
    }

    #[test]
    fn malformed_tables_are_rejected() {
        const H: &str = "alpha_deg,cl,cd,cm\n";
        let cases: &[(&str, String)] = &[
            ("no header", "-180,0,0.1,0\n180,0,0.1,0\n".to_string()),
            ("empty", String::new()),
            ("one row", format!("{H}-180,0,0.1,0\n")),
            (
                "decreasing",
                format!("{H}-180,0,0.1,0\n10,1,0.1,0\n5,1,0.1,0\n180,0,0.1,0\n"),
            ),
            (
                "repeated",
                format!("{H}-180,0,0.1,0\n10,1,0.1,0\n10,1,0.1,0\n180,0,0.1,0\n"),
            ),
            ("short range", format!("{H}-170,0,0.1,0\n180,0,0.1,0\n")),
            ("past 180", format!("{H}-180,0,0.1,0\n181,0,0.1,0\n")),
            (
                "nan",
                format!("{H}-180,0,0.1,0\n0,NaN,0.1,0\n180,0,0.1,0\n"),
            ),
            (
                "inf",
                format!("{H}-180,0,0.1,0\n0,0.5,inf,0\n180,0,0.1,0\n"),
            ),
            (
                "text",
                format!("{H}-180,0,0.1,0\n0,abc,0.1,0\n180,0,0.1,0\n"),
            ),
            (
                "3 fields",
                format!("{H}-180,0,0.1,0\n0,0.5,0.1\n180,0,0.1,0\n"),
            ),
            (
                "5 fields",
                format!("{H}-180,0,0.1,0\n0,0.5,0.1,0,9\n180,0,0.1,0\n"),
            ),
            (
                "not periodic",
                format!("{H}-180,0,0.1,0\n0,0.5,0.1,0\n180,0,0.2,0\n"),
            ),
        ];
        for (what, text) in cases {
            let message = error_of(text);
            assert!(message.starts_with("polar"), "{what}: {message}");
        }
        assert!(error_of(&format!(
            "{H}-180,0,0.1,0\n10,1,0.1,0\n5,1,0.1,0\n180,0,0.1,0\n"
        ))
        .contains("line 4"));
        assert!(
            error_of(&format!("{H}-180,0,0.1,0\n0,NaN,0.1,0\n180,0,0.1,0\n"))
                .contains("non-finite")
        );
        assert!(error_of(&format!("{H}-170,0,0.1,0\n180,0,0.1,0\n")).contains("-180 ... 180"));
        assert!(error_of(&format!("{H}-180,0,0.1,0\n180,0,0.2,0\n")).contains("cd at -180"));
    }

    #[test]
    fn whitespace_and_comments_are_tolerated() {
        let text = "# a\n\n  alpha_deg, cl, cd, cm\n# b\n -180 , 0 , 0.1 , 0 \n0,0.5,0.01,-0.1\n180,0,0.1,0\n";
        let polar = Polar::from_csv(text).unwrap();
        assert!(polar.is_uniform());
        assert!(close(polar.coefficients(0.0), (0.5, 0.01, -0.1)));
        assert!(close(
            polar.coefficients(f64::to_radians(90.0)),
            (0.25, 0.055, -0.05)
        ));
    }
}
