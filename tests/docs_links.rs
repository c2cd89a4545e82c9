//! Keeps the documentation honest: every relative link and image in `README.md`,
//! `CONTRIBUTING.md` and `docs/*.md` points at a file or folder of the repository, and the
//! per-crate copies of the KaTeX header are identical to `docs/katex-header.html`.
//!
//! Links are Markdown inline links `[text](target)` and images `![alt](target)` outside fenced
//! code blocks and inline code. `http://`, `https://` and `mailto:` targets and pure anchors
//! (`#section`) are skipped; an anchor or a title after a relative path is dropped before the
//! path is checked.

use std::fs;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The Markdown files checked.
fn documents() -> Vec<PathBuf> {
    let root = root();
    let mut files = vec![root.join("README.md"), root.join("CONTRIBUTING.md")];
    let mut docs: Vec<PathBuf> = fs::read_dir(root.join("docs"))
        .expect("docs/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

/// Removes inline code spans (`` `...` ``) from one line, so that link syntax in code is not
/// taken for a link.
fn strip_inline_code(line: &str) -> String {
    let mut out = String::with_capacity(line.len());
    let mut in_code = false;
    for c in line.chars() {
        if c == '`' {
            in_code = !in_code;
        } else if !in_code {
            out.push(c);
        }
    }
    out
}

/// The link targets of a Markdown text with their line numbers (1-based), outside fenced code.
fn link_targets(text: &str) -> Vec<(usize, String)> {
    let mut targets = Vec::new();
    let mut fence: Option<&str> = None;
    for (n, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        for marker in ["```", "~~~"] {
            if trimmed.starts_with(marker) {
                match fence {
                    None => fence = Some(marker),
                    Some(m) if m == marker => fence = None,
                    Some(_) => {}
                }
            }
        }
        if fence.is_some() || trimmed.starts_with("```") || trimmed.starts_with("~~~") {
            continue;
        }
        let line = strip_inline_code(line);
        let mut rest = line.as_str();
        while let Some(i) = rest.find("](") {
            let after = &rest[i + 2..];
            // The target ends at the matching `)` (targets may contain balanced parentheses).
            let mut depth = 0usize;
            let mut end = None;
            for (j, c) in after.char_indices() {
                match c {
                    '(' => depth += 1,
                    ')' if depth == 0 => {
                        end = Some(j);
                        break;
                    }
                    ')' => depth -= 1,
                    _ => {}
                }
            }
            let Some(end) = end else { break };
            targets.push((n + 1, after[..end].trim().to_string()));
            rest = &after[end..];
        }
    }
    targets
}

/// The path part of a link target, or `None` for external links and pure anchors.
fn local_path(target: &str) -> Option<&str> {
    let target = target.trim_start_matches('<');
    // `path "title"`: the path is the first word.
    let target = target.split_whitespace().next().unwrap_or("");
    let target = target.trim_end_matches('>');
    let lower = target.to_ascii_lowercase();
    if target.is_empty()
        || target.starts_with('#')
        || lower.starts_with("http://")
        || lower.starts_with("https://")
        || lower.starts_with("mailto:")
    {
        return None;
    }
    let path = target.split(['#', '?']).next().unwrap_or("");
    (!path.is_empty()).then_some(path)
}

fn check_document(doc: &Path, broken: &mut Vec<String>) -> usize {
    let text = fs::read_to_string(doc).unwrap_or_else(|e| panic!("{}: {e}", doc.display()));
    let dir = doc.parent().expect("a file has a folder");
    let mut checked = 0;
    for (line, target) in link_targets(&text) {
        let Some(path) = local_path(&target) else {
            continue;
        };
        checked += 1;
        let resolved = if let Some(abs) = path.strip_prefix('/') {
            root().join(abs)
        } else {
            dir.join(path)
        };
        if !resolved.exists() {
            broken.push(format!(
                "{}:{line}: `{target}` ({} does not exist)",
                doc.strip_prefix(root()).unwrap_or(doc).display(),
                resolved.display()
            ));
        }
    }
    checked
}

#[test]
fn relative_links_point_at_existing_files() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for doc in documents() {
        assert!(doc.exists(), "{} is missing", doc.display());
        checked += check_document(&doc, &mut broken);
    }
    assert!(
        checked > 10,
        "only {checked} links found: is the parser broken?"
    );
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn katex_header_copies_are_identical() {
    let root = root();
    let original = fs::read_to_string(root.join("docs/katex-header.html")).expect("header");
    assert!(original.contains("renderMathInElement"));
    for copy in [
        "crates/appell/katex-header.html",
        "crates/mta-models/katex-header.html",
    ] {
        let text = fs::read_to_string(root.join(copy)).unwrap_or_else(|e| panic!("{copy}: {e}"));
        assert_eq!(text, original, "{copy} differs from docs/katex-header.html");
    }
}

#[test]
fn the_link_parser_finds_what_it_should() {
    let text = "see [a](docs/a.md#x) and ![img](pic.png \"t\"), [web](https://x.y), [s](#top)\n\
                `[not](code.md)`\n```\n[fenced](no.md)\n```\n[f(x)](b(1).md)\n";
    let targets: Vec<String> = link_targets(text).into_iter().map(|(_, t)| t).collect();
    assert_eq!(
        targets,
        [
            "docs/a.md#x",
            "pic.png \"t\"",
            "https://x.y",
            "#top",
            "b(1).md"
        ]
    );
    let local: Vec<&str> = targets.iter().filter_map(|t| local_path(t)).collect();
    assert_eq!(local, ["docs/a.md", "pic.png", "b(1).md"]);
}
