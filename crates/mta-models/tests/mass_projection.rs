//! The two ways of forming the assembly's reduced mass matrix
//! (`appell::reduced::MassProjection`): which one the operation count picks for each vector
//! width (the choice measured faster on Zen 4 with AVX-512 and on Zen 1 with AVX2 and SSE2,
//! docs/performance.md), and that both give the same accelerations to rounding on the
//! tractor with the sower, along a stretch of a run on the seedbed.

use appell::Workspace;
use appell::reduced::{MassProjection, reduced_dynamics};
use appell::simulation::{Method, SimOptions, simulate};
use mta_models::params::TractorParams;

#[path = "support/seedbed.rs"]
mod seedbed;

fn assembly() -> (
    mta_models::assembly::Assembly,
    std::sync::Arc<dyn mta_models::terrain::HeightField>,
) {
    seedbed::seedbed_assembly(TractorParams::khtz_242k())
}

#[test]
fn the_count_picks_by_vector_width() {
    let (a, _) = assembly();
    assert_eq!((a.model.nu(), a.model.nv()), (17, 8));
    let pick = |w| MassProjection::cheaper_at_width(&a.model, w);
    assert_eq!(pick(8), MassProjection::PseudoVelocity);
    assert_eq!(pick(4), MassProjection::JointSpace);
    assert_eq!(pick(2), MassProjection::JointSpace);
    assert_eq!(
        Workspace::new(&a.model).mass_projection(),
        MassProjection::cheaper_for(&a.model)
    );
}

#[test]
fn both_projections_give_the_same_accelerations() {
    let (a, field) = assembly();
    let m = &a.model;
    let start = a.initial_state(&*field).unwrap();
    let mut states = Vec::new();
    let sim = SimOptions {
        method: Method::Dopri5,
        sample_rate: Some(10.0),
        ..SimOptions::default()
    };
    simulate(
        m,
        &start,
        1.0,
        &sim,
        &mut |_: &_, _: &_, t, q: &[f64], _: &_, v: &[f64]| {
            states.push((t, q.to_vec(), v.to_vec()));
            std::ops::ControlFlow::Continue(())
        },
    )
    .unwrap();
    assert!(states.len() > 5);
    let mut ws = Workspace::new(m);
    for (t, q, v) in &states {
        ws.set_mass_projection(MassProjection::PseudoVelocity);
        let pseudo = reduced_dynamics(m, &mut ws, *t, q, v, None)
            .unwrap()
            .clone();
        let mass = ws.reduced_mass_matrix().clone();
        ws.set_mass_projection(MassProjection::JointSpace);
        let joint = reduced_dynamics(m, &mut ws, *t, q, v, None).unwrap();
        let scale = joint.amax().max(1.0);
        assert!(
            (&pseudo - joint).amax() < 1e-11 * scale,
            "t = {t}: {pseudo} vs {joint}"
        );
        let mscale = ws.reduced_mass_matrix().amax();
        assert!((&mass - ws.reduced_mass_matrix()).amax() < 1e-12 * mscale);
    }
}
