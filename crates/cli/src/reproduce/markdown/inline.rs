//! Inline Markdown of one block: code spans, `**bold**`, `*italic*` /
//! `_italic_`, `\` escapes, links kept only for in-page anchors, and
//! images shown as their alt text and target; everything else is
//! HTML-escaped.

use crate::report::escape;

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
pub(super) fn link(chars: &[char], start: usize) -> Option<(usize, String, usize)> {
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
