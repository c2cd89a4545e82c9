//! DOPRI5 / DOP853 of `appell::integrate` against the `ode_solvers` crate on the
//! Arenstorf orbit (one period, rtol = atol = 1e-10), same tolerances, same problem.

use appell::integrate::{Dop853, Dopri5, OdeSystem, Settings, Stepper};
use criterion::{Criterion, criterion_group, criterion_main};
use std::convert::Infallible;
use std::hint::black_box;

const MU: f64 = 0.012277471;
const T: f64 = 17.065_216_560_157_964;
const Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.001_585_106_379_082_5];
const TOL: f64 = 1e-10;

#[inline]
fn arenstorf(y: &[f64], d: &mut [f64]) {
    let mup = 1.0 - MU;
    let r1 = ((y[0] + MU).powi(2) + y[1] * y[1]).powf(1.5);
    let r2 = ((y[0] - mup).powi(2) + y[1] * y[1]).powf(1.5);
    d[0] = y[2];
    d[1] = y[3];
    d[2] = y[0] + 2.0 * y[3] - mup * (y[0] + MU) / r1 - MU * (y[0] - mup) / r2;
    d[3] = y[1] - 2.0 * y[2] - mup * y[1] / r1 - MU * y[1] / r2;
}

struct Ours;
impl OdeSystem for Ours {
    type Error = Infallible;
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Infallible> {
        arenstorf(y, d);
        Ok(())
    }
}

type V4 = ode_solvers::Vector4<f64>;
struct Theirs;
impl ode_solvers::System<f64, V4> for Theirs {
    fn system(&self, _t: f64, y: &V4, dy: &mut V4) {
        arenstorf(y.as_slice(), dy.as_mut_slice());
    }
}

fn run_ours<St: Stepper>(st: &mut St) -> f64 {
    let sys = &mut Ours;
    st.init(sys, 0.0, &Y0).unwrap();
    while st.t() != T {
        st.step(sys, T).unwrap();
    }
    st.y()[0]
}

fn bench(c: &mut Criterion) {
    let s = Settings::default().rtol(TOL).atol(TOL);
    let mut g = c.benchmark_group("arenstorf");
    let mut d5 = Dopri5::new(4, s.clone()).unwrap();
    g.bench_function("appell_dopri5", |b| b.iter(|| black_box(run_ours(&mut d5))));
    let mut d8 = Dop853::new(4, s.clone()).unwrap().with_dense_output(false);
    g.bench_function("appell_dop853", |b| b.iter(|| black_box(run_ours(&mut d8))));
    let y0 = V4::new(Y0[0], Y0[1], Y0[2], Y0[3]);
    g.bench_function("ode_solvers_dopri5", |b| {
        b.iter(|| {
            let mut st = ode_solvers::Dopri5::new(Theirs, 0.0, T, T, y0, TOL, TOL);
            st.integrate().unwrap();
            black_box(st.y_out().last().unwrap()[0])
        })
    });
    g.bench_function("ode_solvers_dop853", |b| {
        b.iter(|| {
            let mut st = ode_solvers::Dop853::new(Theirs, 0.0, T, T, y0, TOL, TOL);
            st.integrate().unwrap();
            black_box(st.y_out().last().unwrap()[0])
        })
    });
    g.finish();
    // Work done, for the report.
    run_ours(&mut d5);
    run_ours(&mut d8);
    let mut t5 = ode_solvers::Dopri5::new(Theirs, 0.0, T, T, y0, TOL, TOL);
    let s5 = t5.integrate().unwrap();
    let mut t8 = ode_solvers::Dop853::new(Theirs, 0.0, T, T, y0, TOL, TOL);
    let s8 = t8.integrate().unwrap();
    eprintln!(
        "steps/evals: appell dopri5 {}/{}, dop853 {}/{}; ode_solvers dopri5 {}/{}, dop853 {}/{}",
        d5.stats().accepted,
        d5.stats().rhs_evals,
        d8.stats().accepted,
        d8.stats().rhs_evals,
        s5.accepted_steps,
        s5.num_eval,
        s8.accepted_steps,
        s8.num_eval
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
