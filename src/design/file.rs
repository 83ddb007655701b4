//! Reading a design file (format: the head of `designs/seed.toml`): TOML, every key required
//! and no other allowed, dimensioned values as `"<number> <unit>"`, tables in CSV files named
//! relative to the design file. Every error names the file and the key and says why; nothing
//! is defaulted.

use super::quantity;
use super::{Body, CableDesign, Design, Generator, Nacelle, RotorDesign, Tank, Water, WingDesign};
use crate::physics::polar::Polar;
use crate::physics::rotor::blade::BladeTable;
use nalgebra::Vector3;
use std::path::Path;
use std::sync::Arc;

/// The built-in design's file and its tables, compiled in.
const SEED_FILE: &str = include_str!("../../designs/seed.toml");
const SEED_TABLES: [(&str, &str); 3] = [
    (
        "../data/wing_polar.csv",
        include_str!("../../data/wing_polar.csv"),
    ),
    (
        "../data/fau_20m_rotor_blade.csv",
        include_str!("../../data/fau_20m_rotor_blade.csv"),
    ),
    (
        "../data/fau_20m_rotor_polars.csv",
        include_str!("../../data/fau_20m_rotor_polars.csv"),
    ),
];
/// The one format this build reads.
const FORMAT: i64 = 1;

/// The built-in design.
pub(super) fn seed() -> Result<Design, String> {
    read(SEED_FILE, "designs/seed.toml (built in)", &|name| {
        SEED_TABLES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, text)| text.to_string())
            .ok_or_else(|| format!("{name:?} is not among the built-in tables"))
    })
}

/// The design in the file at `path`, its tables read relative to it.
pub fn load(path: &Path) -> Result<Design, String> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| format!("design file {origin}: {e}"))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    read(&text, &origin, &|name| {
        let table = dir.join(name);
        std::fs::read_to_string(&table).map_err(|e| format!("{}: {e}", table.display()))
    })
}

/// Which finite numbers a key accepts.
#[derive(Clone, Copy)]
enum Bound {
    Any,
    Positive,
    NonNegative,
    /// In (0, 1].
    Fraction,
}

impl Bound {
    fn check(self, x: f64) -> Result<f64, String> {
        // TOML writes inf and nan as bare numbers: neither is a constant of a turbine.
        let (ok, what) = match self {
            _ if !x.is_finite() => (false, "finite"),
            Bound::Any => (true, "finite"),
            Bound::Positive => (x > 0.0, "positive"),
            Bound::NonNegative => (x >= 0.0, "zero or more"),
            Bound::Fraction => (x > 0.0 && x <= 1.0, "in (0, 1]"),
        };
        ok.then_some(x)
            .ok_or_else(|| format!("{x} is not physical: it must be {what}"))
    }
}

/// One table of the file as it is read: each key taken once, and what is left at the end is
/// unknown.
struct Section {
    path: String,
    table: toml::Table,
}

