//! The variables of the table in the manual, grouped by part: each group's rows, the cable
//! shape's compact grid, and how a value, a unit and a start are shown.

use super::page::Page;
use crate::{esc, Variable};
use std::collections::BTreeMap;
use std::fmt::Write as _;

impl Page<'_> {
    /// A variable's description with the names of other variables (those with an underscore:
    /// `depth` or `x` in a sentence are words) linked to them.
    pub(super) fn description(&mut self, v: &Variable) -> String {
        let mut out = String::new();
        let text = &v.description;
        let mut word = String::new();
        for c in text.chars().chain(std::iter::once('\0')) {
            if c.is_ascii_alphanumeric() || c == '_' {
                word.push(c);
                continue;
            }
            if !word.is_empty() {
                if word.contains('_') && word != v.name && self.vars.contains_key(word.as_str()) {
                    out.push_str(&self.code(&word));
                } else {
                    out.push_str(&esc(&word));
                }
                word.clear();
            }
            if c != '\0' {
                out.push_str(&esc(&c.to_string()));
            }
        }
        if let Some(items) = &v.enumeration {
            out.push_str("<ul class=\"enum\">");
            for item in items {
                write!(
                    out,
                    "<li><code>{}</code> {}: {}</li>",
                    item.value,
                    esc(&item.name),
                    esc(&item.description)
                )
                .unwrap();
            }
            out.push_str("</ul>");
        }
        out
    }

    /// Every variable, in the groups of [`GROUPS`] under Inputs, Parameters and Outputs.
    pub(super) fn variables(&mut self, out: &mut String) {
        let table = self.table;
        let mut members: BTreeMap<&str, Vec<&Variable>> = BTreeMap::new();
        for v in &table.variable {
            let g = group_of(v);
            if g.ends_with("-other") {
                println!(
                    "cargo:warning=documentation: {} has no group in build/documentation/variables.rs (`group_of`); it is listed under Other",
                    v.name
                );
            }
            members.entry(g).or_default().push(v);
        }
        // The groups at a glance, then each kind with its groups.
        out.push_str("<div class=\"groups\">");
        for (kind, title) in KINDS {
            write!(out, "<p><b>{title}:</b> ").unwrap();
            let links: Vec<String> = GROUPS
                .iter()
                .filter(|g| g.id.starts_with(kind) && members.contains_key(g.id))
                .map(|g| {
                    self.link(&format!("#{}", g.id), "the groups' index");
                    format!(
                        "<a href=\"#{}\">{}</a>&nbsp;({})",
                        g.id,
                        g.title,
                        members[g.id].len()
                    )
                })
                .collect();
            out.push_str(&links.join(" · "));
            out.push_str("</p>");
        }
        out.push_str("</div>\n");
        for (kind, title) in KINDS {
            self.heading(out, 3, &format!("{kind}s"), title);
            for g in GROUPS.iter().filter(|g| g.id.starts_with(kind)) {
                let Some(vars) = members.get(g.id) else {
                    continue;
                };
                self.heading(out, 4, g.id, &esc(g.title));
                if !g.intro.is_empty() {
                    let intro = self.inline(g.intro, "build/documentation/variables.rs GROUPS");
                    writeln!(out, "<p class=\"intro\">{intro}</p>").unwrap();
                }
                if g.array {
                    self.array(out, vars, g.along_cable);
                } else {
                    self.rows(out, vars, kind != "out");
                }
            }
        }
    }

    pub(super) fn rows(&mut self, out: &mut String, vars: &[&Variable], settable: bool) {
        out.push_str("<table class=\"vars\">\n<tr><th>variable</th><th>unit</th>");
        if settable {
            out.push_str("<th>start</th><th>range</th>");
        }
        out.push_str("<th>description</th></tr>\n");
        for v in vars {
            self.id(&format!("v-{}", v.name));
            write!(
                out,
                "<tr id=\"v-{0}\"><td class=\"name\"><code>{0}</code><span class=\"vr\">{1}</span></td><td>{2}</td>",
                esc(&v.name),
                about(v),
                self.unit(v)
            )
            .unwrap();
            if settable {
                let range = match (&v.min, &v.max) {
                    (Some(lo), Some(hi)) => format!("{} … {}", value(lo), value(hi)),
                    _ => String::new(),
                };
                let start = v
                    .start
                    .as_ref()
                    .map(|s| self.start(v, s))
                    .unwrap_or_default();
                write!(
                    out,
                    "<td class=\"num\">{start}</td><td class=\"num\">{range}</td>"
                )
                .unwrap();
            }
            let derivative = match v.derivative {
                true => " <em>Its first derivative: fmi2GetRealOutputDerivatives.</em>",
                false => "",
            };
            writeln!(out, "<td>{}{derivative}</td></tr>", self.description(v)).unwrap();
        }
        out.push_str("</table>\n");
    }

    /// Variables `<prefix>_<k>` as a grid: a row per k, a column per prefix.
    pub(super) fn array(&mut self, out: &mut String, vars: &[&Variable], along_cable: bool) {
        let split = |v: &Variable| -> (String, u32) {
            let (p, k) = v
                .name
                .rsplit_once('_')
                .expect("an array element is named <prefix>_<k>");
            (
                p.to_string(),
                k.parse().expect("an array element ends in its index"),
            )
        };
        let mut prefixes: Vec<String> = Vec::new();
        let mut grid: BTreeMap<u32, BTreeMap<String, &Variable>> = BTreeMap::new();
        for v in vars {
            let (p, k) = split(v);
            if !prefixes.contains(&p) {
                prefixes.push(p.clone());
            }
            grid.entry(k).or_default().insert(p, v);
        }
        let last = *grid.keys().last().unwrap();
        out.push_str("<table class=\"vars array\">\n<tr><th>k</th>");
        if along_cable {
            out.push_str("<th>from the anchor</th>");
        }
        for p in &prefixes {
            write!(
                out,
                "<th><code>{}_&lt;k&gt;</code> [{}]</th>",
                esc(p),
                esc(vars[0].unit.as_deref().unwrap_or(""))
            )
            .unwrap();
        }
        out.push_str("</tr>\n");
        for (k, row) in &grid {
            write!(out, "<tr><td class=\"num\">{k}</td>").unwrap();
            if along_cable {
                write!(out, "<td class=\"num\">{}</td>", fraction(*k, last)).unwrap();
            }
            for p in &prefixes {
                match row.get(p) {
                    Some(v) => {
                        self.id(&format!("v-{}", v.name));
                        write!(
                            out,
                            "<td id=\"v-{0}\" title=\"{1}\"><code>{0}</code> <span class=\"vr\">{2}</span></td>",
                            esc(&v.name),
                            esc(&v.description),
                            about(v)
                        )
                        .unwrap()
                    }
                    None => out.push_str("<td></td>"),
                }
            }
            out.push_str("</tr>\n");
        }
        out.push_str("</table>\n");
    }

    pub(super) fn unit(&self, v: &Variable) -> String {
        match (&v.unit, &v.display_unit) {
            (Some(u), Some(d)) => format!("{}<span class=\"du\">{}</span>", esc(u), esc(d)),
            (Some(u), None) => esc(u),
            _ => String::new(),
        }
    }

    /// The start value, and in the display unit when there is one.
    pub(super) fn start(&self, v: &Variable, s: &toml::Value) -> String {
        let mut text = value(s);
        if let Some(items) = &v.enumeration {
            if let Some(item) = items
                .iter()
                .find(|i| Some(i.value as i64) == s.as_integer())
            {
                write!(text, " ({})", esc(&item.name)).unwrap();
            }
        }
        let display = v.display_unit.as_ref().and_then(|d| {
            let u = self
                .table
                .unit
                .iter()
                .find(|u| Some(&u.name) == v.unit.as_ref())?;
            let du = u.display.iter().find(|x| &x.name == d)?;
            Some((du.factor * s.as_float()? + du.offset, d))
        });
        if let Some((x, d)) = display {
            write!(text, "<span class=\"du\">{} {}</span>", pretty(x), esc(d)).unwrap();
        }
        text
    }
}

