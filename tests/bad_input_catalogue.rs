//! The bad-input catalogue: malformed URDF, scenario TOML, state JSON and profile CSV files
//! and command-line misuse, each run through the built `mta` binary with
//! `RUST_BACKTRACE=1`. Every case must exit with status 2 and print exactly one line on
//! stderr, starting `mta: `, naming the culprit (file, key, element or flag), with no
//! "panicked" and no backtrace, before any output on stdout.
//!
//! (The cases of `cli_inspect.rs`, `cli_scenario.rs` and `sim_failures.rs` are not repeated
//! here; this table covers the other ways in.)

use std::ffi::OsString;
use std::os::unix::ffi::OsStringExt;
use std::path::{Path, PathBuf};
use std::process::Command;

/// What a case's input file holds.
enum Content {
    Text(&'static str),
    Bytes(&'static [u8]),
    /// A directory where a file is expected.
    Dir,
}

/// One case: the input kind (for the counts in docs/validation.md), the files to create in
/// the scratch directory, the arguments (`{D}` stands for the scratch directory, `{M}` for
/// the workspace root), and the text the one-line error must contain (same substitutions).
/// A scenario whose field is the profile `p.csv` beside it (the CSV cases' common file).
const CSV_SCENARIO: (&str, Content) = (
    "p.toml",
    Text("[field]\nkind = \"csv\"\npath = \"p.csv\"\n"),
);

struct Case {
    kind: &'static str,
    files: &'static [(&'static str, Content)],
    args: &'static [&'static str],
    needles: &'static [&'static str],
}

use Content::{Bytes, Dir, Text};

const CHAIN2: &str = "{M}/tests/data/trees/chain_2.urdf";

/// A two-link URDF with one joint; `{MASS}`, `{AXIS}`, `{TYPE}` and `{PARENT}` filled in by
/// the cases below (written out in full, as `include_str!` cannot be templated).
macro_rules! urdf {
    ($mass:literal, $type:literal, $axis:literal, $parent:literal) => {
        concat!(
            "<robot name=\"r\">\n",
            "  <link name=\"base\"/>\n",
            "  <link name=\"arm\">\n",
            "    <inertial><mass value=\"",
            $mass,
            "\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>\n",
            "  </link>\n",
            "  <joint name=\"j1\" type=\"",
            $type,
            "\">\n",
            "    <parent link=\"",
            $parent,
            "\"/><child link=\"arm\"/><axis xyz=\"",
            $axis,
            "\"/>\n",
            "  </joint>\n",
            "</robot>\n"
        )
    };
}

