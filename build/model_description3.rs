//! modelDescription.xml of the FMI 3.0 Co-Simulation FMU, from the same variable table as the
//! FMI 2.0 one: the same value references, a row with a `count` as one array variable with the
//! row's first value reference, and the independent variable `time` that FMI 3.0 requires.

use crate::model_description::{unit_definitions, LOG_CATEGORIES};
use crate::{esc, num, Table, Variable};
use std::fmt::Write as _;

/// The value reference of `time`, which FMI 3.0 wants declared (§2.4.7.4: exactly one
/// independent variable) and FMI 2.0 leaves implicit: above every table row's, so that the
/// table can grow below it.
pub const TIME_VR: u32 = 1000;

/// The FMI 3.0 type of a table type.
fn type3(ty: &str) -> &'static str {
    match ty {
        "Real" => "Float64",
        "Integer" => "Int32",
        "Boolean" => "Boolean",
        "String" => "String",
        other => panic!("type {other} has no FMI 3.0 counterpart here"),
    }
}

/// One variable of the FMI 3.0 description: a scalar row, or the first element of an array
/// standing for all `count` of them.
struct Var3<'a> {
    name: &'a str,
    /// An array's says "element k" where the row's has `{k}`.
    description: String,
    /// The table's variables it stands for, in index order.
    elements: &'a [Variable],
}

/// The table's variables as FMI 3.0 variables, in table order.
fn variables3(t: &Table) -> Vec<Var3<'_>> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < t.variable.len() {
        let v = &t.variable[i];
        match &v.array {
            Some((name, n, 0)) => {
                let n = *n as usize;
                out.push(Var3 {
                    name,
                    description: v
                        .row_description
                        .replace("{k}", "k")
                        .replace("{f}", &format!("k/{}", n - 1)),
                    elements: &t.variable[i..i + n],
                });
                i += n;
            }
            Some((_, _, k)) => panic!("{}: element {k} without its array's first", v.name),
            None => {
                out.push(Var3 {
                    name: &v.name,
                    description: v.description.clone(),
                    elements: &t.variable[i..i + 1],
                });
                i += 1;
            }
        }
    }
    out
}

/// The value reference of the FMI 3.0 variable the table variable `name` belongs to.
fn vr3_of(t: &Table, name: &str) -> u32 {
    let v = t.variable.iter().find(|v| v.name == name).unwrap();
    match &v.array {
        Some((_, _, k)) => v.vr - k,
        None => v.vr,
    }
}

