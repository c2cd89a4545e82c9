//! A deterministic mutation fuzzer of the four input formats, runnable on stable as an
//! ordinary test (no `cargo fuzz`, no nightly).
//!
//! Seeds are the valid inputs shipped in `tests/data`, `scenarios/` and
//! `crates/mta-models/tests/data`; each iteration takes a seed (sometimes spliced with
//! another), applies one to four mutations (bit flips, byte insertions and deletions, chunk
//! duplication, truncation, and splicing of tokens such as `<joint`, `"`, `=`, `nan`,
//! `1e999`, `-`, `[`, `]`) and feeds the result to the target:
//!
//! * URDF text → [`appell::urdf::parse_urdf`] (fixed or free root) → the dynamics of
//!   `mta inspect` at a random state;
//! * scenario TOML (with a random `--set` override now and then) →
//!   [`Scenario::load_str`] → [`ResolvedScenario::assembly`] → the initial state (no
//!   simulation);
//! * state JSON → [`StateFile`] → [`StateFile::to_vectors`] (against `chain_2.urdf`);
//! * profile CSV → [`TwoTrackSamples::from_reader`].
//!
//! Every input must give `Ok` or a typed error without panicking, and every error's
//! `Display` (as `mta` prints it; a state file's JSON error wrapped as `mta` wraps it) must
//! be one line. The PRNG is a fixed-seed
//! xorshift, so a failure reproduces; the failing input is written to
//! `target/tmp/fuzz_inputs/` and printed.
//!
//! `MTA_FUZZ_ITERS=N` sets the iterations per target (default 2000), `MTA_FUZZ_SEED=S`
//! the PRNG seed. Inputs that once found a bug live in `tests/data/fuzz-regressions/`
//! (`<target>-<name>.<ext>`, target `urdf`, `scenario`, `state` or `profile`) and are
//! replayed by [`regressions_replay`].

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use mta::state_file::{StateFile, StateVectors};
use mta_models::scenario::Scenario;
use mta_models::terrain::TwoTrackSamples;

/// xorshift64*: small, fast, deterministic.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Self(seed.max(1))
    }
    fn next(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in `0..n` (`n > 0`).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Tokens spliced into inputs: structure of every format and the numbers that break things.
const TOKENS: &[&str] = &[
    "<joint",
    "</joint>",
    "<link",
    "</link>",
    "<inertial>",
    "<mass value=\"",
    "<origin xyz=\"",
    "<axis xyz=\"0 0 0\"/>",
    "type=\"floating\"",
    "type=\"planar\"",
    "<mimic joint=\"j1\"/>",
    "<parent link=\"",
    "<child link=\"",
    "\"",
    "'",
    "=",
    "<",
    ">",
    "/>",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e999",
    "-1e999",
    "1e-320",
    "1e308",
    "-",
    "-1",
    "0",
    "-0",
    "1e9",
    "18446744073709551616",
    "[",
    "]",
    "{",
    "}",
    "[[",
    "]]",
    ",",
    ":",
    ".",
    "#",
    "\n",
    "\r\n",
    "\t",
    " ",
    "\u{0}",
    "\u{feff}",
    "é",
    "[run]\n",
    "[field]\n",
    "[tractor]\n",
    "[sower]\n",
    "kind = \"iso8608\"\n",
    "kind = \"csv\"\n",
    "kind = \"flat\"\n",
    "enabled = false\n",
    "model = \"smooth\"\n",
    "duration",
    "speed",
    "stiffness",
    "mass",
    "track",
    "length",
    "spacing",
    "\"q\"",
    "\"v\"",
    "\"tau\"",
    "\"j1\"",
    "\"j4\"",
    "null",
    "true",
    "distance",
    "left",
    "right",
];

/// Overrides tried on scenarios (the `--set` path).
const OVERRIDES: &[&str] = &[
    "run.duration=1e999",
    "run.speed=-1",
    "run.speed=nan",
    "run.sample_rate=0",
    "run.method=euler",
    "tractor.tyre.stiffness=1e308",
    "tractor.wheel.mass=1e-300",
    "tractor.articulation_angle=0.52",
    "tractor.track=0",
    "field.kind=iso8608",
    "field.class=H",
    "field.length=1e-9",
    "field.spacing=1e-12",
    "field.track=-1",
    "sower.enabled=false",
    "sower=3",
    "run=[1,2]",
    "=1",
    "a..b=1",
    "tractor.tyre.rolling.model=smooth",
];

fn mutate(rng: &mut Rng, seeds: &[Vec<u8>]) -> Vec<u8> {
    let mut b = seeds[rng.below(seeds.len())].clone();
    if rng.below(8) == 0 {
        // Splice: the head of one seed with the tail of another.
        let other = &seeds[rng.below(seeds.len())];
        let cut = rng.below(b.len() + 1);
        let from = rng.below(other.len() + 1);
        b.truncate(cut);
        b.extend_from_slice(&other[from..]);
    }
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(b.len() + 1);
        match rng.below(8) {
            0 if !b.is_empty() => {
                let i = at.min(b.len() - 1);
                b[i] ^= 1 << rng.below(8);
            }
            1 => b.insert(at, rng.next() as u8),
            2 => {
                let end = (at + 1 + rng.below(16)).min(b.len());
                b.drain(at..end);
            }
            3 => {
                // Duplicate a chunk in place.
                let end = (at + 1 + rng.below(64)).min(b.len());
                let chunk = b[at..end].to_vec();
                let to = rng.below(b.len() + 1);
                b.splice(to..to, chunk);
            }
            4 if rng.below(4) == 0 => b.truncate(at),
            5 => {
                // Replace a number (a run of digits) by a token.
                if let Some(p) = b[at..].iter().position(u8::is_ascii_digit) {
                    let s = at + p;
                    let e = b[s..]
                        .iter()
                        .position(|c| !(c.is_ascii_digit() || matches!(c, b'.' | b'e' | b'-')))
                        .map_or(b.len(), |k| s + k);
                    let t = TOKENS[19 + rng.below(14)].as_bytes();
                    b.splice(s..e, t.iter().copied());
                }
            }
            _ => {
                let t = TOKENS[rng.below(TOKENS.len())].as_bytes();
                b.splice(at..at, t.iter().copied());
            }
        }
    }
    b
}

