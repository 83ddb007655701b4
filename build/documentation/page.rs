//! Markdown to HTML for the manual: paragraphs, lists, tables, headings, links and inline
//! emphasis and code, every anchor and link recorded so that the build can check them.

use super::{join_lines, starts_item};
use crate::{esc, Table, Variable};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

/// The page being written: its variables, the anchors it has and the links it makes.
pub(super) struct Page<'a> {
    pub(super) vars: BTreeMap<&'a str, &'a Variable>,
    pub(super) table: &'a Table,
    /// (level, id, text as HTML) of every heading, in order.
    pub(super) headings: Vec<(u8, String, String)>,
    pub(super) ids: BTreeSet<String>,
    /// (target, where the link is).
    pub(super) links: Vec<(String, String)>,
    /// Give the items of numbered lists the id `<prefix>-<n>`.
    pub(super) ordered_ids: Option<&'static str>,
}

pub(super) type Directive<'d> = dyn FnMut(&str, &mut Page, &mut String) + 'd;

impl<'a> Page<'a> {
    pub(super) fn new(table: &'a Table) -> Self {
        let mut page = Page {
            vars: table
                .variable
                .iter()
                .map(|v| (v.name.as_str(), v))
                .collect(),
            table,
            headings: Vec::new(),
            ids: BTreeSet::new(),
            links: Vec::new(),
            ordered_ids: None,
        };
        page.id("top");
        page
    }

    pub(super) fn id(&mut self, id: &str) {
        assert!(
            self.ids.insert(id.to_string()),
            "documentation: the id {id:?} twice"
        );
    }

    pub(super) fn link(&mut self, target: &str, source: &str) {
        self.links.push((target.to_string(), source.to_string()));
    }

    /// Every `#anchor` exists; every relative link names a file of the FMU's documentation/.
    pub(super) fn check_links(&self, files: &[String]) {
        for (target, source) in &self.links {
            if target.starts_with("http://") || target.starts_with("https://") {
                continue;
            }
            let (file, anchor) = target.split_once('#').unwrap_or((target, ""));
            if file.is_empty() {
                assert!(
                    self.ids.contains(anchor),
                    "{source} links to #{anchor}, which documentation/index.html does not have"
                );
            } else {
                assert!(
                    files.iter().any(|f| f == file),
                    "{source} links to {file}, which is not in the FMU's documentation/ (it has {files:?})"
                );
            }
        }
    }

    pub(super) fn heading(&mut self, out: &mut String, level: u8, id: &str, text: &str) {
        self.id(id);
        writeln!(out, "<h{level} id=\"{id}\">{text}</h{level}>").unwrap();
        self.headings
            .push((level, id.to_string(), text.to_string()));
    }

    /// `text`, Markdown of the subset `docs/fmu_manual.md` describes, as HTML into `out`;
    /// `source` names it in messages. A level-1 heading is the document's title and is left
    /// out, and so are HTML comments.
    pub(super) fn markdown(
        &mut self,
        out: &mut String,
        text: &str,
        source: &str,
        directive: &mut Directive,
    ) {
        let text = strip_comments(text, source);
        let lines: Vec<&str> = text.lines().collect();
        let mut i = 0;
        while i < lines.len() {
            let line = lines[i];
            let trimmed = line.trim();
            if trimmed.is_empty() {
                i += 1;
            } else if let Some(lang) = trimmed.strip_prefix("```") {
                let end = (i + 1..lines.len())
                    .find(|&j| lines[j].trim_start().starts_with("```"))
                    .unwrap_or_else(|| panic!("{source}: a code block that does not close"));
                let class = if lang.is_empty() {
                    String::new()
                } else {
                    format!(" class=\"language-{}\"", esc(lang))
                };
                writeln!(
                    out,
                    "<pre><code{class}>{}</code></pre>",
                    esc(&lines[i + 1..end].join("\n"))
                )
                .unwrap();
                i = end + 1;
            } else if line.starts_with('#') {
                let level = line.chars().take_while(|&c| c == '#').count() as u8;
                let rest = line[level as usize..].trim();
                let (title, id) = match rest.rsplit_once("{#") {
                    Some((t, id)) if id.ends_with('}') => {
                        (t.trim(), id.trim_end_matches('}').to_string())
                    }
                    _ => (rest, slug(rest)),
                };
                if level > 1 {
                    let html = self.inline(title, source);
                    self.heading(out, level, &id, &html);
                }
                i += 1;
            } else if trimmed.starts_with("{{") && trimmed.ends_with("}}") {
                directive(trimmed[2..trimmed.len() - 2].trim(), self, out);
                i += 1;
            } else if line.starts_with('|') {
                let end = (i..lines.len())
                    .find(|&j| !lines[j].starts_with('|'))
                    .unwrap_or(lines.len());
                self.table(out, &lines[i..end], source);
                i = end;
            } else if starts_item(line).is_some() {
                let end = (i..lines.len())
                    .find(|&j| lines[j].trim().is_empty())
                    .unwrap_or(lines.len());
                self.list(out, &lines[i..end], source);
                i = end;
            } else {
                let end = (i..lines.len())
                    .find(|&j| {
                        let l = lines[j];
                        l.trim().is_empty()
                            || l.starts_with('#')
                            || l.trim_start().starts_with("```")
                    })
                    .unwrap_or(lines.len());
                writeln!(
                    out,
                    "<p>{}</p>",
                    self.inline(&join_lines(&lines[i..end].join("\n")), source)
                )
                .unwrap();
                i = end;
            }
        }
    }

