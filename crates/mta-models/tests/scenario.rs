//! Scenario files: presets, deep merge, `--set` overrides, typed errors naming the key, the
//! resolved table, and the headline figures.

use std::path::{Path, PathBuf};

use appell::simulation::Method;
use mta_models::params::{SowerParams, TractorParams};
use mta_models::scenario::headline::{TimeSeries, headline};
use mta_models::scenario::{Origin, ResolvedScenario, Scenario, ScenarioError};
use mta_models::terrain::TerrainConfig;
use mta_models::tyre::{RollingResistance, Traction};

const NO: [&str; 0] = [];

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn load(name: &str, overrides: &[&str]) -> Result<ResolvedScenario, ScenarioError> {
    Scenario::load(scenarios().join(name), overrides)
}

fn load_str(text: &str, overrides: &[&str]) -> Result<ResolvedScenario, ScenarioError> {
    Scenario::load_str(text, Path::new("test.toml"), Path::new("."), overrides)
}

/// The error of loading the shipped scenario `name` with `overrides`.
fn load_err(name: &str, overrides: &[&str]) -> ScenarioError {
    match load(name, overrides) {
        Ok(_) => panic!("accepted: {name} {overrides:?}"),
        Err(e) => e,
    }
}

fn err(text: &str, overrides: &[&str]) -> ScenarioError {
    match load_str(text, overrides) {
        Ok(_) => panic!("accepted: {text} {overrides:?}"),
        Err(e) => e,
    }
}

const TRACTOR: &str = "[tractor]\npreset = \"KhTZ-242K\"\n";

#[test]
fn shipped_scenarios_resolve_to_the_presets() {
    for (name, sower, kind) in [
        ("tractor-seedbed.toml", false, "paper-seedbed"),
        ("tractor-ploughed.toml", false, "paper-ploughed"),
        ("assembly-seedbed.toml", true, "paper-seedbed"),
        ("assembly-ploughed.toml", true, "paper-ploughed"),
    ] {
        let s = load(name, &NO).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(s.tractor, TractorParams::khtz_242k(), "{name}");
        assert_eq!(s.tractor_preset, "KhTZ-242K");
        if sower {
            assert_eq!(s.sower, Some(SowerParams::vega_8_profi()), "{name}");
            assert_eq!(s.sower_preset, Some("Vega-8 Profi"));
        } else {
            assert_eq!(s.sower, None, "{name}");
        }
        assert_eq!(s.run.speed, 2.8);
        assert_eq!(s.run.duration, 20.0);
        assert_eq!(s.run.sample_rate, 200.0);
        assert_eq!(s.run.method, Method::Auto);
        assert_eq!(s.run.rtol, 1e-6);
        assert_eq!(s.settle(), 2.0);
        assert_eq!(s.field.kind(), kind);
        assert_eq!(s.field.track(), Some(TractorParams::khtz_242k().track));
        let cfg = s.assembly_config();
        assert_eq!(cfg.speed, 2.8);
        // The resolved table names every parameter and loads back to the same scenario.
        let text = s.resolved_toml();
        assert!(text.contains("stiffness"), "{text}");
        let again = load_str(&text, &NO).unwrap();
        assert_eq!(again.tractor, s.tractor);
        assert_eq!(again.sower, s.sower);
        assert_eq!(again.run, s.run);
        assert_eq!(again.field, s.field);
        assert_eq!(again.table(), s.table());
        let json = s.to_json();
        assert_eq!(json["tractor"]["tyre"]["stiffness"], 450e3);
        assert_eq!(json["tractor"]["preset"], "KhTZ-242K");
        assert_eq!(json["run"]["duration"], 20.0);
        assert_eq!(json["sower"]["enabled"], sower);
        assert_eq!(json["field"]["kind"], kind);
    }
}

#[test]
fn overrides_take_effect() {
    let s = load(
        "assembly-seedbed.toml",
        &["tractor.articulation_angle=0.1", "run.duration=1"],
    )
    .unwrap();
    assert_eq!(s.tractor.articulation_angle, 0.1);
    assert_eq!(s.run.duration, 1.0);
    assert_eq!(s.settle(), 0.25);
    assert_eq!(s.to_json()["run"]["duration"], 1.0);
    assert_eq!(s.to_json()["tractor"]["articulation_angle"], 0.1);
    // Everything else stays the preset's.
    let mut want = TractorParams::khtz_242k();
    want.articulation_angle = 0.1;
    assert_eq!(s.tractor, want);

    // Integers for numbers, nested keys, strings without quotes, quoted strings.
    let s = load(
        "tractor-seedbed.toml",
        &[
            "tractor.tyre.stiffness=500000",
            "tractor.front.mass=4000.5",
            "run.method=dop853",
            "tractor.lateral=\"magic-formula\"",
            "run.settle=0.5",
        ],
    )
    .unwrap();
    assert_eq!(s.tractor.tyre.stiffness, 500e3);
    assert_eq!(s.tractor.front.mass, 4000.5);
    assert_eq!(s.run.method, Method::Dop853);
    assert_eq!(s.settle(), 0.5);
    assert_eq!(
        s.tractor.lateral,
        mta_models::params::LateralModel::MagicFormula
    );

    // Adding and removing the sower.
    let s = load("tractor-seedbed.toml", &["sower.enabled=true"]).unwrap();
    assert_eq!(s.sower, Some(SowerParams::vega_8_profi()));
    let s = load("assembly-seedbed.toml", &["sower.enabled=false"]).unwrap();
    assert_eq!(s.sower, None);
    assert_eq!(s.to_json()["sower"]["enabled"], false);
    let s = load("assembly-seedbed.toml", &["sower.soil.draft=9000"]).unwrap();
    assert_eq!(s.sower.unwrap().soil.draft, 9000.0);
}

