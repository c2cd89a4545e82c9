//! `mta --help` lists the subcommands in the order of a day's work, and every subcommand's
//! `--help` ends with an `Examples:` block of real commands (run from the repository root)
//! and documents `-q/--quiet`.

use std::process::Command;

fn help(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_mta"))
        .args(args)
        .arg("--help")
        .output()
        .expect("runs");
    assert!(o.status.success(), "{args:?}: {o:?}");
    assert!(o.stderr.is_empty(), "{args:?}: {o:?}");
    String::from_utf8(o.stdout).expect("UTF-8")
}

const SUBCOMMANDS: [&str; 7] = [
    "reproduce",
    "simulate",
    "inspect",
    "modes",
    "sweep",
    "profile",
    "urdf",
];

#[test]
fn subcommands_in_order() {
    let text = help(&[]);
    let commands = text.split("Commands:").nth(1).expect("a Commands: section");
    let positions: Vec<usize> = SUBCOMMANDS
        .iter()
        .map(|s| {
            commands
                .find(&format!("\n  {s} "))
                .unwrap_or_else(|| panic!("{s} not listed in:\n{text}"))
        })
        .collect();
    assert!(
        positions.windows(2).all(|w| w[0] < w[1]),
        "order {positions:?} in:\n{text}"
    );
}

#[test]
fn every_subcommand_has_examples_and_quiet() {
    let mut all: Vec<Vec<&str>> = SUBCOMMANDS.iter().map(|s| vec![*s]).collect();
    all.push(vec!["profile", "generate"]);
    all.push(vec!["profile", "analyse"]);
    for args in all {
        let text = help(&args);
        let examples = text
            .split("Examples:")
            .nth(1)
            .unwrap_or_else(|| panic!("{args:?}: no Examples: in\n{text}"));
        // Each example line runs the same subcommand.
        let prefix = format!("mta {}", args.join(" "));
        let lines: Vec<&str> = examples.lines().filter(|l| !l.trim().is_empty()).collect();
        assert!(!lines.is_empty(), "{args:?}");
        for l in &lines {
            assert!(l.trim_start().starts_with(&prefix), "{args:?}: {l:?}");
        }
        assert!(
            text.contains("-q, --quiet"),
            "{args:?}: no -q/--quiet in\n{text}"
        );
    }
}

/// The examples name files that exist in the repository.
#[test]
fn example_inputs_exist() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for s in SUBCOMMANDS {
        let text = help(&[s]);
        for word in text.split("Examples:").nth(1).unwrap().split_whitespace() {
            let input = ["scenarios/", "sweeps/", "tests/data/"]
                .iter()
                .any(|d| word.starts_with(d));
            if input {
                assert!(root.join(word).is_file(), "{s}: {word} does not exist");
            }
        }
    }
}