/// Checks an error's `Display` (what `mta` prints after `mta: `): one line, not empty.
fn one_line(what: &str, e: &dyn std::error::Error) -> Result<(), String> {
    let s = e.to_string();
    if s.contains('\n') || s.contains('\r') || s.trim().is_empty() {
        return Err(format!("{what}: error Display is not one line: {s:?}"));
    }
    Ok(())
}

fn manifest() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn chain_2() -> appell::Model {
    appell::urdf::load_urdf(
        manifest().join("tests/data/trees/chain_2.urdf"),
        appell::urdf::RootJoint::Fixed,
    )
    .expect("chain_2 loads")
}

/// The URDF target: parse, then the dynamics at a random state.
fn check_urdf(input: &[u8], rng: &mut Rng) -> Result<(), String> {
    let text = String::from_utf8_lossy(input);
    let root = if rng.below(4) == 0 {
        appell::urdf::RootJoint::Free
    } else {
        appell::urdf::RootJoint::Fixed
    };
    let model = match appell::urdf::parse_urdf(&text, root) {
        Ok(m) => m,
        Err(e) => return one_line("parse_urdf", &e),
    };
    let mut draw = |n: usize, scale: f64| (0..n).map(|_| rng.uniform(-scale, scale)).collect();
    let state = StateVectors {
        q: draw(model.nq(), 3.0),
        v: draw(model.nu(), 3.0),
        tau: draw(model.nu(), 10.0),
    };
    match mta::inspect::inspect(&model, &state) {
        Ok(_) => Ok(()),
        Err(e) => one_line("inspect", &e),
    }
}

/// The scenario target: resolve (with an override now and then), build the assembly and
/// its initial state.
fn check_scenario(input: &[u8], rng: &mut Rng) -> Result<(), String> {
    let text = String::from_utf8_lossy(input);
    let overrides: Vec<&str> = if rng.below(4) == 0 {
        vec![OVERRIDES[rng.below(OVERRIDES.len())]]
    } else {
        vec![]
    };
    let file = manifest().join("scenarios/fuzzed.toml");
    let resolved = match Scenario::load_str(&text, &file, manifest(), &overrides) {
        Ok(r) => r,
        Err(e) => return one_line("Scenario::load_str", &e),
    };
    let assembly = match resolved.assembly() {
        Ok(a) => a,
        Err(e) => return one_line("assembly", &e),
    };
    match assembly.initial_state(resolved.terrain.as_ref()) {
        Ok(s) if s.q.iter().chain(&s.v).all(|x| x.is_finite()) => Ok(()),
        Ok(s) => Err(format!("initial state not finite: {s:?}")),
        Err(e) => one_line("initial_state", &e),
    }
}