const CASES: &[Case] = &[
    // ---------------------------------------------------------------- URDF (mta inspect)
    // A state the dynamics overflow at: infinities that JSON would print as null.
    Case {
        kind: "state",
        files: &[("fast.json", Text(r#"{"v": {"j1": 1e200}}"#))],
        args: &["inspect", CHAIN2, "--state", "{D}/fast.json"],
        needles: &["{D}/fast.json", "is not finite"],
    },
    // An empty file is not XML.
    Case {
        kind: "urdf",
        files: &[("empty.urdf", Text(""))],
        args: &["inspect", "{D}/empty.urdf"],
        needles: &["{D}/empty.urdf", "malformed URDF"],
    },
    // Invalid UTF-8: the read fails before parsing.
    Case {
        kind: "urdf",
        files: &[(
            "latin1.urdf",
            Bytes(b"<robot name=\"r\xe9\"><link name=\"a\"/></robot>"),
        )],
        args: &["inspect", "{D}/latin1.urdf"],
        needles: &["{D}/latin1.urdf", "UTF-8"],
    },
    // A directory where the model should be.
    Case {
        kind: "urdf",
        files: &[("dir.urdf", Dir)],
        args: &["inspect", "{D}/dir.urdf"],
        needles: &["{D}/dir.urdf"],
    },
    // Truncated in the middle of an element.
    Case {
        kind: "urdf",
        files: &[(
            "cut.urdf",
            Text("<robot name=\"r\">\n  <link name=\"base\"/>\n  <joint name=\"j1\" type=\"revol"),
        )],
        args: &["inspect", "{D}/cut.urdf"],
        needles: &["{D}/cut.urdf", "malformed URDF"],
    },
    // A joint whose parent link does not exist.
    Case {
        kind: "urdf",
        files: &[(
            "parent.urdf",
            Text(urdf!("1", "revolute", "0 0 1", "nowhere")),
        )],
        args: &["inspect", "{D}/parent.urdf"],
        needles: &["{D}/parent.urdf", "nowhere"],
    },
    // A negative mass.
    Case {
        kind: "urdf",
        files: &[(
            "negmass.urdf",
            Text(urdf!("-2", "revolute", "0 0 1", "base")),
        )],
        args: &["inspect", "{D}/negmass.urdf"],
        needles: &["{D}/negmass.urdf", "arm"],
    },
    // A NaN mass.
    Case {
        kind: "urdf",
        files: &[(
            "nanmass.urdf",
            Text(urdf!("nan", "revolute", "0 0 1", "base")),
        )],
        args: &["inspect", "{D}/nanmass.urdf"],
        needles: &["{D}/nanmass.urdf", "arm"],
    },
    // A revolute joint about the zero axis.
    Case {
        kind: "urdf",
        files: &[("axis.urdf", Text(urdf!("1", "revolute", "0 0 0", "base")))],
        args: &["inspect", "{D}/axis.urdf"],
        needles: &["{D}/axis.urdf", "j1"],
    },
    // A planar joint (unsupported).
    Case {
        kind: "urdf",
        files: &[("planar.urdf", Text(urdf!("1", "planar", "0 0 1", "base")))],
        args: &["inspect", "{D}/planar.urdf"],
        needles: &["{D}/planar.urdf", "j1", "planar"],
    },
    // An unknown joint type.
    Case {
        kind: "urdf",
        files: &[("hinge.urdf", Text(urdf!("1", "hinge", "0 0 1", "base")))],
        args: &["inspect", "{D}/hinge.urdf"],
        needles: &["{D}/hinge.urdf", "malformed URDF"],
    },
    // A joint that is its own link's parent: a cycle, no root.
    Case {
        kind: "urdf",
        files: &[("cycle.urdf", Text(urdf!("1", "revolute", "0 0 1", "arm")))],
        args: &["inspect", "{D}/cycle.urdf"],
        needles: &["{D}/cycle.urdf", "arm"],
    },
    // Two links without parents.
    Case {
        kind: "urdf",
        files: &[(
            "roots.urdf",
            Text("<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/></robot>"),
        )],
        args: &["inspect", "{D}/roots.urdf"],
        needles: &["{D}/roots.urdf", "'a'", "'b'", "root"],
    },
    // A link name with a line break (would split the error message).
    Case {
        kind: "urdf",
        files: &[(
            "newline.urdf",
            Text("<robot name=\"r\"><link name=\"a&#10;b\"/></robot>"),
        )],
        args: &["inspect", "{D}/newline.urdf"],
        needles: &["{D}/newline.urdf", "a\\nb", "control character"],
    },
    // A vector with two components.
    Case {
        kind: "urdf",
        files: &[("vec2.urdf", Text(urdf!("1", "revolute", "0 1", "base")))],
        args: &["inspect", "{D}/vec2.urdf"],
        needles: &["{D}/vec2.urdf", "malformed URDF", "0 1"],
    },
    // ---------------------------------------------------------- state JSON (--state)
    // Invalid UTF-8.
    Case {
        kind: "state",
        files: &[("latin1.json", Bytes(b"{\"q\": {\"j\xe91\": 1}}"))],
        args: &["inspect", CHAIN2, "--state", "{D}/latin1.json"],
        needles: &["{D}/latin1.json", "UTF-8"],
    },
    // A directory.
    Case {
        kind: "state",
        files: &[("dir.json", Dir)],
        args: &["inspect", CHAIN2, "--state", "{D}/dir.json"],
        needles: &["{D}/dir.json"],
    },
    // null as a value.
    Case {
        kind: "state",
        files: &[("null.json", Text("{\"q\": {\"j1\": null}}"))],
        args: &["inspect", CHAIN2, "--state", "{D}/null.json"],
        needles: &["{D}/null.json", "null", "line 1 column"],
    },
    // A top-level array.
    Case {
        kind: "state",
        files: &[("array.json", Text("[0.1, 0.2]"))],
        args: &["inspect", CHAIN2, "--state", "{D}/array.json"],
        needles: &["{D}/array.json", "malformed JSON"],
    },
    // Trailing garbage after the object.
    Case {
        kind: "state",
        files: &[("trailing.json", Text("{\"q\": {}} x"))],
        args: &["inspect", CHAIN2, "--state", "{D}/trailing.json"],
        needles: &["{D}/trailing.json", "trailing"],
    },
    // Joint torques in a state for `simulate` (the tree moves passively).
    Case {
        kind: "state",
        files: &[("tau.json", Text("{\"tau\": {\"j1\": 2.5}}"))],
        args: &[
            "simulate",
            CHAIN2,
            "--t-end",
            "1",
            "--state",
            "{D}/tau.json",
        ],
        needles: &["--state", "{D}/tau.json", "j1"],
    },
    // A missing state file.
    Case {
        kind: "state",
        files: &[],
        args: &["inspect", CHAIN2, "--state", "{D}/absent.json"],
        needles: &["{D}/absent.json"],
    },
    // ------------------------------------------------- scenario TOML (mta simulate)
    // Invalid UTF-8.
    Case {
        kind: "scenario",
        files: &[("latin1.toml", Bytes(b"[run]\n# caf\xe9\nduration = 1\n"))],
        args: &["simulate", "{D}/latin1.toml", "--out", "{D}/out"],
        needles: &["{D}/latin1.toml", "UTF-8"],
    },
    // A directory named like a scenario.
    Case {
        kind: "scenario",
        files: &[("dir.toml", Dir)],
        args: &["simulate", "{D}/dir.toml", "--out", "{D}/out"],
        needles: &["{D}/dir.toml"],
    },
    // A key written twice.
    Case {
        kind: "scenario",
        files: &[("dup.toml", Text("[run]\nduration = 1\nduration = 2\n"))],
        args: &["simulate", "{D}/dup.toml", "--out", "{D}/out"],
        needles: &["{D}/dup.toml:3", "TOML syntax error"],
    },
    // A speed no tractor reaches (found by the fuzzer: 1e308 gave an infinite spin rate).
    Case {
        kind: "scenario",
        files: &[("fast.toml", Text("[run]\nspeed = 1e308\n"))],
        args: &["simulate", "{D}/fast.toml", "--out", "{D}/out"],
        needles: &["{D}/fast.toml", "run.speed", "at most"],
    },
    // An unknown integration method.
    Case {
        kind: "scenario",
        files: &[("method.toml", Text("[run]\nmethod = \"euler\"\n"))],
        args: &["simulate", "{D}/method.toml", "--out", "{D}/out"],
        needles: &["{D}/method.toml", "run.method", "euler"],
    },
    // A settle time longer than the run.
    Case {
        kind: "scenario",
        files: &[("settle.toml", Text("[run]\nduration = 1\nsettle = 3\n"))],
        args: &["simulate", "{D}/settle.toml", "--out", "{D}/out"],
        needles: &["{D}/settle.toml", "run.settle"],
    },
    // A section that is not a table.
    Case {
        kind: "scenario",
        files: &[("sower.toml", Text("sower = 3\n"))],
        args: &["simulate", "{D}/sower.toml", "--out", "{D}/out"],
        needles: &["{D}/sower.toml", "sower", "a table"],
    },
    // An unknown section.
    Case {
        kind: "scenario",
        files: &[("engine.toml", Text("[engine]\npower = 1\n"))],
        args: &["simulate", "{D}/engine.toml", "--out", "{D}/out"],
        needles: &["{D}/engine.toml", "engine", "unknown key"],
    },
    // An ISO 8608 field without its class.
    Case {
        kind: "scenario",
        files: &[("iso.toml", Text("[field]\nkind = \"iso8608\"\n"))],
        args: &["simulate", "{D}/iso.toml", "--out", "{D}/out"],
        needles: &["{D}/iso.toml", "class"],
    },
    // Principal moments that no rigid body has.
    Case {
        kind: "scenario",
        files: &[(
            "inertia.toml",
            Text("[tractor]\nfront.inertia = [1.0, 1.0, 5.0]\n"),
        )],
        args: &["simulate", "{D}/inertia.toml", "--out", "{D}/out"],
        needles: &["{D}/inertia.toml", "tractor.front.inertia", "triangle"],
    },
    // An array where a number is expected.
    Case {
        kind: "scenario",
        files: &[("array.toml", Text("[tractor]\ntrack = [1.86]\n"))],
        args: &["simulate", "{D}/array.toml", "--out", "{D}/out"],
        needles: &["{D}/array.toml", "tractor.track", "expected a number"],
    },
    // A wheel of zero mass.
    Case {
        kind: "scenario",
        files: &[("wheel.toml", Text("[tractor]\nwheel.mass = 0\n"))],
        args: &["simulate", "{D}/wheel.toml", "--out", "{D}/out"],
        needles: &["{D}/wheel.toml", "tractor.wheel.mass", "positive"],
    },
    // The output directory is an existing file.
    Case {
        kind: "scenario",
        files: &[
            ("ok.toml", Text("[run]\nduration = 0.1\n")),
            ("outfile", Text("x")),
        ],
        args: &["simulate", "{D}/ok.toml", "--out", "{D}/outfile"],
        needles: &["--out {D}/outfile", "expects a directory"],
    },
    // The output directory below an existing file.
    Case {
        kind: "scenario",
        files: &[
            ("ok.toml", Text("[run]\nduration = 0.1\n")),
            ("outfile", Text("x")),
        ],
        args: &["simulate", "{D}/ok.toml", "--out", "{D}/outfile/run"],
        needles: &[
            "--out {D}/outfile/run",
            "{D}/outfile is",
            "expects a directory",
        ],
    },
    // Runs that fail after their setup, without -q: the error is the only line (the line
    // saying what runs came first). Fixed-step RK4 beyond its stability limit (see
    // cli_scenario.rs), and a speed DOPRI5 alone finds stiff (the default `auto` runs it).
    Case {
        kind: "scenario",
        files: &[],
        args: &[
            "simulate",
            "{M}/scenarios/tractor-seedbed.toml",
            "--out",
            "{D}/out",
            "--set",
            "run.method=rk4",
            "--set",
            "run.sample_rate=0.5",
            "--set",
            "run.max_step=0.2",
            "--set",
            "run.duration=30",
        ],
        needles: &["tractor-seedbed.toml", "simulation failed"],
    },
    Case {
        kind: "scenario",
        files: &[],
        args: &[
            "simulate",
            "{M}/scenarios/assembly-seedbed.toml",
            "--out",
            "{D}/out",
            "--set",
            "run.duration=0.5",
            "--set",
            "run.speed=0.1",
            "--set",
            "run.method=dopri5",
        ],
        needles: &["assembly-seedbed.toml", "stiff for DOPRI5"],
    },
    // The temporary file of summary.json is a directory: the error names it, not
    // summary.json.
    Case {
        kind: "scenario",
        files: &[("out/summary.json.tmp", Dir)],
        args: &[
            "simulate",
            "{M}/scenarios/tractor-seedbed.toml",
            "--out",
            "{D}/out",
            "--set",
            "run.duration=0.05",
            "-q",
        ],
        needles: &["{D}/out/summary.json.tmp:"],
    },
    // The same without -q: the error is the only line.
    Case {
        kind: "scenario",
        files: &[("out/summary.json.tmp", Dir)],
        args: &[
            "simulate",
            "{M}/scenarios/tractor-seedbed.toml",
            "--out",
            "{D}/out",
            "--set",
            "run.duration=0.05",
        ],
        needles: &["{D}/out/summary.json.tmp:"],
    },
    // ---------------------------------------------------------------- --set overrides
    // An empty key.
    Case {
        kind: "override",
        files: &[],
        args: &[
            "simulate",
            "{M}/scenarios/tractor-seedbed.toml",
            "--out",
            "{D}/out",
            "--set",
            "=1",
        ],
        needles: &["--set =1"],
    },
    // An empty path segment.
    Case {
        kind: "override",
        files: &[],
        args: &[
            "simulate",
            "{M}/scenarios/tractor-seedbed.toml",
            "--out",
            "{D}/out",
            "--set",
            "run..duration=1",
        ],
        needles: &["--set run..duration=1"],
    },
    // A broken TOML value is taken as a string, and a string is not a number.
    Case {
        kind: "override",
        files: &[],
        args: &[
            "simulate",
            "{M}/scenarios/tractor-seedbed.toml",
            "--out",
            "{D}/out",
            "--set",
            "run.duration=[1,",
        ],
        needles: &["run.duration", "expected a number", "--set"],
    },
    // A value where a section is.
    Case {
        kind: "override",
        files: &[],
        args: &[
            "simulate",
            "{M}/scenarios/tractor-seedbed.toml",
            "--out",
            "{D}/out",
            "--set",
            "run=5",
        ],
        needles: &["run", "a table"],
    },
    // A line break in an override: the TOML value ended there and the rest was dropped
    // without a word (here a whole section).
    Case {
        kind: "override",
        files: &[],
        args: &[
            "simulate",
            "{M}/scenarios/tractor-seedbed.toml",
            "--out",
            "{D}/out",
            "--set",
            "run.speed=3.0\n[tractor]\nfront_axle=99",
        ],
        needles: &[
            "--set run.speed=3.0\\n[tractor]\\nfront_axle=99",
            "control character",
        ],
    },
    Case {
        kind: "override",
        files: &[],
        args: &[
            "modes",
            "{M}/scenarios/tractor-seedbed.toml",
            "--set",
            "tractor.track=2\r",
        ],
        needles: &["--set tractor.track=2\\r", "control character"],
    },
    Case {
        kind: "override",
        files: &[],
        args: &[
            "sweep",
            "{M}/sweeps/example.toml",
            "--out",
            "{D}/o",
            "--set",
            "run.duration=1\nrun.speed=9",
        ],
        needles: &["--set run.duration=1\\nrun.speed=9", "control character"],
    },
    // A sower key on a scenario without a sower (used to hitch the preset sower silently):
    // the key is named with the way to hitch one.
    Case {
        kind: "override",
        files: &[],
        args: &[
            "simulate",
            "{M}/scenarios/tractor-seedbed.toml",
            "--out",
            "{D}/out",
            "--set",
            "sower.frame.mass=3000",
        ],
        needles: &[
            "tractor-seedbed.toml",
            "sower.frame.mass: the scenario has no sower",
            "add --set sower.enabled=true to hitch one",
        ],
    },
    // The same through a sweep over the tractor alone: refused before any case runs.
    Case {
        kind: "override",
        files: &[],
        args: &[
            "sweep",
            "{M}/sweeps/sensitivity-tractor-tyre.toml",
            "--out",
            "{D}/o",
            "--set",
            "sower.rows=6",
        ],
        needles: &[
            "sensitivity-tractor-tyre.toml",
            "case 0",
            "sower.rows: the scenario has no sower",
        ],
    },
    // -------------------------------------------- profile CSV (field kind = "csv")
    // No `right` column.
    Case {
        kind: "profile",
        files: &[
            CSV_SCENARIO,
            ("p.csv", Text("distance,left\n0,0\n1,0\n2,0\n")),
        ],
        args: &["simulate", "{D}/p.toml", "--out", "{D}/out"],
        needles: &["p.csv", "right"],
    },
    // A cell that is not a number.
    Case {
        kind: "profile",
        files: &[
            CSV_SCENARIO,
            (
                "p.csv",
                Text("distance,left,right\n0,0,0\n1,zero,0\n2,0,0\n"),
            ),
        ],
        args: &["simulate", "{D}/p.toml", "--out", "{D}/out"],
        needles: &["p.csv:3", "left", "zero"],
    },
    // A quoted cell with a line break in it (found by the fuzzer: the message had two lines).
    Case {
        kind: "profile",
        files: &[
            CSV_SCENARIO,
            (
                "p.csv",
                Text("distance,left,right\n0,0,0\n1,\"0\n5\",0\n2,0,0\n"),
            ),
        ],
        args: &["simulate", "{D}/p.toml", "--out", "{D}/out"],
        needles: &["p.csv", "left", "0\\n5"],
    },
    // Distance not increasing.
    Case {
        kind: "profile",
        files: &[
            CSV_SCENARIO,
            ("p.csv", Text("distance,left,right\n0,0,0\n2,0,0\n1,0,0\n")),
        ],
        args: &["simulate", "{D}/p.toml", "--out", "{D}/out"],
        needles: &["p.csv:4", "distance"],
    },
    // A NaN height.
    Case {
        kind: "profile",
        files: &[
            CSV_SCENARIO,
            (
                "p.csv",
                Text("distance,left,right\n0,0,0\n1,0,NaN\n2,0,0\n"),
            ),
        ],
        args: &["simulate", "{D}/p.toml", "--out", "{D}/out"],
        needles: &["p.csv:3", "right", "not finite"],
    },
    // A header and no rows.
    Case {
        kind: "profile",
        files: &[CSV_SCENARIO, ("p.csv", Text("distance,left,right\n"))],
        args: &["simulate", "{D}/p.toml", "--out", "{D}/out"],
        needles: &["p.csv", "data row"],
    },
    // An empty file.
    Case {
        kind: "profile",
        files: &[CSV_SCENARIO, ("p.csv", Text(""))],
        args: &["simulate", "{D}/p.toml", "--out", "{D}/out"],
        needles: &["p.csv"],
    },
    // Invalid UTF-8.
    Case {
        kind: "profile",
        files: &[
            CSV_SCENARIO,
            (
                "p.csv",
                Bytes(b"distance,left,right\n0,0,0\n1,0\xe9,0\n2,0,0\n"),
            ),
        ],
        args: &["simulate", "{D}/p.toml", "--out", "{D}/out"],
        needles: &["p.csv"],
    },
    // The profile is a directory.
    Case {
        kind: "profile",
        files: &[
            (
                "p.toml",
                Text("[field]\nkind = \"csv\"\npath = \"pdir.csv\"\n"),
            ),
            ("pdir.csv", Dir),
        ],
        args: &["simulate", "{D}/p.toml", "--out", "{D}/out"],
        needles: &["pdir.csv"],
    },
    // The profile does not exist.
    Case {
        kind: "profile",
        files: &[(
            "p.toml",
            Text("[field]\nkind = \"csv\"\npath = \"nowhere.csv\"\n"),
        )],
        args: &["simulate", "{D}/p.toml", "--out", "{D}/out"],
        needles: &["nowhere.csv"],
    },
    // ---------------------------------------------------------------- command line
    // An unknown subcommand (clap's error, on one line).
    Case {
        kind: "cli",
        files: &[],
        args: &["frobnicate"],
        needles: &["frobnicate", "subcommand"],
    },
    // No subcommand at all.
    Case {
        kind: "cli",
        files: &[],
        args: &[],
        needles: &["command", "--help"],
    },
    // The model argument missing.
    Case {
        kind: "cli",
        files: &[],
        args: &["simulate"],
        needles: &["<MODEL>"],
    },
    // An unknown flag.
    Case {
        kind: "cli",
        files: &[],
        args: &["inspect", CHAIN2, "--bogus"],
        needles: &["--bogus"],
    },
    // A flag without its value.
    Case {
        kind: "cli",
        files: &[],
        args: &["simulate", CHAIN2, "--t-end", "1", "--rate"],
        needles: &["--rate"],
    },
    // A value that is not a number.
    Case {
        kind: "cli",
        files: &[],
        args: &["simulate", CHAIN2, "--t-end", "one"],
        needles: &["--t-end", "one"],
    },
    // A negative rate.
    Case {
        kind: "cli",
        files: &[],
        args: &["simulate", CHAIN2, "--t-end", "1", "--rate", "-5"],
        needles: &["--rate", "-5"],
    },
    // An infinite end time.
    Case {
        kind: "cli",
        files: &[],
        args: &["simulate", CHAIN2, "--t-end", "inf"],
        needles: &["--t-end", "inf"],
    },
    // A zero tolerance.
    Case {
        kind: "cli",
        files: &[],
        args: &["simulate", CHAIN2, "--t-end", "1", "--rtol", "0"],
        needles: &["--rtol", "0"],
    },
    // A relative tolerance of 100 % (accepts any step).
    Case {
        kind: "cli",
        files: &[],
        args: &["simulate", CHAIN2, "--t-end", "1", "--rtol", "1"],
        needles: &["--rtol", "below 1"],
    },
    // More than 1e8 output rows (--rate 1e12 wrote 446 MB in 5 s).
    Case {
        kind: "cli",
        files: &[],
        args: &["simulate", CHAIN2, "--t-end", "1", "--rate", "1e12"],
        needles: &["--rate", "1e8"],
    },
    // An unknown method (case matters).
    Case {
        kind: "cli",
        files: &[],
        args: &["simulate", CHAIN2, "--t-end", "1", "--method", "RK45"],
        needles: &["--method", "RK45"],
    },
    // A nonexistent model.
    Case {
        kind: "cli",
        files: &[],
        args: &["simulate", "{D}/absent.urdf", "--t-end", "1"],
        needles: &["{D}/absent.urdf"],
    },
    // A model that is neither URDF nor a scenario.
    Case {
        kind: "cli",
        files: &[("model.txt", Text("hello"))],
        args: &["simulate", "{D}/model.txt", "--t-end", "1"],
        needles: &["{D}/model.txt", "model file type"],
    },
    // An output file in a directory that does not exist.
    Case {
        kind: "cli",
        files: &[],
        args: &[
            "simulate",
            CHAIN2,
            "--t-end",
            "0.1",
            "--out",
            "{D}/no/such/dir/x.csv",
        ],
        needles: &["{D}/no/such/dir/x.csv"],
    },
    // A URDF option with a scenario.
    Case {
        kind: "cli",
        files: &[],
        args: &[
            "simulate",
            "{M}/scenarios/tractor-seedbed.toml",
            "--out",
            "{D}/out",
            "--rate",
            "50",
        ],
        needles: &["--rate", "run.sample_rate"],
    },
    // File names with a line break: quoted with the break escaped, still one line.
    // A missing URDF (the tool's own I/O error).
    Case {
        kind: "cli",
        files: &[],
        args: &["simulate", "{D}/bad\nname.urdf", "--t-end", "1"],
        needles: &["{D}/bad\\nname.urdf"],
    },
    // A malformed sweep file (the sweep's error).
    Case {
        kind: "cli",
        files: &[("sw\neep.toml", Text("base = 3\n"))],
        args: &["sweep", "{D}/sw\neep.toml", "--out", "{D}/o"],
        needles: &["{D}/sw\\neep.toml", "base"],
    },
    // A missing scenario (the models crate's error, escaped by the tool).
    Case {
        kind: "cli",
        files: &[],
        args: &["modes", "{D}/sc\r\nen.toml"],
        needles: &["{D}/sc\\r\\nen.toml"],
    },
    // A URDF given to `modes` (was read as TOML: "TOML syntax error: key with no value").
    Case {
        kind: "cli",
        files: &[],
        args: &["modes", "{M}/tests/data/trees/chain_5.urdf"],
        needles: &["chain_5.urdf", "model file type", "scenario .toml"],
    },
    // `urdf` takes a scenario, and writes a file (not into a folder).
    Case {
        kind: "cli",
        files: &[],
        args: &["urdf", "{M}/tests/data/trees/chain_5.urdf"],
        needles: &["chain_5.urdf", "model file type", "scenario .toml"],
    },
    Case {
        kind: "cli",
        files: &[("outdir", Dir)],
        args: &[
            "urdf",
            "{M}/scenarios/tractor-seedbed.toml",
            "--out",
            "{D}/outdir",
        ],
        needles: &["--out {D}/outdir", "is a directory", "URDF file"],
    },
    Case {
        kind: "cli",
        files: &[],
        args: &[
            "urdf",
            "{M}/scenarios/tractor-seedbed.toml",
            "--out",
            "{D}/missing/tree.urdf",
        ],
        needles: &["{D}/missing/tree.urdf:", "No such file or directory"],
    },
    // A URDF simulation's --out is the CSV file: a directory there is named as such (it
    // was the bare "Is a directory (os error 21)").
    Case {
        kind: "urdf",
        files: &[("outdir", Dir)],
        args: &[
            "simulate",
            "{M}/tests/data/trees/chain_5.urdf",
            "--t-end",
            "0.1",
            "--out",
            "{D}/outdir",
        ],
        needles: &["--out {D}/outdir", "is a directory", "CSV file"],
    },
    // A reproduction too short to settle.
    Case {
        kind: "cli",
        files: &[],
        args: &["reproduce", "--out", "{D}/repro", "--duration", "1"],
        needles: &["--duration", "2 s"],
    },
    // An ensemble beyond the cap, and one that is no count.
    Case {
        kind: "cli",
        files: &[],
        args: &["reproduce", "--out", "{D}/repro", "--ensemble", "257"],
        needles: &["--ensemble", "257", "at most 256"],
    },
    Case {
        kind: "cli",
        files: &[],
        args: &["reproduce", "--out", "{D}/repro", "--ensemble", "many"],
        needles: &["--ensemble"],
    },
    // Negative numbers reach the range checks (clap took them for flags: "unexpected
    // argument '-1' found").
    Case {
        kind: "cli",
        files: &[],
        args: &["reproduce", "--out", "{D}/repro", "--duration", "-1"],
        needles: &["--duration -1", "at least 2 s"],
    },
    Case {
        kind: "cli",
        files: &[],
        args: &["reproduce", "--out", "{D}/repro", "--ensemble", "-1"],
        needles: &["'-1'", "--ensemble", "must not be negative"],
    },
    Case {
        kind: "cli",
        files: &[],
        args: &[
            "profile",
            "generate",
            "--field",
            "iso8608",
            "--seed",
            "-1",
            "--out",
            "{D}/z.csv",
        ],
        needles: &["'-1'", "--seed", "must not be negative"],
    },
    Case {
        kind: "cli",
        files: &[],
        args: &[
            "sweep",
            "{M}/sweeps/example.toml",
            "--out",
            "{D}/o",
            "--jobs",
            "-2",
        ],
        needles: &["'-2'", "--jobs", "must not be negative"],
    },
    Case {
        kind: "cli",
        files: &[],
        args: &[
            "sweep",
            "{M}/sweeps/example.toml",
            "--out",
            "{D}/o",
            "--shard",
            "-1/3",
        ],
        needles: &["--shard -1/3", "K/N"],
    },
    // The output directory of a reproduction or a sweep is an existing file (said "File
    // exists (os error 17)", twice for reproduce).
    Case {
        kind: "cli",
        files: &[("outfile", Text("x"))],
        args: &[
            "reproduce",
            "--out",
            "{D}/outfile",
            "--duration",
            "2",
            "--ensemble",
            "0",
        ],
        needles: &["--out {D}/outfile", "expects a directory"],
    },
    Case {
        kind: "cli",
        files: &[("outfile", Text("x"))],
        args: &[
            "sweep",
            "{M}/sweeps/example.toml",
            "--out",
            "{D}/outfile",
            "--set",
            "run.duration=0.1",
        ],
        needles: &["--out {D}/outfile", "expects a directory"],
    },
    // A directory where a sweep writes summary.csv: refused before any case runs and before
    // the progress line (without -q), so it is the only line (the cases used to run first).
    Case {
        kind: "cli",
        files: &[("o/summary.csv", Dir)],
        args: &[
            "sweep",
            "{M}/sweeps/example.toml",
            "--out",
            "{D}/o",
            "--set",
            "run.duration=0.1",
        ],
        needles: &["{D}/o/summary.csv", "is a directory", "another --out"],
    },
];

fn scratch() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad_input_catalogue");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn subst(s: &str, d: &Path) -> String {
    s.replace("{D}", d.to_str().unwrap())
        .replace("{M}", env!("CARGO_MANIFEST_DIR"))
}

/// Runs `args` with `RUST_BACKTRACE=1`; checks status 2, one line on stderr with every
/// needle, nothing on stdout, no panic and no backtrace. Returns the line.
fn check(what: &str, args: &[OsString], needles: &[String]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_mta"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let ctx = format!("{what} {args:?}: stderr {err:?}");
    assert_eq!(o.status.code(), Some(2), "{ctx}");
    assert!(o.stdout.is_empty(), "{ctx}: stdout {:?}", o.stdout);
    assert_eq!(err.lines().count(), 1, "{ctx}");
    assert!(err.starts_with("mta: ") && err.ends_with('\n'), "{ctx}");
    for bad in ["panicked", "backtrace", "RUST_BACKTRACE"] {
        assert!(!err.contains(bad), "{ctx}");
    }
    for n in needles {
        assert!(err.contains(n.as_str()), "{ctx}: {n:?} missing");
    }
    err
}

#[test]
fn catalogue() {
    let d = scratch();
    let mut counts = std::collections::BTreeMap::<&str, usize>::new();
    for (k, case) in CASES.iter().enumerate() {
        // Each case in its own directory, so that file names can repeat.
        let dir = d.join(format!("case{k:02}"));
        std::fs::create_dir_all(&dir).unwrap();
        for (name, content) in case.files {
            let p = dir.join(name);
            match content {
                Text(t) => std::fs::write(&p, t).unwrap(),
                Bytes(b) => std::fs::write(&p, b).unwrap(),
                Dir => std::fs::create_dir_all(&p).unwrap(),
            }
        }
        let args: Vec<OsString> = case.args.iter().map(|a| subst(a, &dir).into()).collect();
        let needles: Vec<String> = case.needles.iter().map(|n| subst(n, &dir)).collect();
        let line = check(&format!("case {k} ({})", case.kind), &args, &needles);
        println!("{:>8} {line}", case.kind);
        *counts.entry(case.kind).or_default() += 1;
        // Nothing of a run is left behind by a rejected scenario.
        assert!(!dir.join("out/summary.json").exists(), "case {k}");
    }
    println!("{counts:?}, {} cases", CASES.len());
    assert!(CASES.len() >= 40);
}

/// An argument that is not UTF-8 (clap rejects it, on one line).
#[test]
fn non_utf8_argument() {
    let bad = OsString::from_vec(b"dop\xff853".to_vec());
    let args = [
        "simulate".into(),
        subst(CHAIN2, Path::new("")).into(),
        "--t-end".into(),
        "1".into(),
        "--method".into(),
        bad,
    ];
    check("non-UTF-8 --method", &args, &["UTF-8".to_string()]);
}
