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

use super::html::escape;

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
/// kept for [`inline`] to unescape, a `|` inside a code span does not split).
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

/// Renders the inline Markdown of one block to escaped HTML.
pub fn inline(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::new();
    render_inline(&chars, &mut out);
    out
}

fn is_word(c: Option<&char>) -> bool {
    c.is_some_and(|c| c.is_alphanumeric())
}

fn find(chars: &[char], from: usize, pattern: &[char]) -> Option<usize> {
    (from..=chars.len().checked_sub(pattern.len())?).find(|&k| chars[k..].starts_with(pattern))
}

fn render_inline(chars: &[char], out: &mut String) {
    fn push(out: &mut String, c: char) {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        match c {
            '\\' if chars.get(i + 1).is_some_and(|n| n.is_ascii_punctuation()) => {
                push(out, chars[i + 1]);
                i += 2;
            }
            '`' => {
                let run = chars[i..].iter().take_while(|&&b| b == '`').count();
                let fence = vec!['`'; run];
                match find(chars, i + run, &fence) {
                    Some(end) => {
                        let code: String = chars[i + run..end].iter().collect();
                        out.push_str("<code>");
                        out.push_str(&escape(code.trim()));
                        out.push_str("</code>");
                        i = end + run;
                    }
                    None => {
                        for _ in 0..run {
                            push(out, '`');
                        }
                        i += run;
                    }
                }
            }
            '*' if chars.get(i + 1) == Some(&'*') => {
                match find(chars, i + 2, &['*', '*']).filter(|&end| end > i + 2) {
                    Some(end) => {
                        out.push_str("<strong>");
                        render_inline(&chars[i + 2..end], out);
                        out.push_str("</strong>");
                        i = end + 2;
                    }
                    None => {
                        out.push_str("**");
                        i += 2;
                    }
                }
            }
            '*' | '_' => {
                // Opens only before a non-space, and `_` only at a word start.
                let opens = chars
                    .get(i + 1)
                    .is_some_and(|n| !n.is_whitespace() && *n != c)
                    && (c == '*' || !is_word(i.checked_sub(1).and_then(|p| chars.get(p))));
                let close = opens
                    .then(|| {
                        (i + 2..chars.len()).find(|&k| {
                            chars[k] == c
                                && !chars[k - 1].is_whitespace()
                                && (c == '*' || !is_word(chars.get(k + 1)))
                                && chars.get(k + 1) != Some(&c)
                        })
                    })
                    .flatten();
                match close {
                    Some(end) => {
                        out.push_str("<em>");
                        render_inline(&chars[i + 1..end], out);
                        out.push_str("</em>");
                        i = end + 1;
                    }
                    None => {
                        push(out, c);
                        i += 1;
                    }
                }
            }
            '!' if chars.get(i + 1) == Some(&'[') && link(chars, i + 1).is_some() => {
                // An image inside text: shown like a link to a file.
                i += 1;
            }
            '[' => match link(chars, i) {
                Some((text_end, target, end)) => {
                    let mut text = String::new();
                    render_inline(&chars[i + 1..text_end], &mut text);
                    if let Some(anchor) = target.strip_prefix('#') {
                        out.push_str(&format!(
                            "<a href=\"#{}\">{text}</a>",
                            escape(&anchor.replace(char::is_whitespace, ""))
                        ));
                    } else {
                        let shown: String = chars[i + 1..text_end]
                            .iter()
                            .filter(|&&c| c != '`')
                            .collect();
                        if shown.trim() == target {
                            out.push_str(&format!("<code>{}</code>", escape(&target)));
                        } else if target.is_empty() {
                            out.push_str(&text);
                        } else {
                            out.push_str(&format!("{text} (<code>{}</code>)", escape(&target)));
                        }
                    }
                    i = end;
                }
                None => {
                    push(out, c);
                    i += 1;
                }
            },
            _ => {
                push(out, c);
                i += 1;
            }
        }
    }
}

