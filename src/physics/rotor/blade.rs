//! A rotor blade as the BEM solver sees it: the rotor's geometry, and the blade cut into
//! elements, each with its chord, pretwist and its own polar.
//!
//! Elements are the midpoints of equal-width annuli between hub and tip. An element's chord and
//! pretwist interpolate the blade's station table linearly in radius; its polar blends the two
//! neighbouring stations' tables linearly in radius. Each element's blended table is resampled
//! once, at construction, onto a uniform grid, so that its [`Polar`] lookup in the solver is a
//! direct index.

use crate::physics::polar::Polar;

/// A blade as its tables give it: stations from root to tip, each with its polar.
#[derive(Clone, Debug, PartialEq)]
pub struct BladeTable {
    pub stations: Vec<Station>,
    pub polars: Vec<Polar>,
}

impl BladeTable {
    /// The blade of a station table (`station,radius_m,chord_m,pretwist_deg,thickness_m`) and
    /// a polar table (`station,alpha_deg,cl,cd`, each station's rows over ±180°). Errors name
    /// the table ("blade table" or "polar table") and the line.
    pub fn from_csv(blade: &str, polars_csv: &str) -> Result<Self, String> {
        let stations = stations(blade)?;
        let polars = polars(polars_csv, stations.len())?;
        if stations.len() < 2 || stations.windows(2).any(|w| w[1].radius <= w[0].radius) {
            return Err("blade table: radii must increase over at least two stations".into());
        }
        Ok(BladeTable { stations, polars })
    }

    /// The blade cut into `count` elements between the hub and tip radii of `g`.
    pub fn elements(&self, g: &RotorGeometry, count: usize) -> Result<Vec<BladeElement>, String> {
        elements(&self.stations, &self.polars, g.hub, g.tip, count)
    }
}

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
        self.polar.lift_drag(alpha)
    }
}

const BLADE_HEADER: &str = "station,radius_m,chord_m,pretwist_deg,thickness_m";
const POLAR_HEADER: &str = "station,alpha_deg,cl,cd";

/// The data rows of a table (`#` lines are comments) with their 1-based line numbers, after
/// its header, which must be `header`: the columns are read by position.
fn data_lines<'a>(
    text: &'a str,
    header: &str,
    table: &str,
) -> Result<Vec<(usize, Vec<&'a str>)>, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    match lines.next() {
        Some((_, l)) if l.trim() == header => {}
        Some((n, l)) => {
            return Err(format!(
                "{table} line {}: expected the header `{header}`, found `{}`",
                n + 1,
                l.trim()
            ))
        }
        None => return Err(format!("{table}: no header `{header}` and no rows")),
    }
    Ok(lines
        .map(|(n, l)| (n + 1, l.split(',').map(str::trim).collect()))
        .collect())
}

/// A station number of a table: a whole number from 1.
fn station_number(field: &str, line: usize, table: &str) -> Result<usize, String> {
    field
        .parse::<usize>()
        .ok()
        .filter(|&k| k >= 1)
        .ok_or_else(|| {
            format!("{table} line {line}: station {field:?} is not a whole number from 1")
        })
}

fn number(field: &str, line: usize) -> Result<f64, String> {
    field
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("line {line}: {field:?} is not a finite number"))
}

fn stations(text: &str) -> Result<Vec<Station>, String> {
    let mut out = Vec::new();
    for (line, f) in data_lines(text, BLADE_HEADER, "blade table")? {
        if f.len() != 5 {
            return Err(format!("blade table line {line}: expected 5 fields"));
        }
        let k = station_number(f[0], line, "blade table")?;
        if k != out.len() + 1 {
            return Err(format!(
                "blade table line {line}: station {k} where station {} comes next",
                out.len() + 1
            ));
        }
        out.push(Station {
            radius: number(f[1], line)?,
            chord: number(f[2], line)?,
            twist: number(f[3], line)?.to_radians(),
        });
    }
    Ok(out)
}