impl Section {
    fn key(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    fn take(&mut self, key: &str) -> Result<(String, toml::Value), String> {
        let name = self.key(key);
        match self.table.remove(key) {
            Some(v) => Ok((name, v)),
            None => Err(format!("{name}: missing")),
        }
    }

    fn section(&mut self, key: &str) -> Result<Section, String> {
        match self.take(key)? {
            (path, toml::Value::Table(table)) => Ok(Section { path, table }),
            (name, v) => Err(format!(
                "{name}: expected a table [{name}], got {}",
                v.type_str()
            )),
        }
    }

    fn text(&mut self, key: &str) -> Result<String, String> {
        match self.take(key)? {
            (_, toml::Value::String(s)) => Ok(s),
            (name, v) => Err(format!("{name}: expected a string, got {}", v.type_str())),
        }
    }

    fn integer(&mut self, key: &str) -> Result<i64, String> {
        match self.take(key)? {
            (_, toml::Value::Integer(i)) => Ok(i),
            (name, v) => Err(format!("{name}: expected an integer, got {}", v.type_str())),
        }
    }

    /// A dimensionless number (an integer is taken as the same real).
    fn number(&mut self, key: &str, bound: Bound) -> Result<f64, String> {
        let (name, v) = self.take(key)?;
        let x = match v {
            toml::Value::Float(x) => x,
            toml::Value::Integer(i) => i as f64,
            toml::Value::String(s) => {
                return Err(format!(
                    "{name}: {s:?}: this quantity is dimensionless, give a bare number"
                ))
            }
            v => return Err(format!("{name}: expected a number, got {}", v.type_str())),
        };
        bound.check(x).map_err(|why| format!("{name}: {why}"))
    }

    fn quantity_of(name: &str, v: toml::Value, unit: &str) -> Result<f64, String> {
        match v {
            toml::Value::String(s) => {
                quantity::parse(&s, unit).map_err(|why| format!("{name}: {why}"))
            }
            toml::Value::Float(x) => Err(format!("{name}: {x} has no unit: write \"{x} {unit}\"")),
            toml::Value::Integer(x) => {
                Err(format!("{name}: {x} has no unit: write \"{x} {unit}\""))
            }
            v => Err(format!(
                "{name}: expected \"<number> {unit}\", got {}",
                v.type_str()
            )),
        }
    }

    /// A value in `unit`, given as `"<number> <unit>"`.
    fn quantity(&mut self, key: &str, unit: &str, bound: Bound) -> Result<f64, String> {
        let (name, v) = self.take(key)?;
        let x = Self::quantity_of(&name, v, unit)?;
        bound.check(x).map_err(|why| format!("{name}: {why}"))
    }

    /// A point or a vector of three values in `unit`, each bounded by `bound`.
    fn vector(&mut self, key: &str, unit: &str, bound: Bound) -> Result<Vector3<f64>, String> {
        let (name, v) = self.take(key)?;
        let toml::Value::Array(items) = v else {
            return Err(format!(
                "{name}: expected three values [\"x {unit}\", \"y {unit}\", \"z {unit}\"], got {}",
                v.type_str()
            ));
        };
        if items.len() != 3 {
            return Err(format!(
                "{name}: expected three values, got {}",
                items.len()
            ));
        }
        let mut out = Vector3::zeros();
        for (k, item) in items.into_iter().enumerate() {
            let element = format!("{name}[{k}]");
            let x = Self::quantity_of(&element, item, unit)?;
            out[k] = bound.check(x).map_err(|why| format!("{element}: {why}"))?;
        }
        Ok(out)
    }

    /// Every key read: anything left is a key this format does not have.
    fn finish(self) -> Result<(), String> {
        match self.table.keys().next() {
            None => Ok(()),
            Some(k) => Err(format!("{}: unknown key", self.key(k))),
        }
    }
}

/// The design in `text`, from `origin` (for the messages), its tables read by `table`.
fn read(
    text: &str,
    origin: &str,
    table: &dyn Fn(&str) -> Result<String, String>,
) -> Result<Design, String> {
    let top: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        format!("design file {origin}: {}", e.to_string().trim_end())
    })?;
    let design = parse(top, table).map_err(|why| format!("design file {origin}: {why}"))?;
    design
        .check()
        .map_err(|why| format!("design file {origin}: {why}"))?;
    Ok(design)
}

