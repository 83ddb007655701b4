//! Generates the FMU interface from `modelDescription/variables.toml`: modelDescription.xml,
//! the Rust variable table and the HTML documentation, all into OUT_DIR.

use serde::Deserialize;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

const TABLE: &str = "modelDescription/variables.toml";

#[derive(Deserialize)]
struct Table {
    model: ModelInfo,
    conventions: BTreeMap<String, String>,
    unit: Vec<Unit>,
    variable: Vec<Variable>,
}

#[derive(Deserialize)]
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
struct Unit {
    name: String,
    quantity: String,
    base: BTreeMap<String, i32>,
    #[serde(default)]
    display: Vec<DisplayUnit>,
}

#[derive(Deserialize)]
struct DisplayUnit {
    name: String,
    factor: f64,
    #[serde(default)]
    offset: f64,
}

#[derive(Deserialize, Clone)]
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
    /// references vr…vr+n−1; `{k}` in the description becomes the index and `{f}` the index
    /// over n − 1.
    count: Option<u32>,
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
                    v.count = None;
                    out.push(v);
                }
            }
        }
    }
    out
}

fn main() {
    println!("cargo:rerun-if-changed={TABLE}");
    println!("cargo:rerun-if-changed=build.rs");
    let text = std::fs::read_to_string(TABLE).expect("read variable table");
    let mut table: Table = toml::from_str(&text).expect("parse variable table");
    table.variable = expand(std::mem::take(&mut table.variable));
    check(&table);
    let guid = guid_of(&text);
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    std::fs::write(out.join("modelDescription.xml"), xml(&table, &guid)).unwrap();
    std::fs::write(out.join("variables.rs"), rust(&table, &guid)).unwrap();
    std::fs::write(out.join("index.html"), html(&table, &guid)).unwrap();
}

/// Rejects a table that would produce an invalid model description.
fn check(t: &Table) {
    let mut vrs = std::collections::HashSet::new();
    let mut names = std::collections::HashSet::new();
    for v in &t.variable {
        assert!(vrs.insert(v.vr), "duplicate value reference {}", v.vr);
        assert!(names.insert(v.name.clone()), "duplicate name {}", v.name);
        assert!(
            ["Real", "Integer", "Boolean", "String"].contains(&v.ty.as_str()),
            "{}: bad type",
            v.name
        );
        let needs_start = v.causality == "input"
            || v.causality == "parameter"
            || v.initial.as_deref() == Some("exact");
        assert_eq!(
            needs_start,
            v.start.is_some(),
            "{}: start must be given exactly for inputs, parameters and initial=exact",
            v.name
        );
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

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn num(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => format!("{f:?}"),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        toml::Value::String(s) => esc(s),
        other => panic!("unsupported value {other:?}"),
    }
}

fn quantity_of<'a>(t: &'a Table, unit: &str) -> &'a str {
    &t.unit.iter().find(|u| u.name == unit).unwrap().quantity
}

fn index_of(t: &Table, name: &str) -> usize {
    t.variable.iter().position(|v| v.name == name).unwrap() + 1
}

