//! Generates the FMU interface from `modelDescription/variables.toml`, the one source of the
//! variables, into OUT_DIR:
//! - `modelDescription.xml` ([`model_description`]) and the FMI 3.0 FMU's
//!   `modelDescription3.xml` ([`model_description3`]);
//! - `variables.rs`: the value references, the variable table and each variable's slot, for the
//!   FMI layer; `values.rs`: the mapping between the slots and the model's parameters and
//!   inputs; `interface.rs`: the model's `Parameters` and `Inputs` with their `Default` (the
//!   start values), their declared ranges and enumerations ([`rust_code`]);
//! - `index.html`, the FMU's manual: the text of `docs/fmu_manual.md` with the figure
//!   `documentation/frames.svg`, the frames of `docs/physics.md`, the variables grouped by part
//!   and the works of `docs/sources.md` ([`documentation`]); and `index3.html`, the FMI 3.0
//!   FMU's, which the section "The FMI 3.0 interface" of `docs/fmi3.md` leads. The other files of
//!   `documentation/` go into the FMU beside it (`cargo xtask fmu`).

mod documentation;
mod model_description;
mod model_description3;
#[path = "../src/design/quantity.rs"]
mod quantity;
mod rust_code;

use serde::Deserialize;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::PathBuf;

const TABLE: &str = "modelDescription/variables.toml";
/// The built-in design, whose values are the design parameters' start values.
const SEED_DESIGN: &str = "designs/seed.toml";
/// The document that states the frames and sign conventions once, and the one of the sources.
const PHYSICS_DOC: &str = "docs/physics.md";
const SOURCES_DOC: &str = "docs/sources.md";
/// The document of the FMI 3.0 FMU, whose section [`FMI3_SECTION`] leads that FMU's manual.
const FMI3_DOC: &str = "docs/fmi3.md";
const FMI3_SECTION: &str = "## The FMI 3.0 interface {#fmi3}";
/// The hand-written files the FMU's documentation/ holds beside the generated index.html.
const DOCUMENTATION_DIR: &str = "documentation";

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Table {
    model: ModelInfo,
    unit: Vec<Unit>,
    variable: Vec<Variable>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelInfo {
    model_name: String,
    model_identifier: String,
    description: String,
    author: String,
    version: String,
    stop_time: f64,
    step_size: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Unit {
    name: String,
    quantity: String,
    base: BTreeMap<String, i32>,
    #[serde(default)]
    display: Vec<DisplayUnit>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DisplayUnit {
    name: String,
    factor: f64,
    #[serde(default)]
    offset: f64,
}

#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct Variable {
    name: String,
    vr: u32,
    #[serde(rename = "type")]
    ty: String,
    causality: String,
    variability: String,
    initial: Option<String>,
    start: Option<toml::Value>,
    unit: Option<String>,
    display_unit: Option<String>,
    min: Option<toml::Value>,
    max: Option<toml::Value>,
    description: String,
    #[serde(default)]
    depends: Vec<String>,
    /// None: the initial value may depend on every known (the attribute is left out).
    initial_depends: Option<Vec<String>>,
    /// A row with `count = n` stands for n variables `name_0`…`name_{n-1}` with value
    /// references vr…vr+n−1; `{k}` in the description and the dependencies becomes the index
    /// and `{f}` the index over n − 1.
    count: Option<u32>,
    /// The Rust type of an Integer parameter or input in the model (`usize`, `u64` or `i32`,
    /// the default).
    rust: Option<String>,
    /// The values an Integer may take and their names: the model sees an enum.
    enumeration: Option<Vec<Item>>,
    /// A design parameter's key in the design file (`wing.span`): its start value is the
    /// built-in design's.
    design: Option<String>,
    /// A continuous Real output whose first time derivative fmi2GetRealOutputDerivatives gives
    /// (maxOutputDerivativeOrder 1); FMI 2.0 has no per-variable attribute for it, so the
    /// manual lists these outputs.
    #[serde(default)]
    derivative: bool,
    /// Set by [`expand`] for each variable of a row with a count: the row's name, its count
    /// and the variable's index; the model sees such an input or parameter as one array.
    #[serde(skip)]
    array: Option<(String, u32, u32)>,
    /// Set by [`expand`]: the row's description before `{k}` and `{f}` were filled in, which
    /// the FMI 3.0 model description gives the row's one array variable.
    #[serde(skip)]
    row_description: String,
}

#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct Item {
    name: String,
    value: i32,
    description: String,
}

/// Expands rows with a `count` into their variables.
fn expand(rows: Vec<Variable>) -> Vec<Variable> {
    let mut out = Vec::new();
    for row in rows {
        match row.count {
            None => out.push(row),
            Some(n) => {
                for k in 0..n {
                    let mut v = row.clone();
                    v.name = format!("{}_{k}", row.name);
                    v.vr = row.vr + k;
                    let f = if n > 1 {
                        k as f64 / (n - 1) as f64
                    } else {
                        0.0
                    };
                    v.description = row
                        .description
                        .replace("{k}", &k.to_string())
                        .replace("{f}", &format!("{}", (f * 1e6).round() / 1e6));
                    v.depends = row
                        .depends
                        .iter()
                        .map(|d| d.replace("{k}", &k.to_string()))
                        .collect();
                    v.count = None;
                    v.array = Some((row.name.clone(), n, k));
                    v.row_description = row.description.clone();
                    out.push(v);
                }
            }
        }
    }
    out
}

fn main() {
    println!("cargo:rerun-if-changed={TABLE}");
    println!("cargo:rerun-if-changed={SEED_DESIGN}");
    println!("cargo:rerun-if-changed={PHYSICS_DOC}");
    println!("cargo:rerun-if-changed={SOURCES_DOC}");
    println!("cargo:rerun-if-changed={FMI3_DOC}");
    println!("cargo:rerun-if-changed={}", documentation::MANUAL_DOC);
    println!("cargo:rerun-if-changed={DOCUMENTATION_DIR}");
    println!("cargo:rerun-if-changed=build");
    let text = std::fs::read_to_string(TABLE).expect("read variable table");
    let mut table: Table = toml::from_str(&text).expect("parse variable table");
    table.variable = expand(std::mem::take(&mut table.variable));
    let seed = std::fs::read_to_string(SEED_DESIGN).expect("read the built-in design");
    design_starts(&mut table, &seed);
    check(&table);
    let read = |path: &str| std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let physics = read(PHYSICS_DOC);
    let sources = read(SOURCES_DOC);
    let manual = read(documentation::MANUAL_DOC);
    let figure = read(documentation::FIGURE);
    let mut files: Vec<String> = std::fs::read_dir(DOCUMENTATION_DIR)
        .unwrap_or_else(|e| panic!("{DOCUMENTATION_DIR}: {e}"))
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert!(
        !files.iter().any(|f| f == "index.html"),
        "{DOCUMENTATION_DIR}/index.html would clash with the generated one"
    );
    // The design parameters' start values are the seed's: a change there changes the interface.
    let guid = guid_of(&(text.clone() + &seed));
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    let write = |name: &str, contents: String| std::fs::write(out.join(name), contents).unwrap();
    write(
        "modelDescription.xml",
        model_description::xml(&table, &guid),
    );
    write(
        "modelDescription3.xml",
        model_description3::xml(&table, &guid),
    );
    write("variables.rs", rust_code::variables(&table, &guid));
    write("values.rs", rust_code::values(&table));
    write("interface.rs", rust_code::interface(&table));
    let fmi3 = read(FMI3_DOC);
    let fmi3_section = documentation::section(&fmi3, FMI3_DOC, FMI3_SECTION);
    // The FMI 3.0 FMU's manual: the FMI 3.0 section first, then the manual both share.
    let first = manual.find("\n## ").expect("the manual has a section") + 1;
    let manual3 = format!(
        "{}{FMI3_SECTION}\n{}\n\n{}",
        &manual[..first],
        fmi3_section.trim(),
        &manual[first..]
    );
    for (name, manual) in [("index.html", &manual), ("index3.html", &manual3)] {
        let index = documentation::html(&documentation::Inputs {
            table: &table,
            guid: &guid,
            manual,
            frames: documentation::section(&physics, PHYSICS_DOC, "## Frames and signs"),
            sources: documentation::section(&sources, SOURCES_DOC, "## 1. Sources"),
            figure: &figure,
            files: &files,
            log_categories: &model_description::LOG_CATEGORIES,
        });
        write(name, index);
    }
}

/// The start value of every design parameter: its key's value in the built-in design, in the
/// variable's unit (a bare number for unit "1").
fn design_starts(t: &mut Table, seed: &str) {
    let seed: toml::Table = seed.parse().expect("parse the built-in design");
    for v in t.variable.iter_mut() {
        let Some(key) = &v.design else { continue };
        assert!(
            v.start.is_none() && v.ty == "Real" && v.causality == "parameter",
            "{}: a design parameter is a Real parameter whose start comes from {SEED_DESIGN}",
            v.name
        );
        let (section, name) = key.split_once('.').expect("design key is section.key");
        let value = seed
            .get(section)
            .and_then(|s| s.get(name))
            .unwrap_or_else(|| panic!("{}: {SEED_DESIGN} has no {key}", v.name));
        let unit = v.unit.as_deref().unwrap_or("1");
        let x = match value {
            toml::Value::String(q) => quantity::parse(q, unit),
            toml::Value::Float(x) if unit == "1" => Ok(*x),
            toml::Value::Integer(i) if unit == "1" => Ok(*i as f64),
            other => Err(format!("{other:?} does not fit unit {unit}")),
        }
        .unwrap_or_else(|why| panic!("{}: {SEED_DESIGN} {key}: {why}", v.name));
        v.start = Some(toml::Value::Float(x));
    }
}

/// Rejects a table that would produce an invalid model description or model interface.
fn check(t: &Table) {
    // The FMU's version and the crate's are one: a release bumps both (CHANGELOG.md).
    assert_eq!(
        t.model.version,
        env!("CARGO_PKG_VERSION"),
        "[model] version of {TABLE} differs from Cargo.toml's"
    );
    let mut vrs = std::collections::HashSet::new();
    let mut names = std::collections::HashSet::new();
    let mut quantities = std::collections::HashSet::new();
    for u in &t.unit {
        // Each unit makes a SimpleType named after its quantity; FMI 2.0 §2.2.3 wants the
        // type names unique.
        assert!(
            quantities.insert(u.quantity.clone()),
            "two units of quantity {}: their SimpleType names would clash",
            u.quantity
        );
    }
    for v in &t.variable {
        assert!(vrs.insert(v.vr), "duplicate value reference {}", v.vr);
        assert!(names.insert(v.name.clone()), "duplicate name {}", v.name);
        assert!(
            ["Real", "Integer", "Boolean", "String"].contains(&v.ty.as_str()),
            "{}: bad type",
            v.name
        );
        let settable = v.causality == "input" || v.causality == "parameter";
        let needs_start = settable || v.initial.as_deref() == Some("exact");
        assert_eq!(
            needs_start,
            v.start.is_some(),
            "{}: start must be given exactly for inputs, parameters and initial=exact",
            v.name
        );
        if settable && (v.ty == "Real" || v.ty == "Integer") {
            assert!(
                v.min.is_some() && v.max.is_some(),
                "{}: every Real and Integer input and parameter declares min and max, which the model checks",
                v.name
            );
        }
        assert!(
            !v.derivative
                || (v.ty == "Real" && v.causality == "output" && v.variability == "continuous"),
            "{}: derivative = true is for continuous Real outputs",
            v.name
        );
        if let Some(r) = &v.rust {
            assert!(
                v.ty == "Integer" && settable && ["usize", "u64", "i32"].contains(&r.as_str()),
                "{}: rust = {r} is for Integer inputs and parameters: usize, u64 or i32",
                v.name
            );
        }
        if let Some(items) = &v.enumeration {
            assert!(
                v.ty == "Integer" && settable,
                "{}: enumeration of a non-Integer",
                v.name
            );
            // The declared range is exactly the items', without a gap, so that a value the
            // FMI layer accepts is always one of them.
            let mut values: Vec<i32> = items.iter().map(|i| i.value).collect();
            values.sort_unstable();
            let contiguous = values.windows(2).all(|w| w[1] == w[0] + 1);
            let as_int = |x: &Option<toml::Value>| x.as_ref().and_then(toml::Value::as_integer);
            assert!(
                contiguous
                    && as_int(&v.min) == values.first().map(|&x| x as i64)
                    && as_int(&v.max) == values.last().map(|&x| x as i64),
                "{}: the enumeration's values must run from min to max without a gap",
                v.name
            );
        }
        if let Some(u) = &v.unit {
            assert!(
                t.unit.iter().any(|d| &d.name == u),
                "{}: unknown unit {u}",
                v.name
            );
        }
        for d in v.depends.iter().chain(v.initial_depends.iter().flatten()) {
            assert!(
                t.variable.iter().any(|w| &w.name == d),
                "{}: unknown dependency {d}",
                v.name
            );
        }
    }
}

/// An RFC 4122-shaped identifier from the SHA-256 of the table text.
fn guid_of(text: &str) -> String {
    let h = Sha256::digest(text.as_bytes());
    let hex: String = h.iter().take(16).map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// `s` escaped for XML and HTML text and attributes.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A start, min or max value as XML or HTML shows it.
fn num(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => format!("{f:?}"),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        toml::Value::String(s) => esc(s),
        other => panic!("unsupported value {other:?}"),
    }
}
