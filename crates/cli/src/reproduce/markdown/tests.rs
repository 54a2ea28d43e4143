use super::*;
use proptest::prelude::*;

/// Renders with the shallowest heading as `<h1>` and no image hook.
fn md(text: &str) -> String {
    to_html(text, 1, &mut |_, _| None)
}

#[test]
fn headings_paragraphs_and_a_paragraph_break() {
    let text =
        "# Title\n\nfirst line\nsecond line\n\nnext paragraph\n#### Four\n####### seven\n#nospace";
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
    let text = "- one\n- two\n  - two.a `x<y`\n  - two.b\n    - deep\n- three\ncontinued\n\ntext";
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
