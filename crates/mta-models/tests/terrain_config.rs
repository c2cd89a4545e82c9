//! Terrain configuration: kebab-case kinds, defaults, typed errors.

use mta_models::terrain::{
    HeightField, LongitudinalProfile, PaperField, TerrainConfig, TerrainError,
};

fn cfg(json: &str) -> TerrainConfig {
    serde_json::from_str(json).unwrap()
}

#[test]
fn every_kind_deserializes_and_builds() {
    let f = cfg(r#"{"kind":"flat","height":0.2}"#).build().unwrap();
    assert_eq!(f.h(1.0, 2.0), 0.2);
    assert_eq!(cfg(r#"{"kind":"flat"}"#), TerrainConfig::default());

    let s = cfg(r#"{"kind":"paper-seedbed"}"#).build().unwrap();
    assert_eq!(s.h(3.0, 0.93), PaperField::Seedbed.left_profile().h(3.0));
    let p = cfg(r#"{"kind":"paper-ploughed","track":2.0}"#)
        .build()
        .unwrap();
    assert_eq!(p.h(3.0, -1.0), PaperField::Ploughed.right_profile().h(3.0));

    let c = cfg(r#"{"kind":"iso8608","class":"c","seed":5,"length":100.0,"correlation":0.5}"#);
    assert_eq!(c.kind(), "iso8608");
    let g = c.build().unwrap();
    assert!(g.h(10.0, 0.0).is_finite());

    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/terrain_ok.csv");
    let m = cfg(&format!(r#"{{"kind":"csv","path":"{path}","track":1.8}}"#))
        .build()
        .unwrap();
    assert!((m.h(0.5, 0.9) - 0.01).abs() < 1e-15);
    let rel = cfg(r#"{"kind":"csv","path":"terrain_ok.csv"}"#)
        .build_relative_to(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data"
        )))
        .unwrap();
    assert!((rel.h(0.5, 0.93) - 0.01).abs() < 1e-15);
}

#[test]
fn serde_round_trip_uses_kebab_case_names() {
    for (c, name) in [
        (TerrainConfig::Flat { height: 0.0 }, "flat"),
        (cfg(r#"{"kind":"paper-seedbed"}"#), "paper-seedbed"),
        (cfg(r#"{"kind":"paper-ploughed"}"#), "paper-ploughed"),
        (cfg(r#"{"kind":"iso8608","class":"A"}"#), "iso8608"),
        (cfg(r#"{"kind":"csv","path":"x.csv"}"#), "csv"),
    ] {
        let text = serde_json::to_string(&c).unwrap();
        assert!(text.contains(&format!(r#""kind":"{name}""#)), "{text}");
        let back: TerrainConfig = serde_json::from_str(&text).unwrap();
        assert_eq!(back, c);
        assert_eq!(c.kind(), name);
    }
}

#[test]
fn unknown_kind_or_field_is_rejected_by_serde() {
    assert!(serde_json::from_str::<TerrainConfig>(r#"{"kind":"mud"}"#).is_err());
    assert!(serde_json::from_str::<TerrainConfig>(r#"{"kind":"flat","heigth":1}"#).is_err());
    assert!(serde_json::from_str::<TerrainConfig>(r#"{"kind":"iso8608"}"#).is_err());
}

#[test]
fn bad_values_name_the_field() {
    let err = |json: &str| match cfg(json).build() {
        Err(e) => e,
        Ok(f) => panic!("{json} built {f:?}"),
    };
    match err(r#"{"kind":"iso8608","class":"Z"}"#) {
        TerrainError::UnknownClass { field, value } => {
            assert_eq!((field, value.as_str()), ("class", "Z"))
        }
        e => panic!("{e:?}"),
    }
    for (json, name) in [
        (r#"{"kind":"paper-seedbed","track":-1.0}"#, "track"),
        (r#"{"kind":"paper-ploughed","track":0.0}"#, "track"),
        (r#"{"kind":"iso8608","class":"B","length":0.0}"#, "length"),
        (r#"{"kind":"iso8608","class":"B","n_min":3.0}"#, "n_max"),
        (
            r#"{"kind":"iso8608","class":"B","correlation":-0.1}"#,
            "correlation",
        ),
        (r#"{"kind":"iso8608","class":"B","track":-2}"#, "track"),
        (r#"{"kind":"csv","path":"x.csv","track":0}"#, "track"),
    ] {
        match err(json) {
            TerrainError::InvalidParameter { field, .. } => assert_eq!(field, name, "{json}"),
            e => panic!("{json}: {e:?}"),
        }
    }
    let e = err(r#"{"kind":"csv","path":"/no/such/terrain.csv"}"#);
    assert!(matches!(e, TerrainError::Io { .. }));
    assert!(e.to_string().contains("/no/such/terrain.csv"));
}
