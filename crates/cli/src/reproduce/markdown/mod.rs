//! A small, dependency-free Markdown → HTML renderer for the subset the
//! reproduction summaries use:
//!
//! - ATX headings `#` … `######`, shifted so that the shallowest heading of
//!   the text becomes `<h{top}>` (a summary then nests under the report's
//!   section heading whichever level its authors started at);
//! - paragraphs (consecutive non-blank lines; a blank line ends them);
//! - pipe tables with a header separator row (`|---|---:|:---:|` sets the
//!   column alignment; `\|` is a literal pipe inside a cell, and so is a
//!   `|` inside a code span; a row with too few cells is padded with empty
//!   ones; a row with too many — an unescaped `|x|` in its text — has its
//!   leading cells joined back with `|` into the first one, where such
//!   absolute-value bars occur in the summaries' row labels);
//! - `-` / `*` bullet lists, nested by two spaces of indentation per level;
//! - fenced code blocks (```` ``` ````), rendered verbatim in `<pre>`;
//! - a line holding only an image `![alt](target)`: the caller's `image`
//!   hook may replace it by a block of its own (the report inlines the SVG
//!   figure there); otherwise, like an image inside text, it is shown as
//!   its alt text and target;
//! - inline `code`, `**bold**`, `*italic*` / `_italic_` (an `_` inside a
//!   word, as in `observer1_beats_observer2`, stays literal), `\` escapes,
//!   and links `[text](target)`.
//!
//! The output must stay a self-contained page, so a link is kept only when
//! its target is an in-page anchor (`#…`); any other target (a file of the
//! report folder such as `ch2/summary.json`, or a web address) is rendered
//! as text, with the target as code when it differs from the text.
//! Everything else is HTML-escaped, so no input can inject markup (only
//! the `image` hook's own HTML is inserted as it is).

mod inline;
#[cfg(test)]
mod tests;

use crate::report::escape;

pub use inline::inline;
use inline::link;

/// Renders `md` to an HTML fragment.  The shallowest heading level of `md`
/// becomes `<h{top}>` (deeper ones follow, at most `<h6>`).  `image(target,
/// alt)` is asked for the HTML of each line that holds only an image;
/// `None` renders the image as text.
pub fn to_html(
    md: &str,
    top: usize,
    image: &mut dyn FnMut(&str, &str) -> Option<String>,
) -> String {
    let lines: Vec<&str> = md.lines().collect();
    let shallowest = shallowest_heading(&lines).unwrap_or(1);
    let level_of = |level: usize| (level + top.max(1)).saturating_sub(shallowest).clamp(1, 6);
    let mut out = String::new();
    let mut paragraph: Vec<&str> = Vec::new();
    let mut list = List::default();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        let trimmed = line.trim();
        if trimmed.is_empty() {
            flush_paragraph(&mut out, &mut paragraph);
            list.close_all(&mut out);
            i += 1;
            continue;
        }
        if let Some(fence) = fence_of(trimmed) {
            flush_paragraph(&mut out, &mut paragraph);
            list.close_all(&mut out);
            i += 1;
            let mut code = String::new();
            while i < lines.len() && !lines[i].trim_start().starts_with(fence) {
                code.push_str(lines[i]);
                code.push('\n');
                i += 1;
            }
            i += 1; // the closing fence (or the end of the text)
            out.push_str("<pre><code>");
            out.push_str(&escape(&code));
            out.push_str("</code></pre>\n");
            continue;
        }
        if let Some((level, text)) = heading(trimmed) {
            flush_paragraph(&mut out, &mut paragraph);
            list.close_all(&mut out);
            let h = level_of(level);
            out.push_str(&format!("<h{h}>{}</h{h}>\n", inline(text)));
            i += 1;
            continue;
        }
        if let Some((alt, target)) = lone_image(trimmed) {
            if let Some(block) = image(&target, &alt) {
                flush_paragraph(&mut out, &mut paragraph);
                list.close_all(&mut out);
                out.push_str(&block);
                if !block.ends_with('\n') {
                    out.push('\n');
                }
                i += 1;
                continue;
            }
        }
        if trimmed.starts_with('|') && i + 1 < lines.len() {
            if let Some(align) = separator(lines[i + 1]) {
                flush_paragraph(&mut out, &mut paragraph);
                list.close_all(&mut out);
                let mut rows = vec![cells(trimmed)];
                let columns = rows[0].len().max(align.len());
                i += 2;
                while i < lines.len() && lines[i].trim().starts_with('|') {
                    let mut row = cells(lines[i].trim());
                    if row.len() > columns {
                        let first = row.drain(..=row.len() - columns).collect::<Vec<_>>();
                        row.insert(0, first.join("|"));
                        row[0] = row[0].trim().to_string();
                    }
                    rows.push(row);
                    i += 1;
                }
                table(&mut out, &rows, &align);
                continue;
            }
        }
        if let Some((depth, text)) = bullet(line) {
            flush_paragraph(&mut out, &mut paragraph);
            list.item(&mut out, depth, text);
            i += 1;
            continue;
        }
        if list.is_open() {
            // A continuation line of the current item.
            list.continue_item(trimmed);
        } else {
            paragraph.push(trimmed);
        }
        i += 1;
    }
    flush_paragraph(&mut out, &mut paragraph);
    list.close_all(&mut out);
    out
}