/// The stations' polars (no moment column: a rotor's blade moments come from its forces).
fn polars(text: &str, count: usize) -> Result<Vec<Polar>, String> {
    let mut columns: Vec<[Vec<f64>; 3]> = (0..count)
        .map(|_| [Vec::new(), Vec::new(), Vec::new()])
        .collect();
    for (line, f) in data_lines(text, POLAR_HEADER, "polar table")? {
        if f.len() != 4 {
            return Err(format!("polar table line {line}: expected 4 fields"));
        }
        let station = station_number(f[0], line, "polar table")?;
        let c = columns
            .get_mut(station - 1)
            .ok_or_else(|| format!("polar table line {line}: no station {station}"))?;
        for k in 0..3 {
            c[k].push(number(f[k + 1], line)?);
        }
    }
    columns
        .into_iter()
        .enumerate()
        .map(|(i, [alpha, cl, cd])| {
            let zeros = vec![0.0; alpha.len()];
            Polar::from_table(alpha, cl, cd, zeros).map_err(|e| format!("station {}: {e}", i + 1))
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The FAU blade's tables (the seed design's).
    fn blade_table() -> BladeTable {
        BladeTable::from_csv(
            include_str!("../../../data/fau_20m_rotor_blade.csv"),
            include_str!("../../../data/fau_20m_rotor_polars.csv"),
        )
        .unwrap()
    }

    fn blade(count: usize) -> Result<Vec<BladeElement>, String> {
        let g = RotorGeometry {
            blades: 3,
            hub: 1.5,
            tip: 10.0,
        };
        blade_table().elements(&g, count)
    }

    #[test]
    fn shipped_blade_parses_and_interpolates_its_stations() {
        let elements = blade(15).unwrap();
        assert_eq!(elements.len(), 15);
        let total: f64 = elements.iter().map(|e| e.width).sum();
        assert!((total - 8.5).abs() < 1e-12);
        // Chord falls from root to tip (station 4: 1.645 m, station 25: 0.246 m).
        assert!(elements[0].chord > 1.4 && elements[14].chord < 0.3);
        // Station 13 sits at r = 5.75 m exactly: an element there takes its values.
        let one = blade(1).unwrap();
        assert!((one[0].radius - 5.75).abs() < 1e-12);
        assert!((one[0].chord - 0.58334494).abs() < 1e-9);
        assert!((one[0].twist - 4.7987218f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn element_polar_reproduces_its_station_at_table_points() {
        let one = blade(1).unwrap();
        let pol = &blade_table().polars;
        // Station 13 at 4°: the grid point reproduces the station's own interpolation.
        let (cl, cd) = one[0].coefficients(4f64.to_radians());
        let (cl13, cd13, _) = pol[12].coefficients(4f64.to_radians());
        assert!((cl - cl13).abs() < 1e-12 && (cd - cd13).abs() < 1e-12);
        // Wrapping: 360° further is the same angle.
        let (cl2, _) = one[0].coefficients(4f64.to_radians() + 2.0 * std::f64::consts::PI);
        assert!((cl2 - cl).abs() < 1e-12);
    }

    #[test]
    fn malformed_tables_are_refused() {
        let decreasing = stations(
            "station,radius_m,chord_m,pretwist_deg,thickness_m\n1,2,1,0,0.1\n2,1,1,0,0.1\n",
        )
        .unwrap();
        let pol = polars(
            "station,alpha_deg,cl,cd\n1,-180,0,1\n1,180,0,1\n2,-180,0,1\n2,180,0,1\n",
            2,
        )
        .unwrap();
        assert!(elements(&decreasing, &pol, 1.0, 2.0, 5).is_err());
        assert!(polars(
            "station,alpha_deg,cl,cd\n1,-180,0,1\n1,0,1,nan\n1,180,0,1\n",
            1
        )
        .is_err());
        assert!(polars("station,alpha_deg,cl,cd\n1,-90,0,1\n1,180,0,1\n", 1).is_err());
        // Columns are read by position: a table whose header says otherwise is refused.
        let swapped = "station,chord_m,radius_m,pretwist_deg,thickness_m\n1,1,2,0,0.1\n";
        let e = stations(swapped).unwrap_err();
        assert!(
            e.starts_with("blade table line 1: expected the header"),
            "{e}"
        );
        let e = polars("station,alpha_deg,cd,cl\n1,-180,1,0\n1,180,1,0\n", 1).unwrap_err();
        assert!(
            e.starts_with("polar table line 1: expected the header"),
            "{e}"
        );
        // Station numbers are whole and, in the blade table, in order.
        let e = polars("station,alpha_deg,cl,cd\n1.5,-180,0,1\n", 1).unwrap_err();
        assert!(e.contains("station \"1.5\" is not a whole number"), "{e}");
        let e = stations("station,radius_m,chord_m,pretwist_deg,thickness_m\n2,1,1,0,0.1\n")
            .unwrap_err();
        assert!(e.contains("station 2 where station 1 comes next"), "{e}");
    }
}
