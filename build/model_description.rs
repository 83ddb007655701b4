//! modelDescription.xml (FMI 2.0 Co-Simulation) from the variable table.

use crate::{esc, num, Table};
use std::fmt::Write as _;

fn quantity_of<'a>(t: &'a Table, unit: &str) -> &'a str {
    &t.unit.iter().find(|u| u.name == unit).unwrap().quantity
}

fn index_of(t: &Table, name: &str) -> usize {
    t.variable.iter().position(|v| v.name == name).unwrap() + 1
}

pub fn xml(t: &Table, guid: &str) -> String {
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
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="1" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
        esc(&m.model_identifier)
    )
    .unwrap();
    s.push_str(&unit_definitions(t));
    s.push_str("  <TypeDefinitions>\n");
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

/// `<UnitDefinitions>`, which FMI 2.0 and 3.0 write alike.
pub fn unit_definitions(t: &Table) -> String {
    let mut s = String::new();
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
    s.push_str("  </UnitDefinitions>\n");
    s
}

pub const LOG_CATEGORIES: [(&str, &str); 5] = [
    (
        "logEvents",
        "What the model decides on its own, e.g. the depth controller taking over the fills",
    ),
    ("logStatusWarning", "Calls that return fmi2Warning"),
    ("logStatusError", "Calls that return fmi2Error"),
    ("logStatusFatal", "Calls that return fmi2Fatal"),
    ("logCalls", "Every FMI call with its arguments (debug)"),
];