    pub(super) fn list(&mut self, out: &mut String, lines: &[&str], source: &str) {
        let mut items: Vec<(u32, String)> = Vec::new();
        for line in lines {
            match starts_item(line) {
                Some((n, m)) => items.push((n, line[m..].trim().to_string())),
                None => {
                    let last = items.last_mut().expect("a list starts with a marker");
                    last.1.push(' ');
                    last.1.push_str(line.trim());
                }
            }
        }
        let ordered = items[0].0 > 0;
        let tag = if ordered { "ol" } else { "ul" };
        writeln!(out, "<{tag}>").unwrap();
        for (n, text) in items {
            let html = self.inline(&text, source);
            match (ordered, self.ordered_ids) {
                (true, Some(prefix)) => {
                    let id = format!("{prefix}-{n}");
                    self.id(&id);
                    writeln!(out, "<li value=\"{n}\" id=\"{id}\">{html}</li>").unwrap();
                }
                (true, None) => writeln!(out, "<li value=\"{n}\">{html}</li>").unwrap(),
                _ => writeln!(out, "<li>{html}</li>").unwrap(),
            }
        }
        writeln!(out, "</{tag}>").unwrap();
    }

    pub(super) fn table(&mut self, out: &mut String, lines: &[&str], source: &str) {
        let cells = |l: &str| -> Vec<String> {
            l.trim()
                .trim_start_matches('|')
                .trim_end_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        };
        let header = cells(lines[0]);
        let of_variables = header[0] == "variable";
        out.push_str("<table>\n<tr>");
        for h in &header {
            write!(out, "<th>{}</th>", self.inline(h, source)).unwrap();
        }
        out.push_str("</tr>\n");
        for line in lines
            .iter()
            .skip(1)
            .filter(|l| !l.replace(['|', '-', ':', ' '], "").is_empty())
        {
            out.push_str("<tr>");
            for (k, cell) in cells(line).iter().enumerate() {
                if k == 0 && of_variables {
                    for name in cell.split('`').skip(1).step_by(2) {
                        assert!(
                            self.vars.contains_key(name),
                            "{source}: the table of variables names `{name}`, which modelDescription/variables.toml does not define"
                        );
                    }
                }
                let class = if k == 0 && of_variables {
                    " class=\"name\""
                } else {
                    ""
                };
                write!(out, "<td{class}>{}</td>", self.inline(cell, source)).unwrap();
            }
            out.push_str("</tr>\n");
        }
        out.push_str("</table>\n");
    }

    /// Code spans, `**bold**`, `*italic*` and `[links](target)` as HTML, the rest escaped. A
    /// code span that is a variable's name links to the variable.
    pub(super) fn inline(&mut self, text: &str, source: &str) -> String {
        let mut out = String::new();
        let mut rest = text;
        while let Some(i) = rest.find(['*', '`', '[']) {
            out.push_str(&esc(&rest[..i]));
            let at = &rest[i..];
            if let Some(after) = at.strip_prefix('`') {
                match after.find('`') {
                    Some(j) => {
                        out.push_str(&self.code(&after[..j]));
                        rest = &after[j + 1..];
                    }
                    None => {
                        out.push('`');
                        rest = after;
                    }
                }
            } else if let Some(label_on) = at.strip_prefix('[') {
                // [label](target): the first ']' closes the label and '(' follows it.
                let link = at
                    .find(']')
                    .filter(|&j| at[j + 1..].starts_with('('))
                    .and_then(|j| at[j..].find(')').map(|k| (j, j + k)));
                match link {
                    Some((j, k)) if !at[1..j].contains('[') => {
                        let target = &at[j + 2..k];
                        self.link(target, source);
                        let label = self.inline(&at[1..j], source);
                        write!(out, "<a href=\"{}\">{label}</a>", esc(target)).unwrap();
                        rest = &at[k + 1..];
                    }
                    _ => {
                        out.push('[');
                        rest = label_on;
                    }
                }
            } else {
                let (mark, tag) = if at.starts_with("**") {
                    ("**", "b")
                } else {
                    ("*", "i")
                };
                let after = &at[mark.len()..];
                match after.find(mark).filter(|_| !after.starts_with(' ')) {
                    Some(j) => {
                        let inner = self.inline(&after[..j], source);
                        write!(out, "<{tag}>{inner}</{tag}>").unwrap();
                        rest = &after[j + mark.len()..];
                    }
                    None => {
                        out.push_str(mark);
                        rest = after;
                    }
                }
            }
        }
        out.push_str(&esc(rest));
        out
    }

    pub(super) fn code(&mut self, name: &str) -> String {
        if self.vars.contains_key(name) {
            self.link(&format!("#v-{name}"), "a code span");
            format!(
                "<a class=\"var\" href=\"#v-{0}\"><code>{0}</code></a>",
                esc(name)
            )
        } else {
            format!("<code>{}</code>", esc(name))
        }
    }
}

/// An id from a heading's text: lower case, words joined by hyphens.
pub(super) fn slug(text: &str) -> String {
    let mut s = String::new();
    for c in text.chars() {
        if c.is_ascii_alphanumeric() {
            s.push(c.to_ascii_lowercase());
        } else if !s.ends_with('-') && !s.is_empty() {
            s.push('-');
        }
    }
    s.trim_end_matches('-').to_string()
}

pub(super) fn strip_comments(text: &str, source: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(open) = rest.find("<!--") {
        out.push_str(&rest[..open]);
        let close = rest[open..]
            .find("-->")
            .unwrap_or_else(|| panic!("{source}: an HTML comment that does not close"));
        rest = &rest[open + close + 3..];
    }
    out.push_str(rest);
    out
}
