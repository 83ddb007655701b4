//! The FAU 20 m rotor blade (docs/sources.md §4: the single-rotor FAU model's
//! `rotor_data_for_20m_fx83_varSp_varPi_P2F_GS.mat`, 25 stations of the FX 83-W family with
//! 3-D-corrected polars over ±180°), shipped in `data/` and compiled into the binary.

use super::blade::{self, BladeElement, RotorGeometry, Station};
use crate::physics::polar::Polar;

pub const BLADE_CSV: &str = include_str!("../../../data/fau_20m_rotor_blade.csv");
pub const POLARS_CSV: &str = include_str!("../../../data/fau_20m_rotor_polars.csv");

/// Hub and tip radius of the FAU rotor [m] (docs/sources.md §4).
pub const HUB_RADIUS: f64 = 1.5;
pub const TIP_RADIUS: f64 = 10.0;
/// The FAU rotor's geometry for the element equations: three blades (docs/sources.md §4).
pub const FAU_ROTOR: RotorGeometry = RotorGeometry {
    blades: 3,
    hub: HUB_RADIUS,
    tip: TIP_RADIUS,
};

fn data_lines(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'))
        .skip(1)
        .map(|(n, l)| (n + 1, l.split(',').map(str::trim).collect()))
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
    for (line, f) in data_lines(text) {
        if f.len() != 5 {
            return Err(format!("blade table line {line}: expected 5 fields"));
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
    for (line, f) in data_lines(text) {
        if f.len() != 4 {
            return Err(format!("polar table line {line}: expected 4 fields"));
        }
        let station = number(f[0], line)? as usize;
        let c = columns
            .get_mut(station.wrapping_sub(1))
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

/// The FAU blade cut into `count` elements.
pub fn blade(count: usize) -> Result<Vec<BladeElement>, String> {
    let st = stations(BLADE_CSV)?;
    let pol = polars(POLARS_CSV, st.len())?;
    blade::elements(&st, &pol, HUB_RADIUS, TIP_RADIUS, count)
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let st = stations(BLADE_CSV).unwrap();
        let pol = polars(POLARS_CSV, st.len()).unwrap();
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
        assert!(blade::elements(&decreasing, &pol, 1.0, 2.0, 5).is_err());
        assert!(polars(
            "station,alpha_deg,cl,cd\n1,-180,0,1\n1,0,1,nan\n1,180,0,1\n",
            1
        )
        .is_err());
        assert!(polars("station,alpha_deg,cl,cd\n1,-90,0,1\n1,180,0,1\n", 1).is_err());
    }
}