/// `[text](target)` starting at `start`: (index of `]`, target, index
/// after `)`).  Brackets in the text may nest one level deep.
fn link(chars: &[char], start: usize) -> Option<(usize, String, usize)> {
    let mut depth = 0usize;
    let mut k = start + 1;
    let close = loop {
        match chars.get(k)? {
            '[' => depth += 1,
            ']' if depth == 0 => break k,
            ']' => depth -= 1,
            '\n' if chars.get(k + 1) == Some(&'\n') => return None,
            _ => {}
        }
        k += 1;
    };
    if chars.get(close + 1) != Some(&'(') {
        return None;
    }
    let end = (close + 2..chars.len()).find(|&k| chars[k] == ')')?;
    let target: String = chars[close + 2..end].iter().collect();
    Some((close, target.trim().to_string(), end + 1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Renders with the shallowest heading as `<h1>` and no image hook.
    fn md(text: &str) -> String {
        to_html(text, 1, &mut |_, _| None)
    }

    #[test]
    fn headings_paragraphs_and_a_paragraph_break() {
        let text = "# Title\n\nfirst line\nsecond line\n\nnext paragraph\n#### Four\n####### seven\n#nospace";
        assert_eq!(
            super::to_html(text, 1, &mut |_, _| None),
            "<h1>Title</h1>\n<p>first line\nsecond line</p>\n<p>next paragraph</p>\n\
             <h4>Four</h4>\n<p>####### seven\n#nospace</p>\n"
        );
        // The shallowest heading becomes <h{top}>, the others follow.
        let shifted = |text: &str, top| to_html(text, top, &mut |_, _| None);
        assert_eq!(shifted("## a ##", 4), "<h4>a</h4>\n");
        assert_eq!(shifted("## C#", 3), "<h3>C#</h3>\n");
        assert_eq!(
            shifted("## a\n### b\n##### c", 3),
            "<h3>a</h3>\n<h4>b</h4>\n<h6>c</h6>\n"
        );
        // Never deeper than <h6>; a `#` line in a code block is no heading.
        assert_eq!(
            shifted("```\n# not\n```\n## a\n###### b", 3),
            "<pre><code># not\n</code></pre>\n<h3>a</h3>\n<h6>b</h6>\n"
        );
    }

    #[test]
    fn code_spans_escape_markup_and_keep_markdown_literal() {
        assert_eq!(
            inline("use `a<b && c>d` and `**x**`, then 1 < 2 & \"q\""),
            "use <code>a&lt;b &amp;&amp; c&gt;d</code> and <code>**x**</code>, \
             then 1 &lt; 2 &amp; &quot;q&quot;"
        );
        assert_eq!(inline("``a ` b``"), "<code>a ` b</code>");
        assert_eq!(inline("an `open span"), "an `open span");
    }

    #[test]
    fn bold_italic_and_words_with_underscores() {
        assert_eq!(
            inline("**bold** and *it* and _it_ but observer1_beats_observer2 and 2 * 3 * 4"),
            "<strong>bold</strong> and <em>it</em> and <em>it</em> but \
             observer1_beats_observer2 and 2 * 3 * 4"
        );
        assert_eq!(inline("**unclosed"), "**unclosed");
        assert_eq!(
            inline("**failed**: <x>"),
            "<strong>failed</strong>: &lt;x&gt;"
        );
    }

    #[test]
    fn links_keep_only_in_page_anchors() {
        assert_eq!(
            inline("Files: [`ch2/`](ch2/), numbers in [`ch2/summary.json`](ch2/summary.json)."),
            "Files: <code>ch2/</code>, numbers in <code>ch2/summary.json</code>."
        );
        assert_eq!(
            inline("see [the keys](#summary-keys) and [paper](https://x.org/a?b=1&c)"),
            "see <a href=\"#summary-keys\">the keys</a> and paper \
             (<code>https://x.org/a?b=1&amp;c</code>)"
        );
        assert_eq!(inline("[not a link] (x)"), "[not a link] (x)");
    }

    #[test]
    fn pipe_table_with_alignment_escaped_pipes_and_a_short_row() {
        let text =
            "| name | γ* | note |\n|---|---:|:---:|\n| a<b | 1.5 | x \\| y |\n| short |\n\nafter";
        assert_eq!(
            md(text),
            "<table>\n<thead>\n<tr><th>name</th><th style=\"text-align:right\">γ*</th>\
             <th style=\"text-align:center\">note</th></tr>\n</thead>\n<tbody>\n\
             <tr><td>a&lt;b</td><td style=\"text-align:right\">1.5</td>\
             <td style=\"text-align:center\">x | y</td></tr>\n\
             <tr><td>short</td><td style=\"text-align:right\"></td>\
             <td style=\"text-align:center\"></td></tr>\n</tbody>\n</table>\n<p>after</p>\n"
        );
        // Unescaped bars in a row label: the excess cells rejoin the first.
        assert!(md("| a | b |\n|---|---|\n| min |G_f| here | 1.5 |\n")
            .contains("<tr><td>min |G_f| here</td><td>1.5</td></tr>"));
        // Without a separator row a pipe line is ordinary text.
        assert_eq!(md("| a | b |\nplain"), "<p>| a | b |\nplain</p>\n");
        // A pipe inside a code span does not split the cell.
        assert!(md("| `a|b` |\n|---|\n").contains("<th><code>a|b</code></th>"));
    }

    #[test]
    fn nested_bullet_lists() {
        let text =
            "- one\n- two\n  - two.a `x<y`\n  - two.b\n    - deep\n- three\ncontinued\n\ntext";
        assert_eq!(
            md(text),
            "<ul>\n<li>one</li>\n<li>two\n<ul>\n<li>two.a <code>x&lt;y</code></li>\n\
             <li>two.b\n<ul>\n<li>deep</li>\n</ul>\n</li>\n</ul>\n</li>\n\
             <li>three\ncontinued</li>\n</ul>\n<p>text</p>\n"
        );
        // Over-indented first item: clamped to the outer level.
        assert_eq!(md("    - a\n- b"), "<ul>\n<li>a</li>\n<li>b</li>\n</ul>\n");
    }

    #[test]
    fn fenced_code_is_verbatim_and_escaped() {
        assert_eq!(
            md("```text\nγ* = 1 < 2 **no**\n  | a |\n```\nafter"),
            "<pre><code>γ* = 1 &lt; 2 **no**\n  | a |\n</code></pre>\n<p>after</p>\n"
        );
        // An unclosed fence runs to the end.
        assert_eq!(md("```\nx"), "<pre><code>x\n</code></pre>\n");
    }

    #[test]
    fn a_lone_image_line_goes_to_the_hook_other_images_are_text() {
        let mut asked = Vec::new();
        let html = to_html(
            "intro\n![Fig. 1: a < b](ch2/a.svg)\n![missing](ch2/b.svg)\ntext ![c](ch2/c.svg) end",
            1,
            &mut |target, alt| {
                asked.push((target.to_string(), alt.to_string()));
                (target == "ch2/a.svg").then(|| "<figure>A</figure>".to_string())
            },
        );
        assert_eq!(
            html,
            "<p>intro</p>\n<figure>A</figure>\n<p>missing (<code>ch2/b.svg</code>)\n\
             text c (<code>ch2/c.svg</code>) end</p>\n"
        );
        assert_eq!(
            asked,
            [
                ("ch2/a.svg".to_string(), "Fig. 1: a < b".to_string()),
                ("ch2/b.svg".to_string(), "missing".to_string())
            ]
        );
    }

    #[test]
    fn leading_heading_splits_the_title_off() {
        assert_eq!(
            leading_heading("\n# Chapter 2 — x\n\nbody\n"),
            Some((1, "Chapter 2 — x", "\nbody\n"))
        );
        assert_eq!(leading_heading("body\n# h"), None);
    }

    /// Checks that the tags the renderer emits are properly nested.
    fn balanced(html: &str) -> Result<(), String> {
        const TAGS: &[&str] = &[
            "table", "thead", "tbody", "tr", "th", "td", "ul", "li", "p", "pre", "code", "strong",
            "em", "a", "h1", "h2", "h3", "h4", "h5", "h6",
        ];
        let mut stack: Vec<String> = Vec::new();
        let mut rest = html;
        while let Some(k) = rest.find('<') {
            rest = &rest[k + 1..];
            let end = rest.find('>').ok_or("unterminated tag")?;
            let tag = &rest[..end];
            let (closing, name) = match tag.strip_prefix('/') {
                Some(n) => (true, n),
                None => (false, tag.split(' ').next().unwrap_or("")),
            };
            if !TAGS.contains(&name) {
                return Err(format!("unexpected tag <{tag}>"));
            }
            if closing {
                if stack.pop().as_deref() != Some(name) {
                    return Err(format!("misnested </{name}>"));
                }
            } else {
                stack.push(name.to_string());
            }
            rest = &rest[end + 1..];
        }
        if stack.is_empty() {
            Ok(())
        } else {
            Err(format!("unclosed {stack:?}"))
        }
    }

    #[test]
    fn the_nesting_checker_rejects_bad_html() {
        assert!(balanced("<ul><li>a</li></ul>").is_ok());
        assert!(balanced("<ul><li>a</ul></li>").is_err());
        assert!(balanced("<table><tr>").is_err());
        assert!(balanced("<script>").is_err());
    }

    proptest! {
        #[test]
        fn arbitrary_text_renders_well_nested_html(s in "\\PC{0,200}") {
            let html = md(&s);
            prop_assert!(balanced(&html).is_ok(), "{:?} → {}", s, html);
        }

        #[test]
        fn markdown_like_text_renders_well_nested_html(
            lines in proptest::collection::vec(
                proptest::string::string_regex(
                    "( {0,6}- |#{1,7} |\\| ?|```|)[a-c `*_\\[\\]()#|\\\\:<&-]{0,20}"
                ).expect("regex"),
                0..14,
            )
        ) {
            let text = lines.join("\n");
            let html = md(&text);
            prop_assert!(balanced(&html).is_ok(), "{:?} → {}", text, html);
            prop_assert_eq!(html.matches("<table>").count(), html.matches("</table>").count());
            prop_assert_eq!(html.matches("<ul>").count(), html.matches("</ul>").count());
        }
    }
}
