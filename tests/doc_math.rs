//! Keeps the formulas of the API docs intact: rustdoc reads a doc comment as Markdown before
//! KaTeX sees the `$...$` and `$$...$$` in the page, and Markdown changes TeX silently. This
//! test finds, in the doc comments of `crates/*/src` and `src`, what was seen to break in the
//! rendered pages (headless Chromium with KaTeX 0.16, see CONTRIBUTING.md):
//!
//! - a backslash before ASCII punctuation is a Markdown escape: `\,` `\|` `\!` `\;` `\%`
//!   `\{` reach KaTeX as `,` `|` `!` `;` `%` `{` (write `\\,` and so on); a row break `\\`
//!   becomes `\` (write `\cr`). `\[`, `\]`, `\_`, `\*` are the deliberate escapes;
//! - smart punctuation turns `'` into a quotation mark (write `^\prime`);
//! - `*` and `_` pair into emphasis (write `\*`, and `\_` where two underscores pair, by the
//!   CommonMark flanking rules);
//! - a `$` without its partner in the paragraph.

use std::fs;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries {
        let path = e.expect("readable entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|x| x == "rs") {
            out.push(path);
        }
    }
}

/// The paragraphs of the doc comments of a Rust source: runs of `//!` or `///` lines split at
/// blank lines, list items, headings and table rows (`|...|`), without fenced code; each as its lines
/// with their numbers (1-based).
fn doc_paragraphs(source: &str) -> Vec<Vec<(usize, String)>> {
    let mut paragraphs = Vec::new();
    let mut current: Vec<(usize, String)> = Vec::new();
    let mut fence = false;
    for (n, line) in source.lines().enumerate() {
        let trimmed = line.trim_start();
        let body = trimmed
            .strip_prefix("//!")
            .or_else(|| trimmed.strip_prefix("///"))
            .filter(|_| !trimmed.starts_with("////"));
        let Some(body) = body else {
            paragraphs.extend((!current.is_empty()).then(|| std::mem::take(&mut current)));
            fence = false;
            continue;
        };
        let body = body.strip_prefix(' ').unwrap_or(body);
        let t = body.trim();
        if t.starts_with("```") || t.starts_with("~~~") {
            fence = !fence;
            paragraphs.extend((!current.is_empty()).then(|| std::mem::take(&mut current)));
            continue;
        }
        if fence {
            continue;
        }
        let block_start = t.starts_with('#')
            || (t.starts_with('|') && t.ends_with('|'))
            || t.starts_with("- ")
            || t.starts_with("* ")
            || t.split_once(". ")
                .is_some_and(|(d, _)| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()));
        if t.is_empty() || block_start {
            paragraphs.extend((!current.is_empty()).then(|| std::mem::take(&mut current)));
        }
        if !t.is_empty() {
            current.push((n + 1, body.to_string()));
        }
    }
    paragraphs.extend((!current.is_empty()).then_some(current));
    paragraphs
}

/// Markdown's punctuation for the flanking rules (ASCII punctuation, and Unicode symbols and
/// punctuation approximated as "neither alphanumeric nor white space").
fn punct(c: char) -> bool {
    c.is_ascii_punctuation() || (!c.is_ascii() && !c.is_alphanumeric() && !c.is_whitespace())
}

/// A run of `_` in a paragraph: whether it is inside math and whether it can open or close
/// emphasis (CommonMark 0.31, section 6.2).
struct Underscore {
    line: usize,
    math: bool,
    open: bool,
    close: bool,
}