/// The state-file target (against `chain_2`).
fn check_state(input: &[u8], model: &appell::Model) -> Result<(), String> {
    let file: StateFile = match serde_json::from_slice(input) {
        Ok(f) => f,
        Err(source) => {
            // As `mta` reports it.
            let e = mta::error::CliError::Json {
                path: "fuzzed.json".into(),
                source,
            };
            return one_line("StateFile", &e);
        }
    };
    match file.to_vectors(model) {
        Ok(v) => {
            let ok = v.q.len() == model.nq()
                && v.v.len() == model.nu()
                && v.q.iter().chain(&v.v).chain(&v.tau).all(|x| x.is_finite());
            if ok {
                Ok(())
            } else {
                Err(format!("bad vectors {v:?}"))
            }
        }
        Err(e) => one_line("to_vectors", &e),
    }
}

/// The profile CSV target.
fn check_profile(input: &[u8]) -> Result<(), String> {
    match TwoTrackSamples::from_reader(input, "fuzzed.csv") {
        Ok(s) => {
            let ok = s.distance.len() == s.left.len()
                && s.left.len() == s.right.len()
                && s.distance.windows(2).all(|w| w[0] < w[1])
                && s.left.iter().chain(&s.right).all(|x| x.is_finite());
            if ok {
                Ok(())
            } else {
                Err(format!("bad samples {s:?}"))
            }
        }
        Err(e) => one_line("TwoTrackSamples", &e),
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Target {
    Urdf,
    Scenario,
    State,
    Profile,
}

impl Target {
    fn name(self) -> &'static str {
        match self {
            Self::Urdf => "urdf",
            Self::Scenario => "scenario",
            Self::State => "state",
            Self::Profile => "profile",
        }
    }
    fn ext(self) -> &'static str {
        match self {
            Self::Urdf => "urdf",
            Self::Scenario => "toml",
            Self::State => "json",
            Self::Profile => "csv",
        }
    }
    fn from_name(name: &str) -> Option<Self> {
        [Self::Urdf, Self::Scenario, Self::State, Self::Profile]
            .into_iter()
            .find(|t| t.name() == name)
    }
}

/// Runs one input through its target; a panic becomes an `Err` with its message.
fn check(target: Target, input: &[u8], rng: &mut Rng, model: &appell::Model) -> Result<(), String> {
    let r = catch_unwind(AssertUnwindSafe(|| match target {
        Target::Urdf => check_urdf(input, rng),
        Target::Scenario => check_scenario(input, rng),
        Target::State => check_state(input, model),
        Target::Profile => check_profile(input),
    }));
    match r {
        Ok(r) => r,
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(format!("panicked: {msg}"))
        }
    }
}

fn read_seeds(files: &[PathBuf]) -> Vec<Vec<u8>> {
    files
        .iter()
        .map(|f| std::fs::read(f).unwrap_or_else(|e| panic!("{}: {e}", f.display())))
        .collect()
}

