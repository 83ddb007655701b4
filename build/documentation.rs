//! The FMU's documentation/index.html: the model, its frames and sign conventions (the section
//! of docs/physics.md that states them, so that they are written once), and every variable.

use crate::{esc, num, Table};
use std::fmt::Write as _;

/// The heading of the section of docs/physics.md that states the frames.
const FRAMES_HEADING: &str = "## Frames and signs";

/// The frames section of docs/physics.md as HTML: its paragraphs and bullet lists, with
/// `**bold**`, `*italic*` and `` `code` ``, which is all the section uses.
pub fn frames_section(doc: &str) -> String {
    let start = doc
        .find(FRAMES_HEADING)
        .unwrap_or_else(|| panic!("docs/physics.md has no section {FRAMES_HEADING:?}"));
    let body = &doc[start + FRAMES_HEADING.len()..];
    let body = &body[..body.find("\n#").unwrap_or(body.len())];
    // The section runs to the next heading of any level. Blocks are separated by blank lines; a bullet starts at "- " and runs on over the
    // indented lines below it.
    let mut html = String::new();
    for block in body.split("\n\n").map(str::trim).filter(|b| !b.is_empty()) {
        if block.starts_with("- ") {
            html.push_str("<ul>\n");
            for item in block.split("\n- ") {
                let text = item.trim_start_matches("- ");
                writeln!(html, "<li>{}</li>", inline(&join_lines(text))).unwrap();
            }
            html.push_str("</ul>\n");
        } else {
            writeln!(html, "<p>{}</p>", inline(&join_lines(block))).unwrap();
        }
    }
    html
}

fn join_lines(text: &str) -> String {
    text.lines().map(str::trim).collect::<Vec<_>>().join(" ")
}

/// Markdown's emphasis and code spans as HTML, the rest escaped.
fn inline(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find(['*', '`']) {
        out.push_str(&esc(&rest[..i]));
        let (mark, tag) = if rest[i..].starts_with("**") {
            ("**", "b")
        } else if rest[i..].starts_with('`') {
            ("`", "code")
        } else {
            ("*", "i")
        };
        let after = &rest[i + mark.len()..];
        match after.find(mark) {
            Some(j) => {
                write!(out, "<{tag}>{}</{tag}>", esc(&after[..j])).unwrap();
                rest = &after[j + mark.len()..];
            }
            None => {
                out.push_str(&esc(mark));
                rest = after;
            }
        }
    }
    out.push_str(&esc(rest));
    out
}

pub fn html(t: &Table, guid: &str, frames: &str) -> String {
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
    s.push_str("<h2>Frames and sign conventions</h2>\n");
    s.push_str(frames);
    s.push_str("<p>All values are SI inside the FMU; display units are for tools only.</p>\n");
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