/// The kinds of variables: the group ids' prefix and the heading.
const KINDS: [(&str, &str); 3] = [("in", "Inputs"), ("par", "Parameters"), ("out", "Outputs")];

struct Group {
    id: &'static str,
    title: &'static str,
    /// Markdown.
    intro: &'static str,
    /// Shown as a grid of `<prefix>_<k>`.
    array: bool,
    /// The grid's second column: the fraction k/last along the cable.
    along_cable: bool,
}

const fn group(id: &'static str, title: &'static str, intro: &'static str) -> Group {
    Group {
        id,
        title,
        intro,
        array: false,
        along_cable: false,
    }
}

/// A group shown as a grid of `<prefix>_<k>`, a row per probe k.
const fn probes(id: &'static str, title: &'static str, intro: &'static str) -> Group {
    Group {
        id,
        title,
        intro,
        array: true,
        along_cable: false,
    }
}

/// The groups, in the order of the page. [`group_of`] puts each variable into one.
const GROUPS: &[Group] = &[
    group("in-operation", "Current, ballast and depth", "What a run is driven by."),
    group(
        "in-rotors",
        "Blade pitch",
        "Each rotor's collective blade pitch command, positive towards feather; the actuators reach it at `blade_pitch_rate` (see [blade pitch](#pitch)).",
    ),
    group(
        "in-coupling",
        "Coupling",
        "Used only when the internal cable or the internal torque law is handed over to another model ([coupling.html](coupling.html)).",
    ),
    probes(
        "in-probes",
        "Flow probes",
        "Points where the FMU reports the water it simulates, so that a coupled model (a MoorDyn line, a second turbine) can see the same current, shear, turbulence and waves: earth x, earth y and depth of probe k, in m. Each probe's velocity outputs depend directly on its position (see [the same water for coupled models](#probes)).",
    ),
    group("in-other", "Other inputs", ""),
    group("par-start", "Start", "Where the run starts; see [the start](#start)."),
    group("par-solver", "Solver", "Accuracy against cost; see [the solver step](#solver)."),
    group("par-flow", "Current and turbulence", "See [current, shear and turbulence](#current)."),
    group("par-waves", "Waves", "A long-crested JONSWAP sea with linear finite-depth kinematics; see [waves](#waves)."),
    group("par-design", "Design", "The whole turbine as a design file; the built-in one is `resources/designs/seed.toml` (see [designs](#designs)). The design parameters of the groups below override the file's values only where they differ from their start."),
    group("par-body", "Body, water and tank", "Design parameters: the structure, its buoyancy and its ballast."),
    group("par-wing", "Wing", "Design parameters: the main wing. The polar follows the aspect ratio by the lifting line."),
    group("par-cable", "Cable and site", ""),
    group("par-ballast", "Ballast pumps and depth controller", "See [ballast fills](#fills) and [the depth controller](#controller)."),
    group("par-coupling", "Coupling", "Hand the cable or the generators' torque to another model ([coupling.html](coupling.html))."),
    group("par-rotors", "Rotors and generators", ""),
    group("par-other", "Other parameters", ""),
    group("out-body", "Body", "The motion of the body's reference point (the centre of buoyancy) and its attitude, in the [frames](#frames) O and B."),
    group("out-tank", "Tank and depth controller", ""),
    group("out-power", "Power", "Both generators together; each generator's own power is in its rotor's group."),
    group("out-rotor-1", "Rotor 1 (starboard)", ""),
    group("out-rotor-2", "Rotor 2 (port)", ""),
    group("out-wing", "Wing", ""),
    group("out-cable", "Cable", ""),
    Group {
        id: "out-cable-shape",
        title: "Cable shape",
        intro: "The cable's nodes in the earth frame O, at k/10 of its unstretched length from the anchor (k = 0, on the seabed) to the attachment point (k = 10): earth x, earth y and depth, in m. With `internal_cable` false they read 0.",
        array: true,
        along_cable: true,
    },
    group(
        "out-attachment",
        "Cable attachment point",
        "The point under the nose where the cable meets the body, [2.72, 0, 2] m in the body frame B, in the earth frame O: what an external mooring model needs.",
    ),
    probes(
        "out-probes",
        "Flow probes",
        "The undisturbed water at probe k (inputs `probe_x_<k>`, `probe_y_<k>`, `probe_depth_<k>`): earth x, earth y and downward velocity, in m/s.",
    ),
    group("out-other", "Other outputs", ""),
];

