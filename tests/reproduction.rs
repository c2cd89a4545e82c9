//! The reproduction's metrics on short runs of the shipped cases (figures 9, 10, 12): the
//! targets this model meets are asserted; those it does not meet are reported in
//! docs/reproduction.md, not asserted.

use mta::reproduce::{Case, Figure, metrics, run_case};

fn ours(ms: &mta::reproduce::Metrics, name: &str) -> f64 {
    ms.get(name).unwrap_or_else(|| panic!("metric {name}")).ours
}

#[test]
fn tractor_on_the_ploughed_field() {
    let r = run_case(&Case::paper(false, 8.0)).expect("run");
    let f9 = metrics(Figure::Fig09, &r).expect("fig09");
    // Straight running: the two axles' no-side-slip conditions keep the yaw at zero.
    assert!(
        ours(&f9, "yaw_max_abs") < 1e-4,
        "yaw {}",
        ours(&f9, "yaw_max_abs")
    );
    // The governor holds the working speed within 2 %.
    assert!(
        (ours(&f9, "vx_mean") - 2.8).abs() < 0.056,
        "vx {}",
        ours(&f9, "vx_mean")
    );
    // Roll is forced by the field's 1.5 Hz anti-phase harmonic: 0.63 s within 10 %.
    let rp = ours(&f9, "roll_period");
    assert!((rp - 0.63).abs() < 0.063, "roll period {rp}");
    // Roll amplitude of the paper's order (0.07 rad): between 0.035 and 0.14.
    let ra = ours(&f9, "roll_amplitude");
    assert!(ra > 0.035 && ra < 0.14, "roll amplitude {ra}");
    // Vertical velocity oscillation far larger than... the paper's own claim does not hold for
    // its numbers; here the lateral one is of the paper's order (0.41 m/s).
    let vy = ours(&f9, "vy_amplitude");
    assert!(vy > 0.2 && vy < 0.9, "vy amplitude {vy}");
    let f10 = metrics(Figure::Fig10, &r).expect("fig10");
    // Mean wheel spin 4.15 rad/s within 5 %.
    let om = ours(&f10, "omega_mean");
    assert!((om - 4.15).abs() < 0.2075, "omega mean {om}");
    // The free radius bounds the dynamic radius from above.
    assert!(ours(&f10, "rd_max") <= 0.75 + 1e-12);
}

#[test]
fn assembly_on_the_ploughed_field() {
    let r = run_case(&Case::paper(true, 8.0)).expect("run");
    let f12 = metrics(Figure::Fig12, &r).expect("fig12");
    // The sower runs at the tractor's speed.
    let f9 = metrics(Figure::Fig09, &r).expect("fig09");
    assert!((ours(&f12, "vx_mean") - ours(&f9, "vx_mean")).abs() < 0.01);
    // Its roll follows the same 1.5 Hz excitation: period 0.63 s within 10 %, and it rolls less
    // than the tractor (the soil and its wide track hold it).
    let rp = ours(&f12, "roll_period");
    assert!((rp - 0.63).abs() < 0.063, "sower roll period {rp}");
    assert!(ours(&f12, "roll_amplitude") < ours(&f9, "roll_amplitude"));
    // Smaller vertical oscillations than the tractor's (Fig. 12 b against Fig. 9 b).
    assert!(ours(&f12, "vz_amplitude") < ours(&f12, "tractor_vz_amplitude"));
}

#[test]
fn spread_of_values() {
    use mta::reproduce::Spread;
    let s = Spread::of(&[3.0, f64::NAN, 1.0, 2.0, 10.0]).expect("finite values");
    assert_eq!((s.runs, s.median, s.min, s.max), (4, 2.5, 1.0, 10.0));
    let s = Spread::of(&[5.0, f64::INFINITY, 4.0, 6.0]).expect("finite values");
    assert_eq!((s.runs, s.median, s.min, s.max), (3, 5.0, 4.0, 6.0));
    assert_eq!(Spread::of(&[]), None);
    assert_eq!(Spread::of(&[f64::NAN]), None);
}

/// The ensemble (runs that differ only in the integrator's tolerance) spreads the assembly's
/// metrics, brackets the nominal run, and leaves the tractor's figures alone.
#[test]
fn ensemble_spreads_the_assembly_metrics() {
    use mta::progress::Bars;
    use mta::reproduce::{Reproduction, add_ensemble, ensemble_factors};
    let f = ensemble_factors(4);
    assert_eq!(f, vec![1.0 + 1e-6, 1.0 - 1e-6, 1.0 + 2e-6, 1.0 - 2e-6]);
    let duration = 6.0;
    let r = run_case(&Case::paper(true, duration)).expect("run");
    let mut rep = Reproduction {
        metrics: [Figure::Fig09, Figure::Fig12, Figure::Fig13]
            .into_iter()
            .map(|fig| (fig, metrics(fig, &r).expect("metrics")))
            .collect(),
    };
    let nominal = rep.clone();
    add_ensemble(&mut rep, duration, 2, &Bars::hidden()).expect("ensemble");
    assert!(
        rep.metrics[&Figure::Fig09]
            .values()
            .all(|m| m.ensemble.is_none())
    );
    let mut spread = 0;
    for fig in [Figure::Fig12, Figure::Fig13] {
        for (name, m) in &rep.metrics[&fig] {
            assert_eq!(
                m.ours, nominal.metrics[&fig][name].ours,
                "{name}: nominal kept"
            );
            let e = m.ensemble.unwrap_or_else(|| panic!("{name}: no ensemble"));
            assert_eq!(e.runs, 3, "{name}");
            assert!(
                e.min <= m.ours && m.ours <= e.max,
                "{name}: {e:?} {}",
                m.ours
            );
            assert!(e.min <= e.median && e.median <= e.max, "{name}: {e:?}");
            spread += usize::from(e.min < e.max);
        }
    }
    // The tolerance changes the step sequence, hence (at rounding level or more) the metrics.
    assert!(spread > 5, "only {spread} metrics differ between the runs");
    let json = rep.to_json();
    let e = &json["fig13"]["max_density_ratio_to_tractor"]["ensemble"];
    assert_eq!(e["runs"], 3);
    assert!(e["median"].is_number() && e["min"].is_number() && e["max"].is_number());
    assert!(json["fig09"]["vx_mean"].get("ensemble").is_none());
}
