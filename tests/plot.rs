//! `mta::plot`: figures (PNG, SVG) and animations (GIF) from synthetic data.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::time::Instant;

use mta::plot::{Frame, Panel, PlotError, Series, animation, animation_until, figure};

/// A fresh directory for this test's files, under the target directory.
fn out_dir(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("plot")
        .join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn series(label: &str, n: usize, f: impl Fn(f64) -> f64) -> Series {
    let x: Vec<f64> = (0..n).map(|i| i as f64 * 10.0 / n as f64).collect();
    let y = x.iter().map(|&t| f(t)).collect();
    Series {
        label: label.to_string(),
        x,
        y,
    }
}

fn panels(n: usize) -> Vec<Panel> {
    vec![
        Panel {
            title: "Frame angles".into(),
            x_label: "t, s".into(),
            y_label: "roll, rad".into(),
            series: vec![
                series("roll", n, |t| 0.07 * (2.0 * PI * t / 0.63).sin()),
                series("pitch", n, |t| {
                    0.03 * (-0.2 * t).exp() * (2.0 * PI * t / 0.66).cos()
                }),
            ],
            log_y: false,
        },
        Panel {
            title: "Velocities".into(),
            x_label: "t, s".into(),
            y_label: "v, m/s".into(),
            series: vec![series("v_x", n, |t| 2.8 + 0.1 * (3.0 * t).sin())],
            log_y: false,
        },
        Panel {
            title: "Spectral density".into(),
            x_label: "f, Hz".into(),
            y_label: "PSD, (m/s²)²/Hz".into(),
            series: vec![series("a_z", n, |f| 1.0 / (1.0 + (f - 5.0).powi(2)))],
            log_y: true,
        },
        Panel {
            title: "Wheel spin".into(),
            x_label: "t, s".into(),
            y_label: "ω, rad/s".into(),
            series: (0..4)
                .map(|k| {
                    series(&format!("wheel {k}"), n, move |t| {
                        4.15 + 0.3 * (t + k as f64).sin()
                    })
                })
                .collect(),
            log_y: false,
        },
    ]
}

/// Width and height from a PNG's signature and IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(bytes.len() > 33, "too short for a PNG");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    (w, h)
}

#[test]
fn png_figure_is_written_at_its_size() {
    let dir = out_dir("png");
    let path = dir.join("figure.png");
    figure(&path, "Synthetic", &panels(500)[..2], (900, 700)).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(png_size(&bytes), (900, 700));
    let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .unwrap()
        .to_rgb8();
    assert_eq!(img.dimensions(), (900, 700));
    // Something was drawn: dark text and axes, coloured curves, a white background.
    let dark = img.pixels().filter(|p| p.0.iter().all(|&c| c < 80)).count();
    let white = img.pixels().filter(|p| p.0 == [255, 255, 255]).count();
    let blue = img.pixels().filter(|p| p.0 == [31, 119, 180]).count();
    assert!(dark > 500, "{dark} dark pixels");
    assert!(white > 900 * 700 / 2, "{white} white pixels");
    assert!(blue > 200, "{blue} pixels of the first curve");
}

