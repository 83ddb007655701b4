//! The FMU's documentation/index.html, a manual that stands alone inside the FMU: the
//! hand-written text of `docs/fmu_manual.md` (overview, quick start, what is not modelled, how
//! the model runs), and, where its `{{directives}}` ask for them, the frames (the figure
//! `documentation/frames.svg` and the section of `docs/physics.md` that states them), every
//! variable of the table grouped by part, the log categories, and the works of
//! `docs/sources.md`: each written once, in the document that states it.
//!
//! The build fails on a link to an anchor the page does not have, on a link to a file that is
//! not in the FMU's `documentation/`, on an unknown directive, and on a variable name in the
//! first column of a manual table (headed "variable") that the table does not define.

mod page;
mod variables;

use crate::{esc, Table};
use page::Page;
use std::fmt::Write as _;

/// The section of a Markdown document under `heading`, to the next heading of any level, as
/// Markdown.
pub fn section<'a>(doc: &'a str, name: &str, heading: &str) -> &'a str {
    let start = doc
        .find(&format!("{heading}\n"))
        .unwrap_or_else(|| panic!("{name} has no section {heading:?}"));
    let body = &doc[start + heading.len()..];
    &body[..body.find("\n#").unwrap_or(body.len())]
}

/// What the page is made of.
pub struct Inputs<'a> {
    pub table: &'a Table,
    pub guid: &'a str,
    /// `docs/fmu_manual.md`.
    pub manual: &'a str,
    /// The section "Frames and signs" of `docs/physics.md`.
    pub frames: &'a str,
    /// The section "1. Sources" of `docs/sources.md`.
    pub sources: &'a str,
    /// `documentation/frames.svg`, inlined.
    pub figure: &'a str,
    /// The other files of the FMU's `documentation/`, which the page may link to.
    pub files: &'a [String],
    pub log_categories: &'a [(&'a str, &'a str)],
}

pub const MANUAL_DOC: &str = "docs/fmu_manual.md";
pub const FIGURE: &str = "documentation/frames.svg";
/// The style sheet index.html and coupling.html share, a file of the FMU's documentation/.
const STYLESHEET: &str = "manual.css";

pub fn html(inp: &Inputs) -> String {
    let t = inp.table;
    let mut page = Page::new(t);
    let mut body = String::new();
    page.markdown(&mut body, inp.manual, MANUAL_DOC, &mut |name, page, out| match name {
        "frames" => {
            out.push_str("<figure class=\"frames\">\n");
            out.push_str(inp.figure.trim());
            out.push_str(
                "\n<figcaption>The earth frame O and the body frame B at zero roll, pitch and yaw. \
                 Top: side view, not to scale. Bottom: the turbine from above and from upstream, \
                 to scale. The figure on its own: <a href=\"frames.svg\">frames.svg</a>.</figcaption>\n</figure>\n",
            );
            page.link("frames.svg", FIGURE);
            page.markdown(out, inp.frames, "docs/physics.md, Frames and signs", &mut no_directive);
        }
        "variables" => page.variables(out),
        "log_categories" => {
            out.push_str("<table class=\"narrow\"><tr><th>category</th><th>what it logs</th></tr>\n");
            for (name, what) in inp.log_categories {
                writeln!(out, "<tr><td><code>{}</code></td><td>{}</td></tr>", esc(name), esc(what)).unwrap();
            }
            out.push_str("</table>\n");
        }
        "sources" => {
            page.ordered_ids = Some("source");
            page.markdown(out, &works_used(inp.sources), "docs/sources.md, 1. Sources", &mut no_directive);
            page.ordered_ids = None;
        }
        other => panic!("{MANUAL_DOC}: unknown directive {{{{{other}}}}}"),
    });
    page.link("coupling.html", "the contents");
    page.link(STYLESHEET, "the page's head");
    page.check_links(inp.files);

    let m = &t.model;
    let mut s = String::new();
    writeln!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>{0}: manual</title>\n<link rel=\"stylesheet\" href=\"{STYLESHEET}\"></head><body>\n<div class=\"page\">",
        esc(&m.model_name)
    )
    .unwrap();
    s.push_str("<nav class=\"toc\" aria-label=\"Contents\">\n");
    writeln!(
        s,
        "<p class=\"toc-title\"><a href=\"#top\">{}</a></p>\n<ul>",
        esc(&m.model_name)
    )
    .unwrap();
    let mut open = false;
    for (level, id, text) in &page.headings {
        match level {
            2 => {
                if open {
                    s.push_str("</ul></li>\n");
                    open = false;
                }
                write!(s, "<li><a href=\"#{id}\">{text}</a>").unwrap();
                // A level-3 heading that follows opens a sub-list; otherwise the item closes.
                let next = page.headings.iter().skip_while(|h| &h.1 != id).nth(1);
                if matches!(next, Some((3, _, _))) {
                    s.push_str("\n<ul>\n");
                    open = true;
                } else {
                    s.push_str("</li>\n");
                }
            }
            3 => writeln!(s, "<li><a href=\"#{id}\">{text}</a></li>").unwrap(),
            _ => {}
        }
    }
    if open {
        s.push_str("</ul></li>\n");
    }
    s.push_str("</ul>\n<p class=\"toc-extra\"><a href=\"coupling.html\">Coupling to other models</a></p>\n</nav>\n");
    writeln!(
        s,
        "<main id=\"top\">\n<header>\n<h1>{}</h1>\n<p class=\"lead\">{}</p>\n\
         <p class=\"meta\">FMI 2.0 Co-Simulation · model identifier <code>{}</code> · version {} · \
         GUID <code>{}</code></p>\n</header>",
        esc(&m.model_name),
        esc(&m.description),
        esc(&m.model_identifier),
        esc(&m.version),
        inp.guid
    )
    .unwrap();
    s.push_str(&body);
    s.push_str("</main>\n</div>\n</body></html>\n");
    s
}

fn no_directive(name: &str, _: &mut Page, _: &mut String) {
    panic!("a directive {{{{{name}}}}} outside {MANUAL_DOC}")
}

/// The list of works without those no figure of the model uses (their entry says "no figure of
/// the model uses it"): the FMU's reader needs the works its figures come from. The others keep
/// their numbers.
fn works_used(sources: &str) -> String {
    let lines: Vec<&str> = sources.split_inclusive('\n').collect();
    let mut out = String::new();
    let mut i = 0;
    while i < lines.len() {
        if starts_item(lines[i]).is_some() {
            let end = (i + 1..lines.len())
                .find(|&j| lines[j].trim().is_empty() || starts_item(lines[j]).is_some())
                .unwrap_or(lines.len());
            let item = lines[i..end].concat();
            if !join_lines(&item).contains("no figure of the model uses it") {
                out.push_str(&item);
            }
            i = end;
        } else {
            out.push_str(lines[i]);
            i += 1;
        }
    }
    out
}

/// `Some(n, marker length)` when the line opens a list item: `- ` (n 0) or `12. `.
fn starts_item(line: &str) -> Option<(u32, usize)> {
    if line.starts_with("- ") {
        return Some((0, 2));
    }
    let (n, _) = line.split_once(". ")?;
    n.parse::<u32>().ok().map(|k| (k, n.len() + 2))
}

fn join_lines(text: &str) -> String {
    text.lines().map(str::trim).collect::<Vec<_>>().join(" ")
}