/// The shallowest heading level outside code blocks.
fn shallowest_heading(lines: &[&str]) -> Option<usize> {
    let mut fence: Option<&str> = None;
    let mut shallowest: Option<usize> = None;
    for line in lines {
        let t = line.trim();
        match fence {
            Some(f) if t.starts_with(f) => fence = None,
            Some(_) => {}
            None => {
                if let Some(f) = fence_of(t) {
                    fence = Some(f);
                } else if let Some((level, _)) = heading(t) {
                    shallowest = Some(shallowest.map_or(level, |s: usize| s.min(level)));
                }
            }
        }
    }
    shallowest
}

/// A line that is exactly `![alt](target)`: (alt, target).
fn lone_image(trimmed: &str) -> Option<(String, String)> {
    let chars: Vec<char> = trimmed.strip_prefix('!')?.chars().collect();
    if chars.first() != Some(&'[') {
        return None;
    }
    let (close, target, end) = link(&chars, 0)?;
    (end == chars.len()).then(|| (chars[1..close].iter().collect(), target))
}

/// The first ATX heading of `md` when it is the first non-blank line:
/// (level, text), with the rest of the document after it.
pub fn leading_heading(md: &str) -> Option<(usize, &str, &str)> {
    let start = md.len() - md.trim_start().len();
    let rest = &md[start..];
    let (first, after) = rest.split_once('\n').unwrap_or((rest, ""));
    heading(first.trim()).map(|(level, text)| (level, text, after))
}

/// The opening fence of a code block (```` ``` ```` or `~~~`).
fn fence_of(trimmed: &str) -> Option<&'static str> {
    if trimmed.starts_with("```") {
        Some("```")
    } else if trimmed.starts_with("~~~") {
        Some("~~~")
    } else {
        None
    }
}

/// `# text` … `###### text`: (level, text).
fn heading(trimmed: &str) -> Option<(usize, &str)> {
    let level = trimmed.bytes().take_while(|&b| b == b'#').count();
    if !(1..=6).contains(&level) {
        return None;
    }
    let rest = &trimmed[level..];
    if rest.is_empty() {
        return Some((level, ""));
    }
    if !rest.starts_with(' ') && !rest.starts_with('\t') {
        return None;
    }
    let text = rest.trim();
    // A closing sequence of `#` counts only after a space (`# C#` keeps it).
    let stripped = text.trim_end_matches('#');
    Some((
        level,
        if stripped.is_empty() || stripped.ends_with(' ') {
            stripped.trim_end()
        } else {
            text
        },
    ))
}