/// An override of a sower key hitches no sower by itself (it used to: `[sower]` created by
/// the override meant a hitched preset sower); `sower.enabled` decides.
#[test]
fn a_sower_override_needs_a_hitched_sower_or_sower_enabled() {
    // No [sower] in the file: refused, naming the first sower key given.
    for overrides in [
        &["sower.frame.mass=3000"][..],
        &["run.speed=2.0", "sower.soil.draft=9000", "sower.rows=6"],
        &["sower={frame={mass=3000}}"],
        &["sower.preset=\"Vega-8 Profi\""],
    ] {
        let e = load_err("tractor-seedbed.toml", overrides);
        assert!(
            matches!(
                &e,
                ScenarioError::SowerNotHitched {
                    disabled: false,
                    ..
                }
            ),
            "{overrides:?}: {e:?}"
        );
        let first = overrides
            .iter()
            .find(|o| o.starts_with("sower"))
            .unwrap()
            .split('=')
            .next()
            .unwrap();
        let key = if first == "sower" {
            "sower.frame.mass"
        } else {
            first
        };
        assert_key(&e, key);
        assert_eq!(e.origin(), Some(Origin::Override));
        let text = e.to_string();
        assert!(
            text.contains(&format!("{key}: the scenario has no sower"))
                && text.contains("add --set sower.enabled=true to hitch one"),
            "{text}"
        );
    }
    // With sower.enabled=true (before or after the other keys): the preset sower, with them.
    for overrides in [
        &["sower.enabled=true", "sower.frame.mass=3000"][..],
        &["sower.frame.mass=3000", "sower.enabled=true"],
        &["sower={enabled=true, frame={mass=3000}}"],
    ] {
        let s = load("tractor-seedbed.toml", overrides).unwrap();
        let mut expected = SowerParams::vega_8_profi();
        expected.frame.mass = 3000.0;
        assert_eq!(s.sower, Some(expected), "{overrides:?}");
    }
    // sower.enabled=false says so explicitly: no sower, its keys still checked.
    let s = load(
        "tractor-seedbed.toml",
        &["sower.enabled=false", "sower.frame.mass=3000"],
    )
    .unwrap();
    assert_eq!(s.sower, None);
    let e = load_err(
        "tractor-seedbed.toml",
        &["sower.enabled=false", "sower.frame.mass=-1"],
    );
    assert_key(&e, "sower.frame.mass");
    // On an assembly: unhitched by sower.enabled=false, its keys overridden as before.
    let s = load("assembly-seedbed.toml", &["sower.enabled=false"]).unwrap();
    assert_eq!(s.sower, None);
    let s = load("assembly-seedbed.toml", &["sower.frame.mass=3000"]).unwrap();
    assert_eq!(s.sower.unwrap().frame.mass, 3000.0);
    // A file whose sower is unhitched (enabled = false): an override alone would change
    // nothing, so it is refused too.
    let off = "[sower]\nenabled = false\n";
    let e = err(off, &["sower.frame.mass=3000"]);
    assert!(
        matches!(&e, ScenarioError::SowerNotHitched { disabled: true, .. }),
        "{e:?}"
    );
    assert!(
        e.to_string().contains(
            "sower.frame.mass: the scenario's sower is unhitched (sower.enabled = false); \
             add --set sower.enabled=true to hitch it"
        ),
        "{e}"
    );
    let s = load_str(off, &["sower.frame.mass=3000", "sower.enabled=true"]).unwrap();
    assert_eq!(s.sower.unwrap().frame.mass, 3000.0);
    // Other overrides, and a sower that is not a table, are as before.
    assert_eq!(load_str(off, &["run.speed=2.0"]).unwrap().sower, None);
    assert!(matches!(
        err(TRACTOR, &["sower=3"]),
        ScenarioError::WrongType { .. }
    ));
    // The resolved table of a run without a sower (sower.enabled = false) loads again, and
    // refuses a sower key alone in the same way.
    let resolved = load("tractor-seedbed.toml", &NO).unwrap().resolved_toml();
    assert_eq!(load_str(&resolved, &NO).unwrap().sower, None);
    assert!(matches!(
        err(&resolved, &["sower.rows=6"]),
        ScenarioError::SowerNotHitched { disabled: true, .. }
    ));
}

