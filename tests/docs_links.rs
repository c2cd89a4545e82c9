//! Keeps the documentation honest: every relative link and image in `README.md`,
//! `CONTRIBUTING.md` and `docs/*.md` points at a file or folder of the repository, every
//! anchor (`#section`, alone or after a path to a Markdown file) at a heading of that
//! document, and the per-crate copies of the KaTeX header and of the licence files are
//! identical to the originals.
//!
//! Links are Markdown inline links `[text](target)` and images `![alt](target)` outside fenced
//! code blocks and inline code. `http://`, `https://` and `mailto:` targets are skipped; a
//! title after a path is dropped. Anchors follow GitHub's rule for headings: lower case,
//! spaces to `-`, punctuation other than `-` and `_` dropped, `-1`, `-2`, ... for repeats.

use std::collections::HashSet;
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

/// The path and the anchor of a link target, or `None` for external links. The path is empty
/// for a pure anchor (`#section`).
fn local_target(target: &str) -> Option<(&str, Option<&str>)> {
    let target = target.trim_start_matches('<');
    // `path "title"`: the path is the first word.
    let target = target.split_whitespace().next().unwrap_or("");
    let target = target.trim_end_matches('>');
    let lower = target.to_ascii_lowercase();
    if target.is_empty()
        || lower.starts_with("http://")
        || lower.starts_with("https://")
        || lower.starts_with("mailto:")
    {
        return None;
    }
    let (path, anchor) = match target.split_once('#') {
        Some((p, a)) => (p, Some(a)),
        None => (target, None),
    };
    Some((path.split('?').next().unwrap_or(""), anchor))
}

/// The path part of a link target, or `None` for external links and pure anchors.
fn local_path(target: &str) -> Option<&str> {
    local_target(target)
        .map(|(p, _)| p)
        .filter(|p| !p.is_empty())
}

/// The anchors GitHub gives the headings (`#` to `######` outside fenced code) of a Markdown
/// text.
fn heading_anchors(text: &str) -> HashSet<String> {
    let mut anchors = HashSet::new();
    let mut fence = false;
    for line in text.lines() {
        let trimmed = line.trim_start();
        if trimmed.starts_with("```") || trimmed.starts_with("~~~") {
            fence = !fence;
            continue;
        }
        let hashes = trimmed.chars().take_while(|&c| c == '#').count();
        if fence || !(1..=6).contains(&hashes) || !trimmed[hashes..].starts_with(' ') {
            continue;
        }
        let slug: String = trimmed[hashes..]
            .trim()
            .to_lowercase()
            .chars()
            .filter_map(|c| match c {
                ' ' => Some('-'),
                '-' | '_' => Some(c),
                c if c.is_alphanumeric() => Some(c),
                _ => None,
            })
            .collect();
        let mut anchor = slug.clone();
        let mut n = 0;
        while anchors.contains(&anchor) {
            n += 1;
            anchor = format!("{slug}-{n}");
        }
        anchors.insert(anchor);
    }
    anchors
}

fn check_document(doc: &Path, broken: &mut Vec<String>) -> usize {
    let text = fs::read_to_string(doc).unwrap_or_else(|e| panic!("{}: {e}", doc.display()));
    let dir = doc.parent().expect("a file has a folder");
    let name = doc
        .strip_prefix(root())
        .unwrap_or(doc)
        .display()
        .to_string();
    let mut checked = 0;
    for (line, target) in link_targets(&text) {
        let Some((path, anchor)) = local_target(&target) else {
            continue;
        };
        checked += 1;
        let resolved = if path.is_empty() {
            doc.to_path_buf()
        } else if let Some(abs) = path.strip_prefix('/') {
            root().join(abs)
        } else {
            dir.join(path)
        };
        if !resolved.exists() {
            broken.push(format!(
                "{name}:{line}: `{target}` ({} does not exist)",
                resolved.display()
            ));
            continue;
        }
        let Some(anchor) = anchor else { continue };
        if resolved.extension().is_some_and(|e| e == "md") {
            let linked = fs::read_to_string(&resolved).expect("a readable Markdown file");
            if !heading_anchors(&linked).contains(anchor) {
                broken.push(format!(
                    "{name}:{line}: `{target}` (no heading of {} has the anchor #{anchor})",
                    resolved.display()
                ));
            }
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

/// Each published crate carries the licence texts (cargo packages only files inside a crate).
#[test]
fn licence_copies_are_identical() {
    let root = root();
    for licence in ["LICENSE-MIT", "LICENSE-APACHE"] {
        let original = fs::read_to_string(root.join(licence)).expect("a licence at the root");
        for krate in ["crates/appell", "crates/mta-models"] {
            let copy = format!("{krate}/{licence}");
            let text =
                fs::read_to_string(root.join(&copy)).unwrap_or_else(|e| panic!("{copy}: {e}"));
            assert_eq!(text, original, "{copy} differs from {licence}");
        }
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
    assert_eq!(local_target("#top"), Some(("", Some("top"))));
    assert_eq!(local_target("a.md#x \"t\""), Some(("a.md", Some("x"))));
    assert_eq!(local_target("https://x.y#z"), None);
}

#[test]
fn heading_anchors_follow_github() {
    let text = "# mta — dynamics\n## 5. Worked example: the `Chaplygin` sleigh\n\
                ```\n# not a heading\n```\n### Tests\n### Tests\n#nospace\n";
    let mut anchors: Vec<String> = heading_anchors(text).into_iter().collect();
    anchors.sort();
    assert_eq!(
        anchors,
        [
            "5-worked-example-the-chaplygin-sleigh",
            "mta--dynamics",
            "tests",
            "tests-1"
        ]
    );
}
