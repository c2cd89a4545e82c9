//! Draws a 2-panel demonstration figure into `out/plot_demo.png` with `mta::plot`.
//!
//! ```text
//! cargo run --example plot_demo
//! ```

use std::f64::consts::PI;
use std::path::Path;

use mta::plot::{Panel, Series, figure};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t: Vec<f64> = (0..4000).map(|i| i as f64 * 10.0 / 3999.0).collect();
    let roll: Vec<f64> = t
        .iter()
        .map(|t| 0.07 * (2.0 * PI * t / 0.63).sin())
        .collect();
    let pitch: Vec<f64> = t
        .iter()
        .map(|t| 0.03 * (-0.3 * t).exp() * (2.0 * PI * t / 0.66).cos())
        .collect();
    let yaw = vec![0.0; t.len()];
    let f: Vec<f64> = (1..2000).map(|i| i as f64 * 0.05).collect();
    let psd: Vec<f64> = f
        .iter()
        .map(|f| {
            [(15.9, 2.188), (23.44, 0.386), (35.3, 0.144), (42.87, 0.24)]
                .iter()
                .map(|(f0, a)| a / (1.0 + ((f - f0) / 0.4).powi(2)))
                .sum::<f64>()
                + 1e-3
        })
        .collect();
    let series = |label: &str, x: &[f64], y: Vec<f64>| Series {
        label: label.to_string(),
        x: x.to_vec(),
        y,
    };
    let panels = [
        Panel {
            title: "Tractor frame angles".into(),
            x_label: "t, s".into(),
            y_label: "angle, rad".into(),
            series: vec![
                series("roll", &t, roll),
                series("pitch", &t, pitch),
                series("yaw", &t, yaw),
            ],
            log_y: false,
        },
        Panel {
            title: "Spectral density of the vertical CoM acceleration".into(),
            x_label: "f, Hz".into(),
            y_label: "PSD, (m/s²)²/Hz".into(),
            series: vec![series("tractor", &f, psd)],
            log_y: true,
        },
    ];
    let path = Path::new("out/plot_demo.png");
    figure(path, "mta::plot demonstration", &panels, (1200, 900))?;
    println!("wrote {}", path.display());
    Ok(())
}