/// The FMI 3.0 variables the elements of `deps` depend on, by value reference, each once.
fn dependencies(t: &Table, deps: impl Iterator<Item = String>) -> String {
    let mut vrs: Vec<u32> = deps.map(|d| vr3_of(t, &d)).collect();
    vrs.sort_unstable();
    vrs.dedup();
    vrs.iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

pub fn xml(t: &Table, token: &str) -> String {
    assert!(
        t.variable.iter().all(|v| v.vr != TIME_VR),
        "value reference {TIME_VR} is time's in the FMI 3.0 FMU"
    );
    let m = &t.model;
    let mut s = String::new();
    writeln!(s, r#"<?xml version="1.0" encoding="UTF-8"?>"#).unwrap();
    writeln!(
        s,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" instantiationToken="{}" description="{}" author="{}" version="{}" generationTool="dual_rotor_oct build.rs" variableNamingConvention="flat">"#,
        esc(&m.model_name),
        token,
        esc(&m.description),
        esc(&m.author),
        esc(&m.version)
    )
    .unwrap();
    writeln!(
        s,
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="1" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>"#,
        esc(&m.model_identifier)
    )
    .unwrap();
    s.push_str(&unit_definitions(t));
    s.push_str("  <TypeDefinitions>\n");
    for u in &t.unit {
        writeln!(
            s,
            r#"    <Float64Type name="{q}" quantity="{q}" unit="{u}"/>"#,
            q = esc(&u.quantity),
            u = esc(&u.name)
        )
        .unwrap();
    }
    s.push_str("  </TypeDefinitions>\n  <LogCategories>\n");
    for (name, what) in LOG_CATEGORIES {
        let what = what.replace("fmi2", "fmi3");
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
    writeln!(
        s,
        r#"    <Float64 name="time" valueReference="{TIME_VR}" description="Simulation time" causality="independent" variability="continuous" declaredType="Time" unit="s"/>"#
    )
    .unwrap();
    let vars = variables3(t);
    for w in &vars {
        let v = &w.elements[0];
        let ty = type3(&v.ty);
        let mut attrs = String::new();
        write!(
            attrs,
            r#" name="{}" valueReference="{}" description="{}" causality="{}" variability="{}""#,
            esc(w.name),
            v.vr,
            esc(&w.description),
            v.causality,
            v.variability
        )
        .unwrap();
        if let Some(x) = &v.initial {
            write!(attrs, r#" initial="{x}""#).unwrap();
        }
        if let Some(u) = &v.unit {
            let q = &t.unit.iter().find(|d| &d.name == u).unwrap().quantity;
            write!(attrs, r#" declaredType="{}" unit="{}""#, esc(q), esc(u)).unwrap();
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
        let mut children = String::new();
        match (&v.start, ty) {
            (None, _) => {}
            // FMI 3.0 gives a String's start as a child element, one per element.
            (Some(_), "String") => {
                for e in w.elements {
                    let x = num(e.start.as_ref().unwrap());
                    writeln!(children, r#"      <Start value="{x}"/>"#).unwrap();
                }
            }
            (Some(_), _) => {
                let starts: Vec<String> = w
                    .elements
                    .iter()
                    .map(|e| num(e.start.as_ref().unwrap()))
                    .collect();
                write!(attrs, r#" start="{}""#, starts.join(" ")).unwrap();
            }
        }
        if v.array.is_some() {
            writeln!(
                children,
                r#"      <Dimension start="{}"/>"#,
                w.elements.len()
            )
            .unwrap();
        }
        if children.is_empty() {
            writeln!(s, "    <{ty}{attrs}/>").unwrap();
        } else {
            writeln!(s, "    <{ty}{attrs}>\n{children}    </{ty}>").unwrap();
        }
    }
    s.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    for w in &vars {
        let v = &w.elements[0];
        if v.causality == "output" {
            let deps = w.elements.iter().flat_map(|e| e.depends.iter().cloned());
            writeln!(
                s,
                r#"    <Output valueReference="{}" dependencies="{}"/>"#,
                v.vr,
                dependencies(t, deps)
            )
            .unwrap();
        }
    }
    for w in &vars {
        let v = &w.elements[0];
        let calculated = matches!(v.initial.as_deref(), Some("calculated") | Some("approx"));
        if v.causality == "output" && calculated {
            // Omitted, the dependencies are all knowns; so one element without a list makes
            // the array's.
            let all = w.elements.iter().any(|e| e.initial_depends.is_none());
            let attr = match all {
                true => String::new(),
                false => {
                    let deps = w
                        .elements
                        .iter()
                        .flat_map(|e| e.initial_depends.iter().flatten().cloned());
                    format!(r#" dependencies="{}""#, dependencies(t, deps))
                }
            };
            writeln!(
                s,
                r#"    <InitialUnknown valueReference="{}"{attr}/>"#,
                v.vr
            )
            .unwrap();
        }
    }
    s.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    s
}

/// The FMI 3.0 arrays for the FMI layer: each one's first value reference and its length.
pub fn arrays(t: &Table) -> Vec<(u32, u32)> {
    variables3(t)
        .iter()
        .filter(|w| w.elements[0].array.is_some())
        .map(|w| (w.elements[0].vr, w.elements.len() as u32))
        .collect()
}