fn xml(t: &Table, guid: &str) -> String {
    let m = &t.model;
    let mut s = String::new();
    writeln!(s, r#"<?xml version="1.0" encoding="UTF-8"?>"#).unwrap();
    writeln!(
        s,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="{}" author="{}" version="{}" generationTool="dual_rotor_oct build.rs" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
        esc(&m.model_name),
        guid,
        esc(&m.description),
        esc(&m.author),
        esc(&m.version)
    )
    .unwrap();
    writeln!(
        s,
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
        esc(&m.model_identifier)
    )
    .unwrap();
    s.push_str("  <UnitDefinitions>\n");
    for u in &t.unit {
        let base: String = u
            .base
            .iter()
            .map(|(k, v)| format!(r#" {k}="{v}""#))
            .collect();
        writeln!(s, r#"    <Unit name="{}">"#, esc(&u.name)).unwrap();
        writeln!(s, "      <BaseUnit{base}/>").unwrap();
        for d in &u.display {
            writeln!(
                s,
                r#"      <DisplayUnit name="{}" factor="{:?}" offset="{:?}"/>"#,
                esc(&d.name),
                d.factor,
                d.offset
            )
            .unwrap();
        }
        s.push_str("    </Unit>\n");
    }
    s.push_str("  </UnitDefinitions>\n  <TypeDefinitions>\n");
    for u in &t.unit {
        writeln!(
            s,
            r#"    <SimpleType name="{q}"><Real quantity="{q}" unit="{u}"/></SimpleType>"#,
            q = esc(&u.quantity),
            u = esc(&u.name)
        )
        .unwrap();
    }
    s.push_str("  </TypeDefinitions>\n  <LogCategories>\n");
    for (name, what) in LOG_CATEGORIES {
        writeln!(s, r#"    <Category name="{name}" description="{what}"/>"#).unwrap();
    }
    s.push_str("  </LogCategories>\n");
    writeln!(
        s,
        r#"  <DefaultExperiment startTime="0.0" stopTime="{:?}" stepSize="{:?}"/>"#,
        m.stop_time, m.step_size
    )
    .unwrap();
    s.push_str("  <ModelVariables>\n");
    for (i, v) in t.variable.iter().enumerate() {
        writeln!(s, "    <!-- index {} -->", i + 1).unwrap();
        let initial = v
            .initial
            .as_ref()
            .map(|x| format!(r#" initial="{x}""#))
            .unwrap_or_default();
        writeln!(
            s,
            r#"    <ScalarVariable name="{}" valueReference="{}" description="{}" causality="{}" variability="{}"{}>"#,
            esc(&v.name),
            v.vr,
            esc(&v.description),
            v.causality,
            v.variability,
            initial
        )
        .unwrap();
        let mut attrs = String::new();
        if let Some(u) = &v.unit {
            write!(
                attrs,
                r#" declaredType="{}" unit="{}""#,
                esc(quantity_of(t, u)),
                esc(u)
            )
            .unwrap();
        }
        if let Some(d) = &v.display_unit {
            write!(attrs, r#" displayUnit="{}""#, esc(d)).unwrap();
        }
        if let Some(x) = &v.min {
            write!(attrs, r#" min="{}""#, num(x)).unwrap();
        }
        if let Some(x) = &v.max {
            write!(attrs, r#" max="{}""#, num(x)).unwrap();
        }
        if let Some(x) = &v.start {
            write!(attrs, r#" start="{}""#, num(x)).unwrap();
        }
        writeln!(s, "      <{}{attrs}/>", v.ty).unwrap();
        s.push_str("    </ScalarVariable>\n");
    }
    s.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    let deps = |names: &Vec<String>| -> String {
        let mut idx: Vec<usize> = names.iter().map(|n| index_of(t, n)).collect();
        idx.sort_unstable();
        idx.iter()
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    for (i, v) in t.variable.iter().enumerate() {
        if v.causality == "output" {
            writeln!(
                s,
                r#"      <Unknown index="{}" dependencies="{}"/>"#,
                i + 1,
                deps(&v.depends)
            )
            .unwrap();
        }
    }
    s.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for (i, v) in t.variable.iter().enumerate() {
        let calculated = matches!(v.initial.as_deref(), Some("calculated") | Some("approx"));
        if v.causality == "output" && calculated {
            let attr = v
                .initial_depends
                .as_ref()
                .map(|d| format!(r#" dependencies="{}""#, deps(d)))
                .unwrap_or_default();
            writeln!(s, r#"      <Unknown index="{}"{attr}/>"#, i + 1).unwrap();
        }
    }
    s.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    s
}

const LOG_CATEGORIES: [(&str, &str); 5] = [
    (
        "logEvents",
        "What the model decides on its own, e.g. the depth controller taking over the fills",
    ),
    ("logStatusWarning", "Calls that return fmi2Warning"),
    ("logStatusError", "Calls that return fmi2Error"),
    ("logStatusFatal", "Calls that return fmi2Fatal"),
    ("logCalls", "Every FMI call with its arguments (debug)"),
];

fn rust(t: &Table, guid: &str) -> String {
    let mut s = String::new();
    writeln!(s, "// Generated by build.rs from {TABLE}. Do not edit.").unwrap();
    writeln!(s, "pub const GUID: &str = {guid:?};").unwrap();
    writeln!(
        s,
        "pub const MODEL_IDENTIFIER: &str = {:?};",
        t.model.model_identifier
    )
    .unwrap();
    let cats: Vec<String> = LOG_CATEGORIES
        .iter()
        .map(|(n, _)| format!("{n:?}"))
        .collect();
    writeln!(
        s,
        "pub const LOG_CATEGORIES: &[&str] = &[{}];",
        cats.join(", ")
    )
    .unwrap();
    s.push_str("/// Value references, one constant per variable.\npub mod vr {\n");
    for v in &t.variable {
        writeln!(
            s,
            "    pub const {}: u32 = {};",
            v.name.to_uppercase(),
            v.vr
        )
        .unwrap();
    }
    s.push_str("}\n");
    s.push_str("/// Every variable, in modelDescription order.\npub const VARIABLES: &[VariableInfo] = &[\n");
    for v in &t.variable {
        let ty = &v.ty;
        let cau = capital(&v.causality);
        let var = capital(&v.variability);
        let f = |x: &Option<toml::Value>, dflt: &str| -> String {
            match x {
                Some(toml::Value::Float(f)) => format!("{f:?}_f64"),
                Some(toml::Value::Integer(i)) => format!("{i}_f64"),
                Some(toml::Value::Boolean(b)) => format!("{}_f64", *b as i32),
                _ => dflt.to_string(),
            }
        };
        let start = match (&v.start, ty.as_str()) {
            (None, _) => "Start::None".to_string(),
            (Some(toml::Value::String(x)), _) => format!("Start::String({x:?})"),
            (Some(x), "Real") => format!("Start::Real({})", f(&Some(x.clone()), "")),
            (Some(toml::Value::Integer(i)), "Integer") => format!("Start::Integer({i})"),
            (Some(toml::Value::Boolean(b)), "Boolean") => format!("Start::Boolean({b})"),
            (Some(x), _) => panic!("{}: start {x:?} does not fit type {ty}", v.name),
        };
        writeln!(
            s,
            "    VariableInfo {{ name: {:?}, vr: {}, ty: VarType::{ty}, causality: Causality::{cau}, variability: Variability::{var}, start: {start}, min: {}, max: {} }},",
            v.name,
            v.vr,
            f(&v.min, "f64::NEG_INFINITY"),
            f(&v.max, "f64::INFINITY"),
        )
        .unwrap();
    }
    s.push_str("];\n");
    s
}

fn capital(s: &str) -> String {
    let mut c = s.chars();
    c.next().unwrap().to_uppercase().collect::<String>() + c.as_str()
}

fn html(t: &Table, guid: &str) -> String {
    let m = &t.model;
    let mut s = String::new();
    writeln!(
        s,
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{0}</title>\n<style>body{{font-family:sans-serif;max-width:70em;margin:auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #999;padding:2px 6px;text-align:left}}</style></head><body>\n<h1>{0}</h1>\n<p>{1}</p>\n<p>FMI 2.0 Co-Simulation, GUID <code>{2}</code>, version {3}.</p>",
        esc(&m.model_name),
        esc(&m.description),
        guid,
        esc(&m.version)
    )
    .unwrap();
    s.push_str("<h2>Frames and sign conventions</h2>\n<ul>\n");
    for (k, v) in &t.conventions {
        writeln!(s, "<li><b>{}</b>: {}</li>", esc(k), esc(v)).unwrap();
    }
    s.push_str(
        "</ul>\n<p>All values are SI inside the FMU; display units are for tools only.</p>\n",
    );
    s.push_str("<p>Coupling the FMU to a mooring model or a generator controller: <a href=\"coupling.html\">coupling.html</a>.</p>\n");
    s.push_str("<h2>Variables</h2>\n<table><tr><th>name</th><th>vr</th><th>type</th><th>causality</th><th>variability</th><th>unit</th><th>display</th><th>start</th><th>min</th><th>max</th><th>description</th></tr>\n");
    let o = |x: &Option<toml::Value>| x.as_ref().map(num).unwrap_or_default();
    for v in &t.variable {
        writeln!(
            s,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&v.name),
            v.vr,
            v.ty,
            v.causality,
            v.variability,
            esc(v.unit.as_deref().unwrap_or("")),
            esc(v.display_unit.as_deref().unwrap_or("")),
            o(&v.start),
            o(&v.min),
            o(&v.max),
            esc(&v.description)
        )
        .unwrap();
    }
    s.push_str("</table>\n<h2>Sources</h2>\n<ul>\n<li>Mokari, VanZwieten, Tang, Sninsky, <i>Numerical Simulation-Based Performance and Loading Assessment of a Dual-Rotor Ocean Current Turbine Operating in the Florida Straits</i>: Tables 1&ndash;3, equations (1)&ndash;(3).</li>\n<li>Hasankhani, VanZwieten, Tang et al., <i>Modeling and Numerical Simulation of a Buoyancy Controlled Ocean Current Turbine</i>, IMEJ 2021: drag coefficients, cable properties, pump rate.</li>\n<li>Hall &amp; Goupee, <i>Validation of a lumped-mass mooring line model with DeepCwind semisubmersible model test data</i>, Ocean Engineering 104, 2015 (MoorDyn): the cable model.</li>\n<li>Jonkman, NREL/TP-500-41958, 2007, &sect;4.2: the elastic catenary with seabed contact of the static start.</li>\n<li>Newman, <i>Marine Hydrodynamics</i>, 1977, &sect;4.13: strip-theory added mass.</li>\n</ul>\n<p>See <code>docs/physics.md</code> in the source repository for every constant and its source.</p>\n</body></html>\n");
    s
}