fn seeds(target: Target) -> Vec<Vec<u8>> {
    let m = manifest();
    match target {
        Target::Urdf => read_seeds(
            &[
                "tests/data/trees/chain_1.urdf",
                "tests/data/trees/chain_2.urdf",
                "tests/data/trees/chain_3.urdf",
                "tests/data/trees/tree_5.urdf",
                "tests/data/trees/panda.urdf",
                "tests/data/chains/chain_rev_1.urdf",
                "tests/data/chains/chain_rev_2.urdf",
            ]
            .map(|p| m.join(p)),
        ),
        Target::Scenario => {
            let mut s = read_seeds(
                &[
                    "scenarios/assembly-ploughed.toml",
                    "scenarios/assembly-seedbed.toml",
                    "scenarios/tractor-ploughed.toml",
                    "scenarios/tractor-seedbed.toml",
                ]
                .map(|p| m.join(p)),
            );
            for text in [
                "[field]\nkind = \"iso8608\"\nclass = \"C\"\nseed = 7\nlength = 50.0\n",
                "[field]\nkind = \"csv\"\npath = \"crates/mta-models/tests/data/terrain_ok.csv\"\n\
                 [sower]\nenabled = false\n",
                "[run]\nspeed = 1.5\nduration = 2\n[field]\nkind = \"flat\"\nheight = 0.1\n\
                 [tractor]\narticulation_angle = 0.1\ntyre.stiffness = 500e3\n",
                "[tractor]\ntyre.rolling.model = \"smooth\"\n",
            ] {
                s.push(text.as_bytes().to_vec());
            }
            s
        }
        Target::State => [
            r#"{"q": {"j1": 0.5}, "v": {"j4": -1.0}}"#,
            r#"{"q": {"j1": 0.1, "j4": 0.2}, "v": {"j1": 1e-3, "j4": 2}, "tau": {"j1": 0}}"#,
            "{\n  \"tau\": {\"j4\": -3.5e2}\n}\n",
            "{}",
        ]
        .map(|s| s.as_bytes().to_vec())
        .to_vec(),
        Target::Profile => {
            let mut s = read_seeds(&[m.join("crates/mta-models/tests/data/terrain_ok.csv")]);
            s.push(b"# measured\nDistance , Right, Left\n0,0,0\n0.5,1e-3,-2e-3\n1,0,0\n".to_vec());
            s
        }
    }
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn fuzz(target: Target, salt: u64) {
    let iters = env_u64("MTA_FUZZ_ITERS", 2000);
    let seed = env_u64("MTA_FUZZ_SEED", 0x5eed_f022) ^ salt;
    let seeds = seeds(target);
    let model = chain_2();
    let mut rng = Rng::new(seed);
    let started = std::time::Instant::now();
    // The seeds themselves are valid inputs.
    for s in &seeds {
        check(target, s, &mut rng, &model).unwrap_or_else(|e| {
            panic!(
                "{}: seed fails: {e}\n{}",
                target.name(),
                String::from_utf8_lossy(s)
            )
        });
    }
    let mut errors = 0usize;
    for i in 0..iters {
        let input = mutate(&mut rng, &seeds);
        let mut ok = check(target, &input, &mut Rng::new(rng.next()), &model);
        if let Ok(()) = ok {
            continue;
        }
        errors += 1;
        if let Err(e) = ok.as_mut() {
            let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz_inputs");
            std::fs::create_dir_all(&dir).unwrap();
            let path = dir.join(format!("{}-{i}.{}", target.name(), target.ext()));
            std::fs::write(&path, &input).unwrap();
            eprintln!(
                "{} iteration {i}: {e}\n  input: {}",
                target.name(),
                path.display()
            );
        }
        if errors >= 5 {
            break;
        }
    }
    eprintln!(
        "{}: {iters} inputs in {:.1} s, {errors} failures",
        target.name(),
        started.elapsed().as_secs_f64()
    );
    assert_eq!(
        errors,
        0,
        "{}: failing inputs written (see above)",
        target.name()
    );
}

#[test]
fn fuzz_urdf() {
    fuzz(Target::Urdf, 1);
}

#[test]
fn fuzz_scenario() {
    fuzz(Target::Scenario, 2);
}

#[test]
fn fuzz_state() {
    fuzz(Target::State, 3);
}

#[test]
fn fuzz_profile() {
    fuzz(Target::Profile, 4);
}

/// Every input in `tests/data/fuzz-regressions/` passes its target.
#[test]
fn regressions_replay() {
    let dir = manifest().join("tests/data/fuzz-regressions");
    let model = chain_2();
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("tests/data/fuzz-regressions exists") {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let Some(target) = name.split('-').next().and_then(Target::from_name) else {
            continue;
        };
        let input = std::fs::read(&path).unwrap();
        // Replay under several random states (the URDF and scenario targets draw them).
        for s in 1..=8 {
            check(target, &input, &mut Rng::new(s), &model)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
        n += 1;
    }
    eprintln!("{n} regression inputs replayed");
}
