//! `index.html` of the reproduction report: one self-contained page (no
//! external resources, every SVG figure inline, the only links in-page
//! anchors): first the table of every claim (the claims not reproduced
//! first, each with its numbers and the verdict in words), then a table of
//! contents of the experiments and their verdicts, then per experiment its
//! claims, its checks, its summary rendered from
//! Markdown ([`super::markdown`]) and its figures.  A figure the summary
//! shows (a line `![caption](chN/name.svg)`) is inlined at that place with
//! its caption and file name; the figures it does not mention follow under
//! "Figures", so every SVG of the experiment's folder appears exactly once.

use std::fmt::Write as _;

use lpvev_apps::{claim_verdict, Check, Claim};

pub use crate::report::escape;

/// One experiment's section of the page.
pub struct Section {
    /// Command-line name, also the section's anchor (`#ch2`).
    pub name: String,
    /// One-line title.
    pub title: String,
    /// Whether every check holds.
    pub passed: bool,
    /// The checks of the software's guarantees.
    pub checks: Vec<Check>,
    /// The claims with their verdicts.
    pub claims: Vec<Claim>,
    /// The experiment's Markdown summary (without its checks table).
    pub markdown: String,
    /// SVG figures: (file name in the report folder, SVG document).
    pub figures: Vec<(String, String)>,
}