#[test]
fn file_keys_deep_merge_over_the_preset() {
    let s = load_str(
        r#"
[tractor]
preset = "khtz-242k"           # case-insensitive
articulation_angle = -0.2
tyre.stiffness = 5.5e5
front.com = [0.8, 1.05]
[tractor.rear]
mass = 3000
[sower]
rows = 6
soil = { depth = 0.04 }
"#,
        &NO,
    )
    .unwrap();
    let p = TractorParams::khtz_242k();
    assert_eq!(s.tractor.articulation_angle, -0.2);
    assert_eq!(s.tractor.tyre.stiffness, 5.5e5);
    assert_eq!(s.tractor.tyre.damping, p.tyre.damping);
    assert_eq!(s.tractor.front.com, [0.8, 1.05]);
    assert_eq!(s.tractor.front.mass, p.front.mass);
    assert_eq!(s.tractor.rear.mass, 3000.0);
    assert_eq!(s.tractor.rear.inertia, p.rear.inertia);
    let sw = s.sower.unwrap();
    assert_eq!(sw.rows, 6);
    assert_eq!(sw.soil.depth, 0.04);
    assert_eq!(sw.soil.draft, SowerParams::vega_8_profi().soil.draft);
    // Absent sections: flat field, default run.
    assert_eq!(s.field, TerrainConfig::Flat { height: 0.0 });
    assert_eq!(s.run.duration, 20.0);
    assert_eq!(s.run.speed, 2.8);
}

#[test]
fn a_changed_model_tag_replaces_the_table() {
    let s = load_str(
        &format!(
            "{TRACTOR}[tractor.tyre.rolling]\nmodel = \"smooth\"\nmu0 = 0.12\nv_max = 0.5\n\
             [tractor.tyre.traction]\nmodel = \"magic-formula\"\nb = 9\nc = 1.6\nmu = 0.55\ne = 0.4\n"
        ),
        &NO,
    )
    .unwrap();
    assert_eq!(
        s.tractor.tyre.rolling,
        RollingResistance::Smooth {
            mu0: 0.12,
            v_max: 0.5
        }
    );
    assert!(matches!(s.tractor.tyre.traction, Traction::MagicFormula(m) if m.b == 9.0));
    // An incomplete variant names its table.
    let e = err(
        &format!("{TRACTOR}tyre.rolling = {{ model = \"smooth\", mu0 = 0.1 }}\n"),
        &NO,
    );
    assert!(
        matches!(&e, ScenarioError::Value { key, message, .. }
            if key == "tractor.tyre.rolling" && message.contains("v_max")),
        "{e}"
    );
}

fn assert_key(e: &ScenarioError, key: &str) {
    assert_eq!(e.key(), Some(key), "{e}");
    let line = e.to_string();
    assert!(line.contains(key), "{line}");
    assert!(!line.contains('\n'), "{line}");
}

#[test]
fn unknown_keys_are_named() {
    let e = err(&format!("{TRACTOR}tyre.stifness = 1\n"), &NO);
    assert!(matches!(e, ScenarioError::UnknownKey { .. }), "{e}");
    assert_eq!(e.origin(), Some(Origin::File), "{e}");
    assert_key(&e, "tractor.tyre.stifness");
    assert!(e.to_string().starts_with("test.toml: "), "{e}");

    let e = load("tractor-seedbed.toml", &["tractor.wheels.mass=3"]).unwrap_err();
    assert!(matches!(e, ScenarioError::UnknownKey { .. }), "{e}");
    assert_eq!(e.origin(), Some(Origin::Override), "{e}");
    assert_key(&e, "tractor.wheels");
    assert!(e.to_string().contains("tractor-seedbed.toml"), "{e}");
    assert!(e.to_string().contains("--set"), "{e}");

    assert_key(&err("[runn]\nduration = 1\n", &NO), "runn");
    assert_key(&err("[run]\nduraton = 1\n", &NO), "run.duraton");
    assert_key(&err("[sower]\nsoil.dept = 1\n", &NO), "sower.soil.dept");
    assert_key(
        &err("[field]\nkind = \"paper-seedbed\"\nclass = \"C\"\n", &NO),
        "field.class",
    );
    assert_key(&err("", &["nothing=1"]), "nothing");
}

#[test]
fn wrong_types_are_named() {
    let e = err(&format!("{TRACTOR}tyre.stiffness = \"soft\"\n"), &NO);
    assert!(matches!(&e, ScenarioError::WrongType { .. }), "{e}");
    assert_key(&e, "tractor.tyre.stiffness");
    assert!(e.to_string().contains("expected a number"), "{e}");
    assert_key(&err(&format!("{TRACTOR}tyre = 3\n"), &NO), "tractor.tyre");
    assert_key(&err("[sower]\nrows = 6.5\n", &NO), "sower.rows");
    assert_key(&err("run = 3\n", &NO), "run");
    assert_key(&err("[sower]\nenabled = \"yes\"\n", &NO), "sower.enabled");
    assert_key(
        &err(&format!("{TRACTOR}hitch = [1.0]\n"), &NO),
        "tractor.hitch",
    );
    // Through --set: a string where a number is expected.
    let e = load("tractor-seedbed.toml", &["run.duration=long"]).unwrap_err();
    assert!(matches!(&e, ScenarioError::WrongType { .. }), "{e}");
    assert_key(&e, "run.duration");
    // Names the typed parameters reject.
    let e = err(&format!("{TRACTOR}lateral = \"sideways\"\n"), &NO);
    assert!(matches!(&e, ScenarioError::Value { .. }), "{e}");
    assert_key(&e, "tractor.lateral");
    assert_key(&err("[run]\nmethod = \"euler\"\n", &NO), "run.method");
}