/// The group of a variable, by its causality and name. A variable no rule places goes to its
/// kind's Other group, with a warning at build time.
fn group_of(v: &Variable) -> &'static str {
    let n = v.name.as_str();
    let indexed = |prefix: &str| {
        n.strip_prefix(prefix)
            .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
    };
    match v.causality.as_str() {
        "input" => match n {
            "flow_speed" | "flow_direction" | "fill_fore" | "fill_aft" | "depth_ref" => {
                "in-operation"
            }
            _ if n.starts_with("blade_pitch_") => "in-rotors",
            _ if n.starts_with("probe_") => "in-probes",
            _ if n.starts_with("cable_force_") || n.starts_with("generator_torque_") => {
                "in-coupling"
            }
            _ => "in-other",
        },
        "parameter" => match n {
            "initial_depth" | "start_at_equilibrium" => "par-start",
            "solver_step" | "wake_interval" => "par-solver",
            "current_shear" | "shear_reference_depth" => "par-flow",
            _ if n.starts_with("turbulence_") => "par-flow",
            "current_profile_file" => "par-flow",
            _ if n.starts_with("wave_") => "par-waves",
            "design_file" => "par-design",
            "water_density" | "body_mass" | "trim_volume" | "tank_volume" => "par-body",
            _ if n.starts_with("wing_") => "par-wing",
            _ if n.starts_with("generator_") && n != "generator_control" => "par-rotors",
            "seabed_depth" => "par-cable",
            _ if n.starts_with("cable_") => "par-cable",
            "pump_rate" | "depth_control" | "kp" | "ki" => "par-ballast",
            "internal_cable" | "initial_x" | "generator_control" => "par-coupling",
            _ if n.starts_with("rotor_") || n.starts_with("blade_") || n == "rated_power" => {
                "par-rotors"
            }
            _ => "par-other",
        },
        "output" => match n {
            _ if indexed("cable_x_") || indexed("cable_y_") || indexed("cable_depth_") => {
                "out-cable-shape"
            }
            _ if n.starts_with("cap_") => "out-attachment",
            _ if n.starts_with("probe_") => "out-probes",
            "wave_elevation" => "out-body",
            "anchor_distance" => "out-cable",
            _ if n.starts_with("cable_") => "out-cable",
            _ if n.starts_with("wing_") => "out-wing",
            "fill_fore_actual" | "fill_aft_actual" => "out-tank",
            _ if n.starts_with("control_") => "out-tank",
            "power" => "out-power",
            "depth" | "x" | "y" | "roll" | "pitch" | "yaw" | "velocity_x" | "velocity_y"
            | "depth_rate" | "roll_rate" | "pitch_rate" | "yaw_rate" | "net_buoyancy" => "out-body",
            _ if n.ends_with("_1") => "out-rotor-1",
            _ if n.ends_with("_2") => "out-rotor-2",
            _ => "out-other",
        },
        _ => "out-other",
    }
}

