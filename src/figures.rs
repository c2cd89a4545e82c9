//! The pictures of figures 9-13 in the paper's layouts, drawn with [`crate::plot`].

use std::path::Path;

use crate::plot::{Frame, Panel, PlotError, Series, animation_until, figure};
use crate::reproduce::{Figure, Record, ReproduceError, psd_of};

fn series(r: &Record, name: &str, label: &str) -> Series {
    Series {
        label: label.to_string(),
        x: r.t.clone(),
        y: r.col(name).to_vec(),
    }
}

fn panel(title: &str, y_label: &str, series: Vec<Series>) -> Panel {
    Panel {
        title: title.to_string(),
        x_label: "t, s".to_string(),
        y_label: y_label.to_string(),
        series,
        log_y: false,
    }
}

/// Draws `figure` from its run into `path` (PNG or SVG by extension).
pub fn draw(fig: Figure, r: &Record, path: &Path) -> Result<(), ReproduceError> {
    let panels = match fig {
        Figure::Fig09 | Figure::Fig12 => {
            let b = if fig == Figure::Fig09 {
                "tractor"
            } else {
                "sower"
            };
            vec![
                panel(
                    "a: angles of orientation",
                    "angle, rad",
                    vec![
                        series(r, &format!("{b}.roll"), "roll α"),
                        series(r, &format!("{b}.pitch"), "pitch β"),
                        series(r, &format!("{b}.yaw"), "yaw γ"),
                    ],
                ),
                panel(
                    "b: velocity projections of the centre of mass",
                    "velocity, m/s",
                    vec![
                        series(r, &format!("{b}.vx"), "v_x"),
                        series(r, &format!("{b}.vy"), "v_y"),
                        series(r, &format!("{b}.vz"), "v_z"),
                    ],
                ),
            ]
        }
        Figure::Fig10 => {
            let w = ["fl", "fr", "rl", "rr"];
            vec![
                panel(
                    "a: wheel spin speeds",
                    "ω, rad/s",
                    w.iter()
                        .map(|n| series(r, &format!("wheel.{n}.omega"), n))
                        .collect(),
                ),
                panel(
                    "b: dynamic radii",
                    "r_d, m",
                    w.iter()
                        .map(|n| series(r, &format!("wheel.{n}.rd"), n))
                        .collect(),
                ),
            ]
        }
        Figure::Fig11 | Figure::Fig13 => {
            let b = if fig == Figure::Fig11 {
                "tractor"
            } else {
                "sower"
            };
            let p = psd_of(r, &format!("{b}.az"))?;
            // The paper's figures span the four peaks up to 43 Hz.
            let n = p.frequencies.iter().take_while(|&&f| f <= 60.0).count();
            let s = |log: bool| Panel {
                title: format!(
                    "{b}.az, {} scale",
                    if log { "logarithmic" } else { "linear" }
                ),
                x_label: "f, Hz".to_string(),
                y_label: "S_az, (m/s²)²/Hz".to_string(),
                series: vec![Series {
                    label: format!("{b}.az"),
                    x: p.frequencies[..n].to_vec(),
                    y: p.density[..n].to_vec(),
                }],
                log_y: log,
            };
            vec![s(false), s(true)]
        }
    };
    figure(
        path,
        fig.caption(),
        &panels,
        (1200, 400 * panels.len() as u32),
    )
    .map_err(|e| ReproduceError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    })
}

/// Outline of a box of half-sizes `h` at the centre `c` with Cardan angles `a` (roll, pitch,
/// yaw): a closed loop whose side (x-z) and rear (y-z) projections are both its rectangles.
fn box_outline(c: [f64; 3], a: [f64; 3], h: [f64; 3]) -> Vec<[f64; 3]> {
    let r = appell::spatial::rot_zyx(a[0], a[1], a[2]);
    let corners = [
        [-1.0, -1.0, -1.0],
        [1.0, -1.0, -1.0],
        [1.0, 1.0, -1.0],
        [1.0, 1.0, 1.0],
        [-1.0, 1.0, 1.0],
        [-1.0, -1.0, 1.0],
    ];
    corners
        .iter()
        .map(|k: &[f64; 3]| {
            let p = r * appell::Vec3::new(k[0] * h[0], k[1] * h[1], k[2] * h[2]);
            [c[0] + p.x, c[1] + p.y, c[2] + p.z]
        })
        .collect()
}

/// An animated GIF of the assembly crossing the field, seen from behind and from the side,
/// ten frames a second.
pub fn animate(r: &Record, path: &Path) -> Result<(), ReproduceError> {
    let step = ((r.sample_rate / 10.0).round() as usize).max(1);
    let bodies: &[(&str, [f64; 3])] = &[
        ("front", [1.2, 1.0, 0.6]),
        ("rear", [1.0, 1.0, 0.5]),
        ("sower", [1.0, 2.8, 0.4]),
    ];
    let present: Vec<&(&str, [f64; 3])> = bodies
        .iter()
        .filter(|(b, _)| r.columns.iter().any(|c| c == &format!("{b}.x")))
        .collect();
    let half = r.track / 2.0;
    let mut frames = Vec::new();
    for k in (0..r.t.len()).step_by(step) {
        let get = |b: &str, q: &str| r.col(&format!("{b}.{q}"))[k];
        let outlines = present
            .iter()
            .map(|(b, h)| {
                box_outline(
                    [get(b, "x"), get(b, "y"), get(b, "z")],
                    [get(b, "roll"), get(b, "pitch"), get(b, "yaw")],
                    *h,
                )
            })
            .collect();
        let x0 = get("front", "x");
        let ground = |y: f64| -> Vec<[f64; 2]> {
            (0..=120)
                .map(|i| {
                    let x = x0 - 10.0 + i as f64 * 0.1;
                    [x, r.terrain.h(x, y)]
                })
                .collect()
        };
        frames.push(Frame {
            t: r.t[k],
            bodies: outlines,
            ground_left: ground(half),
            ground_right: ground(-half),
        });
    }
    animation_until(path, &frames, (900, 450), 100, crate::interrupt::requested).map_err(
        |e| match e {
            PlotError::Stopped { t, .. } => ReproduceError::Interrupted {
                t,
                run: "animation",
            },
            e => ReproduceError::Io {
                path: path.to_path_buf(),
                source: std::io::Error::other(e.to_string()),
            },
        },
    )
}
