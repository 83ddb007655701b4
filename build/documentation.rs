//! The FMU's documentation/index.html: the model, its frames and sign conventions (the section
//! of docs/physics.md that states them), every variable, and the works the model draws on (the
//! first section of docs/sources.md): each written once, in the document that states it.

use crate::{esc, num, Table};
use std::fmt::Write as _;

/// The section of a Markdown document under `heading`, to the next heading of any level, as
/// HTML: its paragraphs, bullet (`- `) and numbered (`1. `) lists, with `**bold**`, `*italic*`
/// and `` `code` ``, which is all those sections use; HTML comments are left out.
pub fn section(doc: &str, name: &str, heading: &str) -> String {
    let start = doc
        .find(heading)
        .unwrap_or_else(|| panic!("{name} has no section {heading:?}"));
    let body = &doc[start + heading.len()..];
    let body = &body[..body.find("\n#").unwrap_or(body.len())];
    let mut text = String::new();
    let mut rest = body;
    while let Some(open) = rest.find("<!--") {
        text.push_str(&rest[..open]);
        let close = rest[open..]
            .find("-->")
            .unwrap_or_else(|| panic!("{name}: an HTML comment that does not close"));
        rest = &rest[open + close + 3..];
    }
    text.push_str(rest);
    // Blocks are separated by blank lines; a list item runs on over the indented lines below it.
    let mut html = String::new();
    for block in text.split("\n\n").map(str::trim).filter(|b| !b.is_empty()) {
        let numbered = block
            .split_once(". ")
            .is_some_and(|(n, _)| n.parse::<u32>().is_ok());
        if block.starts_with("- ") || numbered {
            let tag = if numbered { "ol" } else { "ul" };
            writeln!(html, "<{tag}>").unwrap();
            for item in items(block) {
                writeln!(html, "<li>{}</li>", inline(&join_lines(item))).unwrap();
            }
            writeln!(html, "</{tag}>").unwrap();
        } else {
            writeln!(html, "<p>{}</p>", inline(&join_lines(block))).unwrap();
        }
    }
    html
}

/// The items of a list block, each without its marker.
fn items(block: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    let mut offset = 0;
    for line in block.split_inclusive('\n') {
        let marker = line.strip_prefix("- ").map(|_| 2).or_else(|| {
            let (n, _) = line.split_once(". ")?;
            n.parse::<u32>().ok().map(|_| n.len() + 2)
        });
        if let Some(m) = marker {
            if let Some(s) = start {
                out.push(block[s..offset].trim());
            }
            start = Some(offset + m);
        }
        offset += line.len();
    }
    if let Some(s) = start {
        out.push(block[s..].trim());
    }
    out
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

pub fn html(t: &Table, guid: &str, frames: &str, sources: &str) -> String {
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
    s.push_str("</table>\n<h2>Sources</h2>\n");
    s.push_str(sources);
    s.push_str("<p>Every figure of the model with its source: <code>docs/sources.md</code> in the source repository.</p>\n</body></html>\n");
    s
}