/// The contents of the SVG's `<text>` elements, trimmed.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|rest| {
            let body = &rest[rest.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

#[test]
fn svg_figure_names_its_axes() {
    let dir = out_dir("svg");
    let path = dir.join("figure.svg");
    figure(&path, "Synthetic SVG", &panels(300), (1000, 800)).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(100)]);
    assert!(svg.contains(r#"width="1000""#) && svg.contains(r#"height="800""#));
    let texts = svg_texts(&svg);
    for text in [
        "t, s",
        "roll, rad",
        "v, m/s",
        "f, Hz",
        "ω, rad/s",
        "Synthetic SVG",
    ] {
        assert!(
            texts.iter().any(|t| t == text),
            "no text {text:?} in {texts:?}"
        );
    }
    // Legends where a panel has several series, and only there.
    let has = |label: &str| texts.iter().any(|t| t == label);
    assert!(has("pitch") && has("wheel 3"));
    assert!(!has("v_x") && !has("a_z"));
}

#[test]
fn empty_and_non_finite_data_do_not_panic() {
    let dir = out_dir("degenerate");
    let nan = Series {
        label: "nan".into(),
        x: vec![0.0, 1.0, f64::NAN, 3.0, 4.0, 5.0],
        y: vec![f64::NAN, 1.0, 2.0, f64::INFINITY, 4.0, f64::NEG_INFINITY],
    };
    let all_nan = Series {
        label: "all nan".into(),
        x: vec![f64::NAN; 10],
        y: vec![f64::NAN; 10],
    };
    let constant = Series {
        label: "constant".into(),
        x: vec![1.0; 5],
        y: vec![0.0; 5],
    };
    let mismatched = Series {
        label: "mismatched".into(),
        x: vec![0.0, 1.0, 2.0],
        y: vec![1.0],
    };
    let empty = Panel {
        title: "".into(),
        x_label: "t, s".into(),
        y_label: "nothing".into(),
        series: vec![],
        log_y: false,
    };
    let degenerate = vec![
        empty.clone(),
        Panel {
            series: vec![Series::default()],
            log_y: true,
            ..empty.clone()
        },
        Panel {
            series: vec![nan.clone(), all_nan.clone()],
            ..empty.clone()
        },
        Panel {
            series: vec![nan, all_nan, constant.clone(), mismatched],
            log_y: true,
            ..empty.clone()
        },
        Panel {
            series: vec![constant],
            ..empty.clone()
        },
    ];
    for ext in ["png", "svg"] {
        let path = dir.join(format!("degenerate.{ext}"));
        figure(&path, "", &degenerate, (800, 900)).unwrap();
        assert!(std::fs::metadata(&path).unwrap().len() > 0);
        let path = dir.join(format!("no_panels.{ext}"));
        figure(&path, "No panels", &[], (400, 300)).unwrap();
        assert!(std::fs::metadata(&path).unwrap().len() > 0);
        let path = dir.join(format!("single_empty.{ext}"));
        figure(&path, "Axes only", std::slice::from_ref(&empty), (400, 300)).unwrap();
    }
    let bytes = std::fs::read(dir.join("single_empty.png")).unwrap();
    assert_eq!(png_size(&bytes), (400, 300));
}

#[test]
fn bad_extensions_and_sizes_are_typed_errors() {
    let dir = out_dir("errors");
    for name in ["figure.jpg", "figure", "figure.gif"] {
        let err = figure(&dir.join(name), "t", &panels(10), (400, 300)).unwrap_err();
        assert!(
            matches!(err, PlotError::UnsupportedExtension { .. }),
            "{name}: {err:?}"
        );
        assert!(err.to_string().contains(".png or .svg"), "{err}");
    }
    assert!(!dir.join("figure.jpg").exists());
    let err = figure(&dir.join("f.png"), "t", &panels(10), (0, 300)).unwrap_err();
    assert!(
        matches!(err, PlotError::InvalidSize { width: 0, .. }),
        "{err:?}"
    );
    let err = animation(&dir.join("a.png"), &frames(2), (400, 300), 50).unwrap_err();
    assert!(
        matches!(err, PlotError::UnsupportedExtension { .. }),
        "{err:?}"
    );
    let err = animation(&dir.join("a.gif"), &[], (400, 300), 50).unwrap_err();
    assert!(matches!(err, PlotError::NoFrames { .. }), "{err:?}");
    // Upper-case extensions are accepted, missing directories created.
    let path = dir.join("sub").join("dir").join("F.PNG");
    figure(&path, "t", &panels(10)[..1], (300, 200)).unwrap();
    assert_eq!(png_size(&std::fs::read(&path).unwrap()), (300, 200));
}

/// A box (tractor) and a smaller box behind it (sower) driving over a wavy ground.
fn frames(n: usize) -> Vec<Frame> {
    let cuboid = |c: [f64; 3], half: [f64; 3], roll: f64| -> Vec<[f64; 3]> {
        // The outline seen from behind and from the side: the box's corners in order.
        [
            [-1.0, -1.0, -1.0],
            [1.0, -1.0, -1.0],
            [1.0, 1.0, -1.0],
            [1.0, 1.0, 1.0],
            [-1.0, 1.0, 1.0],
            [-1.0, -1.0, 1.0],
        ]
        .iter()
        .map(|s| {
            let (y, z) = (s[1] * half[1], s[2] * half[2]);
            let (yr, zr) = (
                y * roll.cos() - z * roll.sin(),
                y * roll.sin() + z * roll.cos(),
            );
            [c[0] + s[0] * half[0], c[1] + yr, c[2] + zr]
        })
        .collect()
    };
    let ground = |phase: f64| -> Vec<[f64; 2]> {
        (0..=200)
            .map(|i| {
                let x = -10.0 + 0.2 * i as f64;
                [x, 0.05 * (x * 2.0 + phase).sin()]
            })
            .collect()
    };
    (0..n)
        .map(|k| {
            let t = k as f64 * 0.05;
            let x = 2.8 * t;
            let roll = 0.07 * (2.0 * PI * t / 0.63).sin();
            Frame {
                t,
                bodies: vec![
                    cuboid([x, 0.0, 1.2], [1.8, 1.0, 0.8], roll),
                    cuboid([x - 4.0, 0.0, 0.8], [1.2, 1.5, 0.4], 0.4 * roll),
                ],
                ground_left: ground(0.0),
                ground_right: ground(1.0),
            }
        })
        .collect()
}

#[test]
fn gif_animation_has_its_frames_and_size() {
    let dir = out_dir("gif");
    let path = dir.join("motion.gif");
    let mut frames = frames(10);
    frames[3].bodies[0][2] = [f64::NAN, 0.0, 0.0];
    frames[4].bodies.push(Vec::new());
    frames[5].ground_right.clear();
    animation(&path, &frames, (800, 400), 80).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert!(bytes.starts_with(b"GIF89a") || bytes.starts_with(b"GIF87a"));
    let w = u16::from_le_bytes([bytes[6], bytes[7]]);
    let h = u16::from_le_bytes([bytes[8], bytes[9]]);
    assert_eq!((w, h), (800, 400));
    // One image descriptor (0x2C after a graphic control extension) per frame.
    let images = bytes.windows(2).filter(|w| w == b"\x00\x2c").count();
    assert!(images >= 10, "{images} image descriptors");
    assert_eq!(bytes.last(), Some(&0x3b), "GIF trailer");
}

#[test]
fn a_stopped_animation_leaves_no_file() {
    let dir = out_dir("gif-stopped");
    let path = dir.join("motion.gif");
    let mut asked = 0;
    let err = animation_until(&path, &frames(10), (400, 300), 80, || {
        asked += 1;
        asked > 3
    })
    .unwrap_err();
    // Asked before each frame: three drawn, stopped before the fourth (t = 0.15 s).
    assert_eq!(asked, 4);
    match err {
        PlotError::Stopped { t, .. } => assert!((t - 0.15).abs() < 1e-12, "{t}"),
        e => panic!("{e:?}"),
    }
    assert!(!path.exists(), "the unfinished GIF is removed");
    // Never stopped: the same file as `animation` draws.
    animation_until(&path, &frames(3), (400, 300), 80, || false).unwrap();
    let again = dir.join("again.gif");
    animation(&again, &frames(3), (400, 300), 80).unwrap();
    assert_eq!(
        std::fs::read(&path).unwrap(),
        std::fs::read(&again).unwrap()
    );
}

#[test]
fn four_panels_of_4000_points_are_fast() {
    let dir = out_dir("speed");
    let panels = panels(4000);
    let start = Instant::now();
    figure(&dir.join("big.png"), "Four panels", &panels, (1400, 1000)).unwrap();
    let elapsed = start.elapsed();
    // Well under a second in release; generous here for debug builds and busy machines.
    assert!(elapsed.as_secs_f64() < 5.0, "{elapsed:?}");
    eprintln!("4 panels x 4000 points: {elapsed:?}");
}