fn parse(
    top: toml::Table,
    table: &dyn Fn(&str) -> Result<String, String>,
) -> Result<Design, String> {
    use Bound::*;
    let mut f = Section {
        path: String::new(),
        table: top,
    };
    let format = f.integer("format")?;
    if format != FORMAT {
        return Err(format!(
            "format: {format} is not a format this build reads ({FORMAT})"
        ));
    }
    let name = f.text("name")?;
    let description = f.text("description")?;
    let table_file = |s: &mut Section, key: &str| -> Result<(String, String), String> {
        let file = s.text(key)?;
        let text = table(&file).map_err(|why| format!("{}: {why}", s.key(key)))?;
        Ok((s.key(key), text))
    };

    let mut s = f.section("water")?;
    let water = Water {
        density: s.quantity("density", "kg/m3", Positive)?,
    };
    s.finish()?;

    let mut s = f.section("body")?;
    let body = Body {
        mass: s.quantity("mass", "kg", Positive)?,
        centre_of_gravity: s.vector("centre_of_gravity", "m", Any)?,
        inertia: s.vector("inertia", "kg.m2", Positive)?,
        cable_attachment: s.vector("cable_attachment", "m", Any)?,
    };
    s.finish()?;

    let mut s = f.section("tank")?;
    let tank = Tank {
        length: s.quantity("length", "m", Positive)?,
        diameter: s.quantity("diameter", "m", Positive)?,
        volume: s.quantity("volume", "m3", Positive)?,
        chamber_offset: s.quantity("chamber_offset", "m", NonNegative)?,
        trim_volume: s.quantity("trim_volume", "m3", NonNegative)?,
        axial_drag: s.number("axial_drag", NonNegative)?,
        cross_drag: s.number("cross_drag", NonNegative)?,
    };
    s.finish()?;

    let mut s = f.section("nacelle")?;
    let nacelle = Nacelle {
        length: s.quantity("length", "m", Positive)?,
        outer_diameter: s.quantity("outer_diameter", "m", Positive)?,
        inner_diameter: s.quantity("inner_diameter", "m", NonNegative)?,
        axial_drag: s.number("axial_drag", NonNegative)?,
        cross_drag: s.number("cross_drag", NonNegative)?,
    };
    s.finish()?;

    let mut s = f.section("wing")?;
    let span = s.quantity("span", "m", Positive)?;
    let chord = s.quantity("chord", "m", Positive)?;
    let thickness = s.quantity("thickness", "m", Positive)?;
    // A negative incidence or axis depth is physical: a wing set nose down, rotors above the axis.
    let incidence = s.quantity("incidence", "rad", Any)?;
    let (key, text) = table_file(&mut s, "polar")?;
    let polar = Polar::from_csv(&text).map_err(|why| format!("{key}: {why}"))?;
    let wing = WingDesign {
        span,
        chord,
        thickness,
        incidence,
        polar: Arc::new(polar),
        polar_aspect_ratio: s.number("polar_aspect_ratio", Positive)?,
        span_efficiency: s.number("span_efficiency", Fraction)?,
        end_plate_factor: s.number("end_plate_factor", Positive)?,
    };
    s.finish()?;

    let mut s = f.section("rotor")?;
    let blades = s.integer("blades")?;
    if !(1..=super::MAX_BLADES as i64).contains(&blades) {
        return Err(format!(
            "rotor.blades: {blades} is not 1 to {}",
            super::MAX_BLADES
        ));
    }
    let hub_radius = s.quantity("hub_radius", "m", Positive)?;
    let tip_radius = s.quantity("tip_radius", "m", Positive)?;
    let inertia = s.quantity("inertia", "kg.m2", Positive)?;
    let overhang = s.quantity("overhang", "m", NonNegative)?;
    let axis_depth = s.quantity("axis_depth", "m", Any)?;
    let (blade_key, blade_text) = table_file(&mut s, "blade")?;
    let (polars_key, polars_text) = table_file(&mut s, "polars")?;
    let table = BladeTable::from_csv(&blade_text, &polars_text).map_err(|why| {
        if why.starts_with("polar") {
            format!("{polars_key}: {why}")
        } else {
            format!("{blade_key}: {why}")
        }
    })?;
    let rotor = RotorDesign {
        blades: blades as usize,
        hub_radius,
        tip_radius,
        inertia,
        overhang,
        axis_depth,
        table: Arc::new(table),
    };
    s.finish()?;

    let mut s = f.section("generator")?;
    let generator = Generator {
        gain: s.quantity("gain", "N.m.s2", NonNegative)?,
        efficiency: s.number("efficiency", Fraction)?,
        lag_rate: s.quantity("lag_rate", "1/s", Positive)?,
    };
    s.finish()?;

    let mut s = f.section("cable")?;
    let cable = CableDesign {
        diameter: s.quantity("diameter", "m", Positive)?,
        mass_per_length: s.quantity("mass_per_length", "kg/m", Positive)?,
        axial_stiffness: s.quantity("axial_stiffness", "N", Positive)?,
        normal_drag: s.number("normal_drag", NonNegative)?,
        tangential_drag: s.number("tangential_drag", NonNegative)?,
        normal_added_mass: s.number("normal_added_mass", NonNegative)?,
        tangential_added_mass: s.number("tangential_added_mass", NonNegative)?,
        damping_ratio: s.number("damping_ratio", NonNegative)?,
        seabed_stiffness: s.quantity("seabed_stiffness", "Pa/m", NonNegative)?,
        seabed_damping: s.quantity("seabed_damping", "Pa.s/m", NonNegative)?,
    };
    s.finish()?;
    f.finish()?;
    Ok(Design {
        name,
        description,
        water,
        body,
        tank,
        nacelle,
        wing,
        rotor,
        generator,
        cable,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The seed design's text changed by `edit`, written to its own file (the tables named by
    /// absolute path), and read.
    fn variant(case: &str, edit: impl Fn(String) -> String) -> Result<Design, String> {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let text = SEED_FILE.replace("\"../data/", &format!("\"{}/data/", root.display()));
        let dir = std::env::temp_dir().join(format!("oct-design-{}-{case}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("variant.toml");
        std::fs::write(&path, edit(text)).unwrap();
        let result = load(&path);
        std::fs::remove_dir_all(&dir).unwrap();
        result
    }

    fn refused(case: &str, edit: impl Fn(String) -> String) -> String {
        let why = variant(case, edit).unwrap_err();
        assert!(why.starts_with("design file /"), "{why}");
        assert!(why.contains("variant.toml"), "{why}");
        why
    }

    #[test]
    fn the_seed_file_is_the_built_in_design() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let from_disk = load(&root.join("designs/seed.toml")).unwrap();
        assert_eq!(from_disk, Design::seed());
        assert_eq!(variant("same", |t| t).unwrap(), from_disk);
    }

    #[test]
    fn every_kind_of_error_names_the_key_and_the_reason() {
        let swap = |from: &'static str, to: &'static str| {
            move |t: String| {
                assert!(t.contains(from), "{from}");
                t.replacen(from, to, 1)
            }
        };
        type Edit = Box<dyn Fn(String) -> String>;
        let cases: [(&str, Edit, &str); 11] = [
            (
                "unknown",
                Box::new(swap("span = \"15 m\"", "span = \"15 m\"\nspna = \"15 m\"")),
                "wing.spna: unknown key",
            ),
            (
                "missing",
                Box::new(swap("chord = \"5 m\"\n", "")),
                "wing.chord: missing",
            ),
            (
                "unit",
                Box::new(swap("span = \"15 m\"", "span = \"15 ft\"")),
                "wing.span: unit \"ft\" is not \"m\"",
            ),
            (
                "bare",
                Box::new(swap("span = \"15 m\"", "span = 15.0")),
                "wing.span: 15 has no unit",
            ),
            (
                "dimensionless",
                Box::new(swap("efficiency = 0.98", "efficiency = \"0.98 W\"")),
                "generator.efficiency: \"0.98 W\": this quantity is dimensionless",
            ),
            (
                "shape",
                Box::new(swap(
                    "[\"2.72 m\", \"0 m\", \"2 m\"]",
                    "[\"2.72 m\", \"2 m\"]",
                )),
                "body.cable_attachment: expected three values, got 2",
            ),
            (
                "negative",
                Box::new(swap("mass = \"218680 kg\"", "mass = \"-218680 kg\"")),
                "body.mass: -218680 is not physical: it must be positive",
            ),
            (
                "infinite",
                Box::new(swap("end_plate_factor = 1.0", "end_plate_factor = inf")),
                "wing.end_plate_factor: inf is not physical: it must be finite",
            ),
            (
                "fraction",
                Box::new(swap("efficiency = 0.98", "efficiency = 1.2")),
                "generator.efficiency: 1.2 is not physical: it must be in (0, 1]",
            ),
            (
                "table",
                Box::new(|t: String| {
                    let i = t.find("polar = \"").unwrap();
                    let j = i + t[i..].find('\n').unwrap();
                    format!("{}polar = \"no_such_polar.csv\"{}", &t[..i], &t[j..])
                }),
                "wing.polar: ",
            ),
            (
                "parts",
                Box::new(swap("thickness = \"0.6 m\"", "thickness = \"6 m\"")),
                "wing.thickness 6 m must be less than wing.chord 5 m",
            ),
        ];
        for (case, edit, expected) in cases {
            let why = refused(case, edit);
            assert!(why.contains(expected), "{case}: {why}");
        }
        let why = refused("syntax", |t| t.replacen("[wing]", "[wing", 1));
        assert!(why.contains("TOML parse error"), "{why}");
        let why = refused("format", |t| t.replacen("format = 1", "format = 2", 1));
        assert!(
            why.contains("format: 2 is not a format this build reads (1)"),
            "{why}"
        );
        let why = refused("wrong table", |t| {
            t.replacen("wing_polar.csv", "fau_20m_rotor_blade.csv", 1)
        });
        assert!(
            why.contains("wing.polar: polar line 2: expected the header"),
            "{why}"
        );
        let missing = load(Path::new("/no/such/design.toml")).unwrap_err();
        assert!(
            missing.starts_with("design file /no/such/design.toml: "),
            "{missing}"
        );
    }
}