const STYLE: &str = "\
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
h1{border-bottom:2px solid #444;padding-bottom:.2em}
h2{border-bottom:1px solid #bbb;padding-bottom:.2em;margin-top:2.5em}
h3,h4,h5,h6{margin-top:1.6em}
table{border-collapse:collapse;margin:1em 0;font-size:.92em}
td,th{border:1px solid #bbb;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#f0f0f0}
tbody tr:nth-child(even){background:#fafafa}
code,pre{font-family:ui-monospace,'SFMono-Regular',Menlo,Consolas,monospace;font-size:.9em}
code{background:#f3f3f3;padding:0 .2em;border-radius:3px}
pre{background:#f6f6f6;border:1px solid #ddd;padding:.6em;overflow-x:auto}
pre code{background:none;padding:0}
.badge{display:inline-block;min-width:3em;text-align:center;padding:1px 8px;border-radius:4px;color:#fff;font-weight:bold;font-size:.85em;text-decoration:none;white-space:nowrap}
.badge.pass{background:#2e7d32}
.badge.fail{background:#c62828}
.badge.reproduced{background:#2e7d32}
.badge.missed{background:#a14a00}
tr.failed td{background:#fdecea}
tr.missed td{background:#fff4e5}
figure{margin:1.5em 0;text-align:center}
figure svg{max-width:100%;height:auto}
figcaption{font-family:ui-monospace,Menlo,Consolas,monospace;font-size:.85em;color:#555}
.top{font-size:.85em}
";

/// The verdict of checks as a badge that says it: `PASS` or `FAIL` (the
/// colour only repeats the word).
fn badge(passed: bool) -> &'static str {
    if passed {
        "<span class=\"badge pass\">PASS</span>"
    } else {
        "<span class=\"badge fail\">FAIL</span>"
    }
}

/// The verdict of a claim as a badge in words: `reproduced` or `not
/// reproduced`.
fn claim_badge(reproduced: bool) -> String {
    format!(
        "<span class=\"badge {}\">{}</span>",
        if reproduced { "reproduced" } else { "missed" },
        claim_verdict(reproduced)
    )
}

/// The SVG element of an SVG document (its XML prologue dropped), so it
/// can be inlined.
fn svg_element(svg: &str) -> &str {
    svg.find("<svg").map_or(svg, |k| &svg[k..]).trim_end()
}

/// The header of the checks table `ChapterOutput::checks_markdown` writes.
const CHECKS_HEADER: &str = "| check | verdict | evidence |";

/// Drops the checks tables a chapter's Markdown carries (with a heading
/// `Checks` right above): the page shows the same checks, highlighted,
/// at the top of the section.
fn without_checks_tables(markdown: &str) -> String {
    let mut kept: Vec<&str> = Vec::new();
    let mut lines = markdown.lines().peekable();
    let mut in_code = false;
    while let Some(line) = lines.next() {
        let t = line.trim();
        if t.starts_with("```") {
            in_code = !in_code;
        }
        if in_code || t != CHECKS_HEADER {
            kept.push(line);
            continue;
        }
        while lines.peek().is_some_and(|l| l.trim().starts_with('|')) {
            lines.next();
        }
        while kept.last().is_some_and(|l| l.trim().is_empty()) {
            kept.pop();
        }
        if kept.last().is_some_and(|l| {
            l.trim_start().starts_with('#')
                && l.trim_start_matches('#')
                    .trim()
                    .eq_ignore_ascii_case("checks")
        }) {
            kept.pop();
            while kept.last().is_some_and(|l| l.trim().is_empty()) {
                kept.pop();
            }
        }
    }
    let mut text = kept.join("\n");
    text.push('\n');
    text
}

/// Drops the first heading of a section's Markdown when it restates the
/// section's title (it is already the section heading): when it starts
/// with the experiment's name or with the title's lead (`Chapter 2` of
/// `Chapter 2: …`), or equals the title.
fn without_title<'a>(markdown: &'a str, name: &str, title: &str) -> &'a str {
    match super::markdown::leading_heading(markdown) {
        Some((_, heading, rest)) => {
            let h = heading.to_lowercase();
            let chapter = title
                .split([':', '—'])
                .next()
                .unwrap_or("")
                .trim()
                .to_lowercase();
            let restates = h.starts_with(&name.to_lowercase())
                || (!chapter.is_empty() && h.starts_with(&chapter))
                || h == title.to_lowercase();
            if restates {
                rest
            } else {
                markdown
            }
        }
        _ => markdown,
    }
}

/// A claims table, the claims not reproduced first; `experiment` adds a
/// column linking each claim to its experiment's section.
fn claims_table(html: &mut String, claims: &[(&str, &Claim)], experiment: bool) {
    html.push_str("<table class=\"claims\">\n<thead>\n<tr>");
    if experiment {
        html.push_str("<th>experiment</th>");
    }
    html.push_str(
        "<th>claim</th><th>verdict</th><th>numbers</th><th>id</th></tr>\n</thead>\n<tbody>\n",
    );
    // The claims not reproduced first, each group in its original order.
    let mut rows: Vec<&(&str, &Claim)> = claims.iter().filter(|(_, c)| !c.reproduced).collect();
    rows.extend(claims.iter().filter(|(_, c)| c.reproduced));
    for (name, c) in rows {
        let row = if c.reproduced {
            ""
        } else {
            " class=\"missed\""
        };
        let verdict = claim_badge(c.reproduced);
        let _ = write!(html, "<tr{row}>");
        if experiment {
            let id = escape(name);
            let _ = write!(html, "<td><a href=\"#{id}\"><code>{id}</code></a></td>");
        }
        let _ = writeln!(
            html,
            "<td>{}</td><td>{verdict}</td><td>{}</td><td><code>{}</code></td></tr>",
            escape(&c.claim),
            escape(&c.numbers),
            escape(&c.id)
        );
    }
    html.push_str("</tbody>\n</table>\n");
}

/// The page: header with `version` and `notes` (e.g. the run options),
/// the claims of every experiment, the table of contents, then one section
/// per experiment.
pub fn page(version: &str, notes: &str, sections: &[Section]) -> String {
    let all = sections.iter().all(|s| s.passed);
    let mut html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"generator\" content=\"lpvev\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>lpvev reproduction report</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n\
         <h1 id=\"top\">lpvev reproduction report</h1>\n\
         <p>lpvev {}{}. Checks: {} ({} of {} experiments hold every check).</p>\n",
        escape(version),
        if notes.is_empty() {
            String::new()
        } else {
            format!(", {}", escape(notes))
        },
        badge(all),
        sections.iter().filter(|s| s.passed).count(),
        sections.len()
    );
    let claims: Vec<(&str, &Claim)> = sections
        .iter()
        .flat_map(|s| s.claims.iter().map(move |c| (s.name.as_str(), c)))
        .collect();
    if !claims.is_empty() {
        let missed = claims.iter().filter(|(_, c)| !c.reproduced).count();
        let _ = writeln!(
            html,
            "<h2 id=\"claims\">Claims</h2>\n<p>The book's comparative claims and the project's acceptance \
             targets, tested on the simulator: {} of {} reproduced, {missed} not reproduced (listed first). \
             A claim not reproduced is a finding; the verdict above is the checks'.</p>",
            claims.len() - missed,
            claims.len()
        );
        claims_table(&mut html, &claims, true);
    }
    html.push_str(
        "<h2>Contents</h2>\n<table class=\"toc\">\n<thead>\n<tr><th>experiment</th><th>title</th>\
         <th>claims reproduced</th><th>checks</th><th>verdict</th></tr>\n</thead>\n<tbody>\n",
    );
    for s in sections {
        let id = escape(&s.name);
        let _ = writeln!(
            html,
            "<tr><td><a href=\"#{id}\"><code>{id}</code></a></td><td>{}</td><td>{} / {}</td><td>{} / {}</td>\
             <td><a href=\"#{id}\">{}</a></td></tr>",
            escape(&s.title),
            s.claims.iter().filter(|c| c.reproduced).count(),
            s.claims.len(),
            s.checks.iter().filter(|c| c.passed).count(),
            s.checks.len(),
            badge(s.passed)
        );
    }
    html.push_str("</tbody>\n</table>\n");
    for s in sections {
        section(&mut html, s);
    }
    html.push_str("</body>\n</html>\n");
    html
}

/// An inline SVG figure captioned with its `caption` (may be empty) and
/// file name; its anchor is `fig-` and the file name.
fn figure(name: &str, svg: &str, caption: &str) -> String {
    let caption = if caption.is_empty() {
        String::new()
    } else {
        format!("{} — ", super::markdown::inline(caption))
    };
    format!(
        "<figure id=\"fig-{}\">\n{}\n<figcaption>{caption}<code>{}</code></figcaption>\n</figure>\n",
        escape(&name.replace(|c: char| !c.is_ascii_alphanumeric(), "-")),
        svg_element(svg),
        escape(name)
    )
}

fn section(html: &mut String, s: &Section) {
    let id = escape(&s.name);
    let _ = writeln!(
        html,
        "<section id=\"{id}\">\n<h2>{id} — {} {}</h2>\n<p class=\"top\"><a href=\"#top\">↑ contents</a></p>",
        escape(&s.title),
        badge(s.passed)
    );
    if !s.claims.is_empty() {
        html.push_str("<h3>Claims</h3>\n");
        let claims: Vec<(&str, &Claim)> = s.claims.iter().map(|c| (s.name.as_str(), c)).collect();
        claims_table(html, &claims, false);
    }
    let _ = writeln!(html, "<h3>Checks</h3>");
    if s.checks.is_empty() {
        html.push_str("<p>No checks recorded.</p>\n");
    } else {
        html.push_str(
            "<table class=\"checks\">\n<thead>\n<tr><th>check</th><th>verdict</th><th>detail</th></tr>\n\
             </thead>\n<tbody>\n",
        );
        for c in &s.checks {
            let row = if c.passed { "" } else { " class=\"failed\"" };
            let verdict = badge(c.passed);
            let _ = writeln!(
                html,
                "<tr{row}><td><code>{}</code></td><td>{verdict}</td><td>{}</td></tr>",
                escape(&c.name),
                escape(&c.detail)
            );
        }
        html.push_str("</tbody>\n</table>\n");
    }
    html.push_str("<h3>Summary</h3>\n");
    let mut shown = vec![false; s.figures.len()];
    let mut hook = |target: &str, alt: &str| {
        let k = s.figures.iter().position(|(name, _)| name == target)?;
        shown[k] = true;
        Some(figure(&s.figures[k].0, &s.figures[k].1, alt))
    };
    let markdown = without_checks_tables(&s.markdown);
    html.push_str(&super::markdown::to_html(
        without_title(&markdown, &s.name, &s.title),
        4,
        &mut hook,
    ));
    if shown.iter().any(|&done| !done) {
        html.push_str("<h3>Figures</h3>\n");
    }
    for ((name, svg), done) in s.figures.iter().zip(&shown) {
        if !done {
            html.push_str(&figure(name, svg, ""));
        }
    }
    html.push_str("</section>\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(name: &str, passed: bool) -> Check {
        Check {
            name: name.into(),
            passed,
            detail: "1 < 2 & 3".into(),
        }
    }

    fn claim(id: &str, reproduced: bool) -> Claim {
        Claim {
            id: id.into(),
            claim: format!("{id} holds <b>"),
            numbers: "2 > 1".into(),
            reproduced,
        }
    }

    #[test]
    fn page_has_a_badge_per_experiment_linked_to_its_section() {
        let sections = [
            Section {
                name: "ch2".into(),
                title: "Chapter 2: an observer".into(),
                passed: false,
                checks: vec![check("a", true), check("b", false)],
                claims: vec![claim("ch2.kept", true), claim("ch2.missed", false)],
                markdown: "# Chapter 2 — an observer (Tables 2.1, 2.2)\n\nText *here*.\n\n\
                           ## Part\n\n![Test 1 & more](ch2/b.svg)\n"
                    .into(),
                figures: vec![
                    (
                        "ch2/a.svg".into(),
                        "<?xml version=\"1.0\"?>\n<svg width=\"10\"><rect/></svg>\n".into(),
                    ),
                    ("ch2/b.svg".into(), "<svg width=\"20\"></svg>".into()),
                ],
            },
            Section {
                name: "sdplib".into(),
                title: "SDPLIB".into(),
                passed: true,
                checks: vec![check("truss1", true)],
                claims: Vec::new(),
                markdown: "## Table\n".into(),
                figures: Vec::new(),
            },
        ];
        let html = page("0.1.0", "quick", &sections);
        assert!(html.contains("<a href=\"#ch2\"><span class=\"badge fail\">FAIL</span></a>"));
        assert!(html.contains("<a href=\"#sdplib\"><span class=\"badge pass\">PASS</span></a>"));
        assert!(html.contains("<section id=\"ch2\">") && html.contains("<section id=\"sdplib\">"));
        assert!(html.contains("<tr class=\"failed\"><td><code>b</code></td>"));
        assert!(html.contains("1 &lt; 2 &amp; 3"));
        // The figure the summary shows is inlined there, the other one
        // under "Figures"; each exactly once, captioned with its file name.
        let b = html.find("<svg width=\"20\">").expect("figure b");
        let figures = html.find("<h3>Figures</h3>").expect("figures heading");
        let a = html.find("<svg width=\"10\">").expect("figure a");
        assert!(b < figures && figures < a, "{html}");
        assert_eq!(html.matches("<svg").count(), 2);
        assert!(html.contains(
            "<figure id=\"fig-ch2-a-svg\">\n<svg width=\"10\"><rect/></svg>\n\
             <figcaption><code>ch2/a.svg</code></figcaption>"
        ));
        assert!(html.contains("<figcaption>Test 1 &amp; more — <code>ch2/b.svg</code>"));
        assert!(!html.contains("<?xml"));
        assert!(html.contains("<h4>Part</h4>"), "{html}");
        // The chapter heading restating the title is dropped, the rest kept.
        assert!(!html.contains("Tables 2.1, 2.2"), "{html}");
        assert!(html.contains("<p>Text <em>here</em>.</p>"));
        assert!(html.contains("<h4>Table</h4>"));
        assert!(!html.contains("<h3>Figures</h3>\n</section>"));
        assert!(html.contains("lpvev 0.1.0, quick"));
        // The claims table comes first, the claim not reproduced on top, the
        // verdict in words; each experiment's section repeats its claims.
        let top = html.find("<h2 id=\"claims\">").expect("claims heading");
        let contents = html.find("<h2>Contents</h2>").expect("contents");
        let section = html.find("<section id=\"ch2\">").expect("ch2 section");
        assert!(top < contents && contents < section, "{html}");
        let missed = html.find("<code>ch2.missed</code>").expect("missed claim");
        let kept = html.find("<code>ch2.kept</code>").expect("kept claim");
        assert!(top < missed && missed < kept && kept < contents, "{html}");
        assert!(html.contains(
            "<tr class=\"missed\"><td><a href=\"#ch2\"><code>ch2</code></a></td>\
             <td>ch2.missed holds &lt;b&gt;</td><td><span class=\"badge missed\">not reproduced</span></td>\
             <td>2 &gt; 1</td><td><code>ch2.missed</code></td></tr>"
        ), "{html}");
        assert!(html.contains("<span class=\"badge reproduced\">reproduced</span>"));
        // Every check's verdict is a badge with its word.
        assert!(html.contains(
            "<tr class=\"failed\"><td><code>b</code></td><td><span class=\"badge fail\">FAIL</span></td>"
        ));
        assert!(
            html.contains("<td><code>a</code></td><td><span class=\"badge pass\">PASS</span></td>")
        );
        assert!(!html.contains("class=\"badge pass\"></span>"));
        assert!(html.contains("1 of 2 reproduced, 1 not reproduced"));
        assert_eq!(html.matches("<code>ch2.missed</code>").count(), 2);
        assert!(html.contains("<td>1 / 2</td><td>1 / 2</td>"), "{html}");
    }

    /// The WCAG contrast ratio of white text on the colour `#rrggbb`.
    fn contrast_with_white(hex: &str) -> f64 {
        let channel = |k: usize| {
            let c = u8::from_str_radix(&hex[k..k + 2], 16).unwrap() as f64 / 255.0;
            if c <= 0.03928 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }
        };
        let l = 0.2126 * channel(0) + 0.7152 * channel(2) + 0.0722 * channel(4);
        1.05 / (l + 0.05)
    }

    #[test]
    fn every_badge_says_its_verdict_in_white_on_a_dark_enough_colour() {
        assert!(badge(true).contains(">PASS<") && badge(false).contains(">FAIL<"));
        assert!(claim_badge(true).contains(">reproduced<"));
        assert!(claim_badge(false).contains(">not reproduced<"));
        assert!(STYLE.contains(".badge{") && STYLE.contains("color:#fff"));
        for class in ["pass", "fail", "reproduced", "missed"] {
            let rule = format!(".badge.{class}{{background:#");
            let at = STYLE.find(&rule).expect(&rule) + rule.len();
            let ratio = contrast_with_white(&STYLE[at..at + 6]);
            // WCAG AA for normal text.
            assert!(ratio >= 4.5, "{class}: contrast {ratio:.2}");
        }
    }

    #[test]
    fn a_page_without_claims_has_no_claims_table() {
        let sections = [Section {
            name: "sdplib".into(),
            title: "SDPLIB".into(),
            passed: true,
            checks: vec![check("truss1", true)],
            claims: Vec::new(),
            markdown: String::new(),
            figures: Vec::new(),
        }];
        let html = page("0.1.0", "", &sections);
        assert!(!html.contains("id=\"claims\"") && !html.contains("<h3>Claims</h3>"));
    }

    #[test]
    fn checks_tables_of_the_markdown_are_dropped_with_their_heading() {
        let md = "intro\n\n## Checks\n\n| check | verdict | evidence |\n|---|---|---|\n\
                  | a | pass | 1 < 2 |\n\nafter\n\n| check | verdict | evidence |\n|---|---|---|\n\
                  | b | FAIL | x |\n```\n| check | verdict | evidence |\n```\n";
        assert_eq!(
            without_checks_tables(md),
            "intro\n\nafter\n```\n| check | verdict | evidence |\n```\n"
        );
        // Other tables and headings stay.
        let other = "## Results\n\n| check | value |\n|---|---|\n| a | 1 |\n";
        assert_eq!(without_checks_tables(other), other);
    }

    #[test]
    fn a_first_heading_that_is_not_the_title_stays() {
        assert_eq!(
            without_title("# Results\n\nx", "ch1", "Chapter 1: designs"),
            "# Results\n\nx"
        );
        assert_eq!(
            without_title("# ch1 — Chapter 1: designs\nx", "ch1", "Chapter 1: designs"),
            "x"
        );
        assert_eq!(
            without_title("x\n# Chapter 1", "ch1", "Chapter 1: d"),
            "x\n# Chapter 1"
        );
    }
}