/// A bullet line `- item` / `* item` indented by 2·depth spaces.
fn bullet(line: &str) -> Option<(usize, &str)> {
    let spaces = line.len() - line.trim_start_matches(' ').len();
    let rest = &line[spaces..];
    let text = rest
        .strip_prefix("- ")
        .or_else(|| rest.strip_prefix("* "))
        .or_else(|| (rest == "-" || rest == "*").then_some(""))?;
    Some((spaces / 2, text.trim()))
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Align {
    None,
    Left,
    Right,
    Center,
}

/// A table separator row (`|---|:---:|---:|`): the column alignments.
fn separator(line: &str) -> Option<Vec<Align>> {
    let t = line.trim();
    if !t.starts_with('|') || !t.contains('-') {
        return None;
    }
    cells(t)
        .iter()
        .map(|c| {
            let c = c.trim();
            let core = c.trim_start_matches(':').trim_end_matches(':');
            if core.is_empty() || !core.bytes().all(|b| b == b'-') {
                return None;
            }
            Some(match (c.starts_with(':'), c.ends_with(':')) {
                (true, true) => Align::Center,
                (true, false) => Align::Left,
                (false, true) => Align::Right,
                (false, false) => Align::None,
            })
        })
        .collect()
}

/// The cells of a table row `| a | b \| c |` (raw Markdown, untrimmed; `\|`
/// kept for [`inline()`] to unescape, a `|` inside a code span does not split).
fn cells(row: &str) -> Vec<String> {
    let body = row.strip_prefix('|').unwrap_or(row);
    let mut cells = Vec::new();
    let mut cell = String::new();
    let mut in_code = false;
    let mut chars = body.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                cell.push_str("\\|");
                chars.next();
            }
            '`' => {
                in_code = !in_code;
                cell.push(c);
            }
            '|' if !in_code => cells.push(std::mem::take(&mut cell)),
            _ => cell.push(c),
        }
    }
    if !cell.trim().is_empty() || cells.is_empty() {
        cells.push(cell);
    }
    cells
}

fn table(out: &mut String, rows: &[Vec<String>], align: &[Align]) {
    let columns = rows.first().map_or(0, Vec::len).max(align.len());
    out.push_str("<table>\n");
    for (r, row) in rows.iter().enumerate() {
        if r == 0 {
            out.push_str("<thead>\n");
        } else if r == 1 {
            out.push_str("<tbody>\n");
        }
        out.push_str("<tr>");
        let tag = if r == 0 { "th" } else { "td" };
        for k in 0..columns.max(row.len()) {
            let style = match align.get(k).copied().unwrap_or(Align::None) {
                Align::None => "",
                Align::Left => " style=\"text-align:left\"",
                Align::Right => " style=\"text-align:right\"",
                Align::Center => " style=\"text-align:center\"",
            };
            let text = row.get(k).map_or(String::new(), |c| inline(c.trim()));
            out.push_str(&format!("<{tag}{style}>{text}</{tag}>"));
        }
        out.push_str("</tr>\n");
        if r == 0 {
            out.push_str("</thead>\n");
        }
    }
    if rows.len() > 1 {
        out.push_str("</tbody>\n");
    }
    out.push_str("</table>\n");
}

fn flush_paragraph(out: &mut String, paragraph: &mut Vec<&str>) {
    if paragraph.is_empty() {
        return;
    }
    out.push_str("<p>");
    out.push_str(&inline(&paragraph.join("\n")));
    out.push_str("</p>\n");
    paragraph.clear();
}

/// The open bullet lists: one entry per nesting level, holding the raw
/// text of its current item (rendered when the item closes).
#[derive(Default)]
struct List {
    items: Vec<String>,
}

impl List {
    fn is_open(&self) -> bool {
        !self.items.is_empty()
    }

    /// Writes the text of the innermost open item (once).
    fn write_text(&mut self, out: &mut String) {
        if let Some(text) = self.items.last_mut() {
            out.push_str(&inline(text));
            text.clear();
        }
    }

    fn item(&mut self, out: &mut String, depth: usize, text: &str) {
        // A level can only open inside an item of the level above it.
        let depth = depth.min(self.items.len());
        if depth == self.items.len() {
            self.write_text(out);
            out.push_str(if depth == 0 {
                "<ul>\n<li>"
            } else {
                "\n<ul>\n<li>"
            });
            self.items.push(text.to_string());
            return;
        }
        while self.items.len() > depth + 1 {
            self.write_text(out);
            out.push_str("</li>\n</ul>\n");
            self.items.pop();
        }
        self.write_text(out);
        out.push_str("</li>\n<li>");
        if let Some(last) = self.items.last_mut() {
            *last = text.to_string();
        }
    }

    fn continue_item(&mut self, text: &str) {
        if let Some(last) = self.items.last_mut() {
            if !last.is_empty() {
                last.push('\n');
            }
            last.push_str(text);
        }
    }

    fn close_all(&mut self, out: &mut String) {
        while self.is_open() {
            self.write_text(out);
            out.push_str("</li>\n</ul>\n");
            self.items.pop();
        }
    }
}