#[test]
fn impossible_values_are_named() {
    let e = err(&format!("{TRACTOR}tyre.stiffness = -1\n"), &NO);
    assert!(matches!(&e, ScenarioError::Invalid { .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "test.toml: tractor.tyre.stiffness: must be positive, got -1"
    );
    let e = load("tractor-seedbed.toml", &["tractor.tyre.stiffness=nan"]).unwrap_err();
    assert!(
        matches!(&e, ScenarioError::Invalid { value, .. } if value.is_nan()),
        "{e}"
    );
    assert_key(&e, "tractor.tyre.stiffness");
    let e = load("tractor-seedbed.toml", &["run.duration=-1"]).unwrap_err();
    assert!(matches!(&e, ScenarioError::Invalid { .. }), "{e}");
    assert_key(&e, "run.duration");
    for (text, key) in [
        ("[run]\nspeed = 0\n", "run.speed"),
        ("[run]\nsample_rate = 0\n", "run.sample_rate"),
        ("[run]\nduration = inf\n", "run.duration"),
        ("[run]\nduration = 1\nsettle = 1\n", "run.settle"),
        ("[tractor]\nfront.mass = 0\n", "tractor.front.mass"),
        ("[tractor]\nwheel.mass = -250\n", "tractor.wheel.mass"),
        (
            "[tractor]\ntyre.free_radius = 0\n",
            "tractor.tyre.free_radius",
        ),
        ("[tractor]\ntyre.damping = -1\n", "tractor.tyre.damping"),
        (
            "[tractor]\narticulation_angle = 0.53\n",
            "tractor.articulation_angle",
        ),
        (
            "[tractor]\narticulation_angle = -0.6\n",
            "tractor.articulation_angle",
        ),
        (
            "[tractor]\nrear.inertia = [1.0, 1.0, 3.0]\n",
            "tractor.rear.inertia",
        ),
        ("[tractor]\ntrack = -1.86\n", "tractor.track"),
        ("[sower]\nframe.mass = -1\n", "sower.frame.mass"),
        ("[sower]\ntyre.stiffness = 0\n", "sower.tyre.stiffness"),
        ("[sower]\nrows = 0\n", "sower.rows"),
        ("[sower]\nrows = -3\n", "sower.rows"),
        ("[sower]\nsoil.depth = 0\n", "sower.soil.depth"),
        ("[sower]\nsoil.footprint = -1\n", "sower.soil.footprint"),
        (
            "[tractor]\ntyre.patch_length = -0.1\n",
            "tractor.tyre.patch_length",
        ),
        ("[tractor]\ndriveline_lock = -1\n", "tractor.driveline_lock"),
        (
            "[field]\nkind = \"paper-ploughed\"\ntrack = 0\n",
            "field.track",
        ),
        ("[field]\nkind = \"flat\"\nheight = nan\n", "field.height"),
        // Geometry: centres of mass and the hitch above the ground, axles below the tyres'
        // free radii (else the wheels never carry the machine).
        ("[tractor]\nfront.com = [0.75, -1.0]\n", "tractor.front.com"),
        ("[tractor]\nrear.com = [-0.85, 0.0]\n", "tractor.rear.com"),
        ("[sower]\nframe.com = [-5.6, -0.1]\n", "sower.frame.com"),
        ("[tractor]\nhitch = [-3.0, -1.0]\n", "tractor.hitch"),
        ("[tractor]\naxle_height = 2.0\n", "tractor.axle_height"),
        ("[tractor]\naxle_height = 0.75\n", "tractor.axle_height"),
        ("[sower]\naxle_height = 1.0\n", "sower.axle_height"),
        ("[tractor]\ntyre.free_radius = 0.6\n", "tractor.axle_height"),
    ] {
        let e = err(text, &NO);
        assert_key(&e, key);
    }
    // A relation of two keys is blamed on the one `--set` changed.
    let e = load("tractor-seedbed.toml", &["tractor.tyre.free_radius=0.6"]).unwrap_err();
    assert_key(&e, "tractor.tyre.free_radius");
    assert!(e.to_string().contains("must exceed axle_height"), "{e}");
    let e = load("tractor-seedbed.toml", &["tractor.axle_height=0.8"]).unwrap_err();
    assert_key(&e, "tractor.axle_height");
    // The step and sample bounds relate run.duration to run.max_step and run.sample_rate.
    for (set, key) in [
        ("run.duration=1e7", "run.duration"),
        ("run.max_step=1e-9", "run.max_step"),
        ("run.sample_rate=1e8", "run.sample_rate"),
    ] {
        let e = load("tractor-seedbed.toml", &[set]).unwrap_err();
        assert_key(&e, key);
    }
    let e = load(
        "tractor-seedbed.toml",
        &["run.duration=1e6", "run.max_step=1"],
    )
    .unwrap_err();
    assert_key(&e, "run.duration");
    assert!(e.to_string().contains("output samples"), "{e}");
    // So do the ISO 8608 band and grid.
    for (set, key) in [
        ("field.n_min=3", "field.n_min"),
        ("field.n_max=1e6", "field.n_max"),
        ("field.length=0.1", "field.length"),
        ("field.spacing=1e-9", "field.spacing"),
    ] {
        let e = load(
            "tractor-seedbed.toml",
            &["field.kind=\"iso8608\"", "field.class=\"C\"", set],
        )
        .unwrap_err();
        assert_key(&e, key);
    }
    // 29.9° is inside the range.
    load_str("[tractor]\narticulation_angle = 0.5218\n", &NO).unwrap();
}

#[test]
fn a_non_monotone_skid_polynomial_is_rejected() {
    let e = err(&format!("{TRACTOR}tyre.traction.a1 = -1e-5\n"), &NO);
    assert!(matches!(&e, ScenarioError::Skid { .. }), "{e}");
    assert_key(&e, "tractor.tyre.traction");
    assert!(e.to_string().contains("not increasing"), "{e}");
}

#[test]
fn unknown_presets_and_field_kinds() {
    let e = err("[tractor]\npreset = \"MTZ-80\"\n", &NO);
    assert!(
        matches!(&e, ScenarioError::UnknownPreset { value, .. } if value == "MTZ-80"),
        "{e}"
    );
    assert_key(&e, "tractor.preset");
    assert_key(&err("[sower]\npreset = \"Vega-12\"\n", &NO), "sower.preset");
    let e = load("tractor-seedbed.toml", &["field.kind=gravel"]).unwrap_err();
    assert!(
        matches!(&e, ScenarioError::UnknownFieldKind { value, origin: Origin::Override, .. }
            if value == "gravel"),
        "{e}"
    );
    assert_key(&e, "field.kind");
    assert_key(&err("[field]\ntrack = 2\n", &NO), "field.kind");
    assert_key(&err("[field]\nkind = \"iso8608\"\n", &NO), "field.class");
    assert_key(
        &err("[field]\nkind = \"iso8608\"\nclass = \"Z\"\n", &NO),
        "field.class",
    );
    assert_key(&err("[field]\nkind = \"csv\"\n", &NO), "field.path");
}

#[test]
fn syntax_and_override_errors() {
    let e = err("[run]\nduration = = 3\n", &NO);
    assert!(matches!(&e, ScenarioError::Syntax { line: 2, .. }), "{e}");
    assert!(!e.to_string().contains('\n'), "{e}");
    assert!(matches!(
        err("", &["run.duration"]),
        ScenarioError::BadOverride { .. }
    ));
    assert!(matches!(
        err("", &["run..duration=1"]),
        ScenarioError::BadOverride { .. }
    ));
    // A scalar on the way of an override.
    assert_key(&err("", &["run.duration.x=1"]), "run.duration");
    let e = Scenario::load("/nonexistent/scenario.toml", &NO).unwrap_err();
    assert!(matches!(e, ScenarioError::Io { .. }));
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mta-scenario-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn fields_not_shipped_resolve_and_build() {
    let s = load_str(
        "[field]\nkind = \"iso8608\"\nclass = \"b\"\nseed = 42\nlength = 100\nspacing = 0.05\n",
        &NO,
    )
    .unwrap();
    match &s.field {
        TerrainConfig::Iso8608 {
            class,
            seed,
            length,
            spacing,
            track,
            ..
        } => {
            assert_eq!(class, "B");
            assert_eq!(*seed, 42);
            assert_eq!(*length, 100.0);
            assert_eq!(*spacing, Some(0.05));
            assert_eq!(*track, 1.86);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(s.to_json()["field"]["seed"], 42);
    let h = s.terrain.h(3.0, 0.93);
    assert!(h.is_finite());
    // The field's track follows the tractor's unless given.
    let s = load_str(
        "[tractor]\ntrack = 2.0\n[field]\nkind = \"paper-seedbed\"\n",
        &NO,
    )
    .unwrap();
    assert_eq!(s.field.track(), Some(2.0));

    // A CSV profile next to the scenario file, referenced relatively.
    let dir = temp_dir("csv");
    let mut csv = String::from("distance,left,right\n");
    for i in 0..=200 {
        let x = i as f64 * 0.5;
        csv.push_str(&format!("{x},{},{}\n", 0.01 * (x).sin(), 0.01 * (x).cos()));
    }
    std::fs::write(dir.join("profile.csv"), csv).unwrap();
    let file = dir.join("csv-field.toml");
    std::fs::write(
        &file,
        "[run]\nduration = 1\n[field]\nkind = \"csv\"\npath = \"profile.csv\"\n",
    )
    .unwrap();
    let s = Scenario::load(&file, &NO).unwrap();
    match &s.field {
        TerrainConfig::Csv { path, .. } => {
            assert!(path.is_absolute(), "{}", path.display());
            assert!(path.ends_with("profile.csv"));
        }
        other => panic!("{other:?}"),
    }
    assert!((s.terrain.h(10.0, 0.93) - 0.01 * 10f64.sin()).abs() < 1e-3);
    // A missing CSV file names field.path.
    let e = Scenario::load(&file, &["field.path=missing.csv"]).unwrap_err();
    assert_key(&e, "field.path");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn headline_of_synthetic_signals() {
    let fs = 200.0;
    let mut names = vec!["t".to_string()];
    for q in ["roll", "pitch", "yaw", "vx", "vy", "az"] {
        names.push(format!("tractor.{q}"));
    }
    for q in ["omega", "rd", "fz", "fx", "fy", "slip"] {
        names.push(format!("wheel.fl.{q}"));
    }
    let mut ts = TimeSeries::new(names, fs);
    let tau = std::f64::consts::TAU;
    for n in 0..4000 {
        let t = n as f64 / fs;
        let fz = if n % 100 == 0 { 0.0 } else { 2e4 };
        ts.push(
            t,
            &[
                0.07 * (tau * t / 0.63).sin(),
                0.03 * (tau * t / 0.66).sin(),
                0.0,
                2.8,
                0.0,
                2.0 * (tau * 15.9 * t).sin() + 0.5 * (tau * 35.3 * t).sin(),
                4.0,
                0.72,
                fz,
                1e3,
                0.0,
                0.05,
            ],
        );
    }
    let h = headline(&ts, 2.0);
    assert_eq!(h.window.samples, 3600);
    assert!((h.mean_forward_speed.unwrap() - 2.8).abs() < 1e-12);
    assert_eq!(h.max_abs_yaw, Some(0.0));
    let roll = h.tractor.roll;
    assert!((roll.amplitude.unwrap() - 0.07).abs() < 1e-3, "{roll:?}");
    assert!((roll.period.unwrap() - 0.63).abs() < 0.01, "{roll:?}");
    assert!((h.tractor.pitch.period.unwrap() - 0.66).abs() < 0.01);
    let az = &h.tractor.az;
    let rms = (2.0f64 * 2.0 / 2.0 + 0.25 / 2.0).sqrt();
    assert!((az.rms.unwrap() - rms).abs() < 1e-2, "{az:?}");
    assert!(az.wk_rms.unwrap() > 0.0 && az.wk_rms.unwrap() < az.rms.unwrap());
    assert!(az.vdv.unwrap() > 0.0);
    assert!(!az.psd_peaks.is_empty() && az.psd_peaks.len() <= 4);
    let top = az
        .psd_peaks
        .iter()
        .max_by(|a, b| a.density.total_cmp(&b.density))
        .unwrap();
    assert!((top.frequency - 15.9).abs() < 0.1, "{:?}", az.psd_peaks);
    assert!(az.psd_peaks.iter().all(|p| p.frequency >= 10.0));
    assert!(h.sower.is_none());
    assert_eq!(h.rd_min, Some(0.72));
    assert_eq!(h.rd_max, Some(0.72));
    assert_eq!(h.wheel_spin_mean, Some(4.0));
    assert!((h.liftoff_time - 36.0 / fs).abs() < 1e-12);
    assert!((h.tyre_force_max.unwrap() - (4e8f64 + 1e6).sqrt()).abs() < 1e-6);
    assert!((h.wheels["fl"].slip_mean.unwrap() - 0.05).abs() < 1e-12);
}

/// In a turn the centre of mass does not move along the front half-frame's heading: the
/// headline speed is the speed along the path (here 2.8 m/s on a circle, the heading 0.25 rad
/// ahead of the velocity, as at ψ = 0.5), signed by the heading (negative when backing).
#[test]
fn headline_speed_is_along_the_path() {
    let fs = 50.0;
    let names = ["t", "tractor.yaw", "tractor.vx", "tractor.vy"].map(String::from);
    for (sign, want) in [(1.0, 2.8), (-1.0, -2.8)] {
        let mut ts = TimeSeries::new(names.to_vec(), fs);
        for n in 0..500 {
            let t = n as f64 / fs;
            let course = 0.2 * t;
            let v = sign * 2.8;
            ts.push(t, &[course + 0.25, v * course.cos(), v * course.sin()]);
        }
        let h = headline(&ts, 2.0);
        let got = h.mean_forward_speed.unwrap();
        assert!((got - want).abs() < 1e-12, "{got}");
    }
}

/// A window of one sample (a run of one sample period) has an rms and a mean but no
/// oscillation: amplitude, period, weighted rms and VDV are `None` (null in summary.json),
/// not 0.
#[test]
fn a_one_sample_window_has_no_oscillation_figures() {
    let names = ["t", "tractor.roll", "tractor.pitch", "tractor.az"].map(String::from);
    let mut ts = TimeSeries::new(names.to_vec(), 200.0);
    ts.push(0.0, &[0.01, 0.02, 0.065]);
    let h = headline(&ts, 2.0);
    assert_eq!(h.window.samples, 1);
    let f = &h.tractor;
    assert_eq!(f.roll.amplitude, None);
    assert_eq!(f.pitch.amplitude, None);
    assert_eq!(f.roll.period, None);
    assert_eq!(f.az.rms, Some(0.065));
    assert_eq!(f.az.wk_rms, None);
    assert_eq!(f.az.vdv, None);
    // Two samples do oscillate (no settling time left out).
    ts.push(0.005, &[0.03, 0.02, 0.0]);
    let h = headline(&ts, 0.0);
    assert_eq!(h.window.samples, 2);
    assert!((h.tractor.roll.amplitude.unwrap() - 0.01).abs() < 1e-15);
    assert!(h.tractor.az.wk_rms.is_some());
}

#[test]
fn an_inline_table_override_merges_into_the_table() {
    let file = "[run]\nduration = 1\nspeed = 2.8\n\
                [tractor]\ngovernor_gain = 10\ntyre.stiffness = 5e5\ntyre.damping = 900\n";
    // Each inline table resolves exactly as the dotted overrides of its leaves.
    for (inline, dotted) in [
        (&["run={speed=3.0}"][..], &["run.speed=3.0"][..]),
        (
            &["tractor={governor_gain=1000}"],
            &["tractor.governor_gain=1000"],
        ),
        (
            &["tractor={tyre={damping=100}, wheel={mass=300}}"],
            &["tractor.tyre.damping=100", "tractor.wheel.mass=300"],
        ),
        (
            &["tractor.tyre={damping=100}"],
            &["tractor.tyre.damping=100"],
        ),
        (
            &["sower={enabled=true, rows=6}"],
            &["sower.enabled=true", "sower.rows=6"],
        ),
        // A changed `model` tag still replaces the preset's table.
        (
            &["tractor.tyre.rolling={model=\"smooth\", mu0=0.12, v_max=0.5}"],
            &[
                "tractor.tyre.rolling.model=smooth",
                "tractor.tyre.rolling.mu0=0.12",
                "tractor.tyre.rolling.v_max=0.5",
            ],
        ),
        (&["run={}"], &[]),
    ] {
        let a = load_str(file, inline).unwrap_or_else(|e| panic!("{inline:?}: {e}"));
        let b = load_str(file, dotted).unwrap();
        assert_eq!(a.run, b.run, "{inline:?}");
        assert_eq!(a.tractor, b.tractor, "{inline:?}");
        assert_eq!(a.sower, b.sower, "{inline:?}");
        assert_eq!(a.table(), b.table(), "{inline:?}");
    }
    // The file's keys beside the overridden one stay.
    let s = load_str(file, &["run={speed=3.0}", "tractor={governor_gain=1000}"]).unwrap();
    assert_eq!(s.run.speed, 3.0);
    assert_eq!(s.run.duration, 1.0);
    assert_eq!(s.tractor.governor_gain, 1000.0);
    assert_eq!(s.tractor.tyre.stiffness, 5e5);
    assert_eq!(s.tractor.tyre.damping, 900.0);
    assert_eq!(s.to_json()["run"]["duration"], 1.0);
    assert_eq!(s.to_json()["tractor"]["tyre"]["stiffness"], 5e5);
    let again = load_str(&s.resolved_toml(), &NO).unwrap();
    assert_eq!(again.table(), s.table());
    // An inline table naming another variant of a table the file wrote replaces the file's
    // variant (its keys would be unknown to the new one); the same variant merges.
    let tagged = "[tractor.tyre.rolling]\nmodel = \"constant\"\nmu = 0.12\n";
    let s = load_str(
        tagged,
        &["tractor.tyre.rolling={model=\"smooth\", mu0=0.1, v_max=0.5}"],
    )
    .unwrap();
    assert_eq!(
        s.to_json()["tractor"]["tyre"]["rolling"],
        serde_json::json!({"model": "smooth", "mu0": 0.1, "v_max": 0.5})
    );
    let s = load_str(
        tagged,
        &["tractor.tyre.rolling={model=\"constant\", mu=0.2}"],
    )
    .unwrap();
    assert_eq!(s.to_json()["tractor"]["tyre"]["rolling"]["mu"], 0.2);

    // Errors inside an inline table name the leaf and say `--set`; the file's own keys
    // beside it are still the file's.
    let e = err(file, &["run={duration=-1}"]);
    assert!(matches!(e, ScenarioError::Invalid { .. }), "{e}");
    assert_eq!(e.origin(), Some(Origin::Override), "{e}");
    assert_key(&e, "run.duration");
    let e = err("[run]\nduration = -1\n", &["run={speed=3.0}"]);
    assert!(matches!(e, ScenarioError::Invalid { .. }), "{e}");
    assert_eq!(e.origin(), Some(Origin::File), "{e}");
    assert_key(&e, "run.duration");
    let e = err(file, &["tractor={wheels={mass=3}}"]);
    assert!(matches!(e, ScenarioError::UnknownKey { .. }), "{e}");
    assert_eq!(e.origin(), Some(Origin::Override), "{e}");
    assert_key(&e, "tractor.wheels");
    // A scalar on the way, as for `run.duration.x=1`.
    assert_key(&err(file, &["run={duration={x=1}}"]), "run.duration");
    assert_key(&err(file, &["run.duration.x=1"]), "run.duration");
}

/// A field key that only the overridden `field.kind` requires is reported as missing with
/// the tag of the kind's origin.
#[test]
fn a_key_required_by_an_overridden_field_kind_says_so() {
    for (kind, key) in [("iso8608", "field.class"), ("csv", "field.path")] {
        let e = load_err("tractor-seedbed.toml", &[&format!("field.kind={kind}")]);
        assert_key(&e, key);
        let line = e.to_string();
        assert!(line.contains(&format!("field.kind = {kind}")), "{line}");
        assert!(line.ends_with("(from --set)"), "{line}");
        let e = err(&format!("[field]\nkind = \"{kind}\"\n"), &NO);
        assert_key(&e, key);
        assert!(!e.to_string().contains("(from --set)"), "{e}");
    }
}

/// A contact patch longer than the tyre's diameter is refused, naming the key (a patch of
/// 1e24 m once reached the terrain table's lookup and indexed outside it).
#[test]
fn a_contact_patch_longer_than_the_tyre_is_refused() {
    for key in ["tractor.tyre.patch_length", "sower.tyre.patch_length"] {
        let radius = if key.starts_with("tractor") {
            TractorParams::khtz_242k().tyre.free_radius
        } else {
            SowerParams::vega_8_profi().tyre.free_radius
        };
        let at = |x: f64| format!("{key}={x}");
        assert!(
            load("assembly-ploughed.toml", &[&at(2.0 * radius)]).is_ok(),
            "{key}"
        );
        for bad in [2.0 * radius * 1.001, 1e24] {
            let e = load_err("assembly-ploughed.toml", &[&at(bad)]);
            assert_key(&e, key);
            assert!(e.to_string().contains("(from --set)"), "{e}");
        }
    }
}

#[test]
fn wheel_inertias_violating_the_triangle_inequality_are_named() {
    for (set, key) in [
        (
            "tractor.wheel.spin_inertia=100",
            "tractor.wheel.spin_inertia",
        ),
        (
            "sower.wheel.diametral_inertia=1",
            "sower.wheel.diametral_inertia",
        ),
        (
            "tractor.wheel={diametral_inertia=20}",
            "tractor.wheel.diametral_inertia",
        ),
    ] {
        // The assembly: a sower key alone does not hitch one on the tractor's scenario.
        let e = load_err("assembly-seedbed.toml", &[set]);
        assert!(matches!(e, ScenarioError::Invalid { .. }), "{set}: {e}");
        assert_eq!(e.origin(), Some(Origin::Override), "{set}: {e}");
        assert_key(&e, key);
        assert!(e.to_string().contains("triangle inequality"), "{e}");
        assert!(e.to_string().ends_with(" (from --set)"), "{e}");
    }
    let e = err("[tractor]\nwheel.spin_inertia = 100\n", &NO);
    assert!(matches!(e, ScenarioError::Invalid { .. }), "{e}");
    assert_eq!(e.origin(), Some(Origin::File), "{e}");
    assert_key(&e, "tractor.wheel.spin_inertia");
    // At the bound (spin = 2 × diametral = 70 kg m²) the scenario resolves and builds.
    let s = load("tractor-seedbed.toml", &["tractor.wheel.spin_inertia=70"]).unwrap();
    s.assembly().unwrap();
}

#[test]
fn terrain_and_array_element_errors_from_set_say_so() {
    for (sets, key) in [
        (&["field.track=-1"][..], "field.track"),
        (&["field.kind=flat", "field.height=nan"], "field.height"),
        (
            &["field.kind=iso8608", "field.class=C", "field.length=-1"],
            "field.length",
        ),
        (
            &["field.kind=iso8608", "field.class=C", "field.n_min=-1"],
            "field.n_min",
        ),
        (
            &["field.kind=iso8608", "field.class=C", "field.correlation=2"],
            "field.correlation",
        ),
        (
            &["field.kind=iso8608", "field.class=C", "field.spacing=-1"],
            "field.spacing",
        ),
        // A grid too fine for the length: the spacing that makes it so is named.
        (
            &["field.kind=iso8608", "field.class=H", "field.spacing=1e-7"],
            "field.spacing",
        ),
        (&["field.kind=iso8608", "field.class=Z"], "field.class"),
    ] {
        let e = load_err("tractor-seedbed.toml", sets);
        assert!(matches!(e, ScenarioError::Terrain { .. }), "{sets:?}: {e}");
        assert_eq!(e.origin(), Some(Origin::Override), "{sets:?}: {e}");
        assert_key(&e, key);
        assert!(e.to_string().ends_with(" (from --set)"), "{e}");
    }
    // The same value in the file is the file's.
    let e = err("[field]\nkind = \"paper-seedbed\"\ntrack = -1\n", &NO);
    assert!(matches!(e, ScenarioError::Terrain { .. }), "{e}");
    assert_eq!(e.origin(), Some(Origin::File), "{e}");
    assert!(!e.to_string().contains("--set"), "{e}");

    // An array element.
    let e = load_err(
        "tractor-seedbed.toml",
        &["tractor.front.inertia=[\"a\",1,1]"],
    );
    assert!(matches!(e, ScenarioError::WrongType { .. }), "{e}");
    assert_eq!(e.origin(), Some(Origin::Override), "{e}");
    assert_key(&e, "tractor.front.inertia[0]");
    assert!(e.to_string().ends_with(" (from --set)"), "{e}");
    let e = err("[tractor]\nfront.inertia = [\"a\", 1, 1]\n", &NO);
    assert!(matches!(e, ScenarioError::WrongType { .. }), "{e}");
    assert_eq!(e.origin(), Some(Origin::File), "{e}");
}