/// The problems of one paragraph, as `line: message`.
fn check_paragraph(par: &[(usize, String)]) -> Vec<String> {
    let mut problems = Vec::new();
    let mut chars: Vec<(usize, char)> = Vec::new();
    for (n, line) in par {
        chars.extend(line.chars().map(|c| (*n, c)));
        chars.push((*n, '\n'));
    }
    let at = |i: usize| chars.get(i).map_or(' ', |&(_, c)| c);
    let mut underscores = Vec::new();
    let (mut math, mut code) = (None::<usize>, None::<usize>);
    let mut i = 0;
    while i < chars.len() {
        let (line, c) = chars[i];
        if c == '`' && math.is_none() {
            let run = (i..chars.len()).take_while(|&k| at(k) == '`').count();
            code = match code {
                None => Some(run),
                Some(r) if r == run => None,
                other => other,
            };
            i += run;
            continue;
        }
        if code.is_some() {
            i += 1;
            continue;
        }
        if c == '\\' {
            let next = at(i + 1);
            if math.is_some() && next == '\\' && at(i + 2).is_whitespace() {
                problems.push(format!(
                    "{line}: `\\\\` reaches KaTeX as `\\`: write `\\cr`"
                ));
            } else if math.is_some() && next.is_ascii_punctuation() && !"\\[]_*$".contains(next) {
                problems.push(format!(
                    "{line}: Markdown drops the backslash of `\\{next}`: write `\\\\{next}`"
                ));
            }
            i += 2;
            continue;
        }
        if c == '$' {
            let run = if at(i + 1) == '$' { 2 } else { 1 };
            math = match math {
                None => Some(run),
                Some(r) if r == run => None,
                other => other,
            };
            i += run;
            continue;
        }
        if math.is_some() && c == '\'' {
            problems.push(format!(
                "{line}: `'` becomes a quotation mark: write `^\\prime`"
            ));
        }
        if math.is_some() && c == '*' {
            problems.push(format!("{line}: `*` can start emphasis: write `\\*`"));
        }
        if c == '_' {
            let run = (i..chars.len()).take_while(|&k| at(k) == '_').count();
            let prev = if i == 0 { ' ' } else { at(i - 1) };
            let next = at(i + run);
            let left =
                !next.is_whitespace() && (!punct(next) || prev.is_whitespace() || punct(prev));
            let right =
                !prev.is_whitespace() && (!punct(prev) || next.is_whitespace() || punct(next));
            underscores.push(Underscore {
                line,
                math: math.is_some(),
                open: left && (!right || punct(prev)),
                close: right && (!left || punct(next)),
            });
            i += run;
            continue;
        }
        i += 1;
    }
    if math.is_some() {
        problems.push(format!("{}: a `$` without its partner", par[0].0));
    }
    // Pair closers with the nearest opener (the delimiter algorithm without the rule of 3).
    let mut openers: Vec<&Underscore> = Vec::new();
    for u in &underscores {
        if u.close
            && let Some(o) = openers.pop()
        {
            if o.math || u.math {
                problems.push(format!(
                    "{}: `_` here and on line {} pair into emphasis: escape them as `\\_`",
                    o.line, u.line
                ));
            }
            continue;
        }
        if u.open {
            openers.push(u);
        }
    }
    problems
}

fn check_source(text: &str) -> Vec<String> {
    doc_paragraphs(text)
        .iter()
        .flat_map(|p| check_paragraph(p))
        .collect()
}

#[test]
fn doc_comment_formulas_survive_markdown() {
    let root = root();
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    for krate in ["crates/appell/src", "crates/mta-models/src"] {
        rust_files(&root.join(krate), &mut files);
    }
    files.sort();
    assert!(files.len() > 20, "only {} sources found", files.len());
    let mut problems = Vec::new();
    for f in &files {
        let text = fs::read_to_string(f).expect("a readable source");
        let name = f.strip_prefix(&root).unwrap_or(f).display().to_string();
        problems.extend(
            check_source(&text)
                .into_iter()
                .map(|p| format!("{name}:{p}")),
        );
    }
    assert!(
        problems.is_empty(),
        "{} formulas that Markdown changes:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

#[test]
fn the_checker_finds_what_broke_in_the_rendered_pages() {
    // Each of these was seen wrong in the rendered docs before the fix.
    let broken = [
        "/// $h\\,\\mathrm{err}$",
        "/// $\\|k\\|$",
        "/// $$G = \\begin{bmatrix} I \\\\ A \\end{bmatrix}$$",
        "/// $w'(u)$",
        "/// Located time $t^*$ with $g(t^*) = 0$.",
        "/// $[a]_\\times$ with $[a]_\\times b$.",
        "/// $\\mathrm{sc}_i = \\max(|y_{0,i}|)$",
        "/// an odd $ sign",
    ];
    for src in broken {
        assert!(!check_source(src).is_empty(), "not flagged: {src}");
    }
    let fine = [
        "/// $h\\\\,\\mathrm{err}$ and $W_{C,i}$, $W_\\omega$, $a^0_{C_i}$",
        "/// $$G = \\begin{bmatrix} I \\cr A \\end{bmatrix}$$ and $w^\\prime(u)$",
        "/// $t^\\*$ with $g(t^\\*) = 0$; $\\[a\\]\\_\\times$ with $\\[a\\]\\_\\times b$.",
        "/// `format!(\"${x}\")` and snake_case_words outside math",
        "/// ```\n/// let s = \"$\";\n/// ```",
    ];
    for src in fine {
        assert_eq!(check_source(src), Vec::<String>::new(), "flagged: {src}");
    }
}