/// The small print under a variable's name: its value reference, and its type and variability
/// where they are not the usual Real and (inputs and outputs) continuous or (parameters) fixed.
fn about(v: &Variable) -> String {
    let mut s = format!("vr {}", v.vr);
    if v.ty != "Real" {
        write!(s, " · {}", v.ty).unwrap();
    }
    let usual = if v.causality == "parameter" {
        "fixed"
    } else {
        "continuous"
    };
    if v.variability != usual {
        write!(s, " · {}", esc(&v.variability)).unwrap();
    }
    if !["input", "parameter", "output"].contains(&v.causality.as_str()) {
        write!(s, " · {}", esc(&v.causality)).unwrap();
    }
    s
}

fn fraction(k: u32, last: u32) -> String {
    if last == 0 {
        return "0".into();
    }
    pretty(k as f64 / last as f64)
}

/// A value of the table as the page shows it.
fn value(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => pretty(*f),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        toml::Value::String(s) => esc(s),
        other => panic!("unsupported value {other:?}"),
    }
}

/// A number to 11 significant digits, in exponent form when very large or small.
fn pretty(x: f64) -> String {
    let r: f64 = format!("{x:.10e}").parse().unwrap();
    if r == 0.0 {
        "0".into()
    } else if r.abs() >= 1e6 || r.abs() < 1e-3 {
        format!("{r:e}")
    } else {
        format!("{r}")
    }
}
