//! Physics of the assembled machine-tractor model (issue "models", item 6).
//!
//! Every check compares the simulated assembly with a statement of mechanics that holds
//! independently of the code: static equilibrium, the kinematics of straight running and of
//! articulated steering, the wheel's kinematic relation between spin, radius and skid,
//! lift-off, the field as the wheels see it, the scaling of profile-induced frequencies with
//! speed, and unit properties of the tyre curves. Each tolerance is justified where it is
//! set. Runs are short (a few seconds) so that the file stays well under a minute in the dev
//! test profile.

use std::f64::consts::{FRAC_PI_2, TAU};
use std::ops::ControlFlow;
use std::sync::{Arc, OnceLock};

use appell::integrate::{RunSummary, Settings};
use appell::reduced::reduced_dynamics;
use appell::simulation::{Method, SimOptions, simulate};
use appell::{Model, State, Vec3, Workspace};
use mta_models::assembly::{Assembly, AssemblyConfig};
use mta_models::output;
use mta_models::params::{SowerParams, TractorParams};
use mta_models::terrain::{
    Flat, HarmonicProfile, HeightField, PaperField, SpatialHarmonic, TwoTrack,
};
use mta_models::tyre::{MagicFormula, SkidPolynomial};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

const G: f64 = 9.81;
const SPEED: f64 = 2.8;

fn config(sower: bool, speed: f64) -> AssemblyConfig {
    AssemblyConfig {
        tractor: TractorParams::khtz_242k(),
        sower: sower.then(SowerParams::vega_8_profi),
        speed,
    }
}

fn build(cfg: &AssemblyConfig, ground: Arc<dyn HeightField>) -> (Assembly, State) {
    let a = Assembly::build(cfg, Arc::clone(&ground)).expect("assembly builds");
    let s = a.initial_state(&*ground).expect("initial state");
    (a, s)
}

fn flat() -> Arc<dyn HeightField> {
    Arc::new(Flat::new(0.0))
}

/// Simulates with `auto` (DOPRI5 unless stiff; the run loop's settings) and hands the evaluated workspace and the
/// joint velocities to `f` at every sample.
fn simulate_ws(
    a: &Assembly,
    s: &State,
    duration: f64,
    rate: f64,
    rtol: f64,
    mut f: impl FnMut(&Workspace, f64, &[f64]),
) -> RunSummary {
    let sim = SimOptions {
        // DOPRI5, continuing with Radau IIA if it finds the run stiff (the free sower-wheel
        // spins of `steady_wheel_spin_matches_radius_and_skid` are).
        method: Method::Auto,
        settings: Settings::default()
            .rtol(rtol)
            .atol(1e-8)
            .max_step(0.01)
            .max_steps(2_000_000),
        sample_rate: Some(rate),
        switch_partitions: true,
    };
    let mut obs = |_m: &Model, ws: &Workspace, t: f64, _q: &[f64], u: &[f64], _v: &[f64]| {
        f(ws, t, u);
        ControlFlow::Continue(())
    };
    simulate(&a.model, s, s.t + duration, &sim, &mut obs).expect("run succeeds")
}

/// The output row (MODELS.md section 5) at every sample, with the column names.
fn rows(a: &Assembly, s: &State, duration: f64, rate: f64) -> (Vec<String>, Vec<Vec<f64>>) {
    let cols = output::columns(a);
    let mut out = Vec::new();
    simulate_ws(a, s, duration, rate, 1e-6, |ws, t, u| {
        let mut row = vec![t];
        output::row(a, ws, u, &mut row);
        out.push(row);
    });
    (cols, out)
}

fn col(cols: &[String], name: &str) -> usize {
    cols.iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

// ---------------------------------------------------------------------------------------
// Static equilibrium
// ---------------------------------------------------------------------------------------

/// Solves for the static equilibrium at zero velocity: Gauss–Newton on the coordinates that
/// gravity and the ground forces determine (height, roll and pitch of the front half-frame,
/// the oscillation pin, the sower's roll and pitch on the hitch) with the pseudo-accelerations
/// as the residual. The others (X, Y, yaw, spin angles, the hitch's yaw) are neutral at
/// standstill on flat ground. Returns the final residual norm.
fn static_solve(a: &Assembly, state: &mut State) -> f64 {
    let model = &a.model;
    let mut names = vec!["front.z", "front.roll", "front.pitch", "oscillation"];
    if a.sower.is_some() {
        names.extend(["hitch.roll", "hitch.pitch"]);
    }
    let idx: Vec<usize> = names
        .iter()
        .map(|n| model.q_index(n).expect("coordinate"))
        .collect();
    let v0 = vec![0.0; model.nv()];
    let mut ws = Workspace::new(model);
    let mut residual = |q: &[f64]| -> DVector<f64> {
        reduced_dynamics(model, &mut ws, 0.0, q, &v0, None)
            .expect("dynamics")
            .clone()
    };
    let mut r = residual(&state.q);
    for _ in 0..30 {
        if r.norm() < 1e-11 {
            break;
        }
        let mut jac = DMatrix::zeros(r.len(), idx.len());
        for (j, &k) in idx.iter().enumerate() {
            let h = 1e-7;
            let mut qp = state.q.clone();
            qp[k] += h;
            let rp = residual(&qp);
            qp[k] -= 2.0 * h;
            let rm = residual(&qp);
            jac.set_column(j, &((rp - rm) / (2.0 * h)));
        }
        let dx = jac.svd(true, true).solve(&(-&r), 1e-12).expect("svd");
        for (j, &k) in idx.iter().enumerate() {
            state.q[k] += dx[j];
        }
        r = residual(&state.q);
    }
    r.norm()
}

/// Normal forces of the tyres and the openers at a state, the deflection check, and the
/// weight they carry.
fn check_statics(sower: bool) {
    let cfg = config(sower, 0.0);
    let ground = flat();
    let (a, mut s) = build(&cfg, ground);
    // Speed 0: the governor's target and feed-forward are zero, so it holds standstill.
    assert_eq!(a.governor.torque(0.0), 0.0, "governor torque at standstill");
    let res = static_solve(&a, &mut s);
    assert!(
        res < 1e-9,
        "static solve did not converge: |v_dot| = {res:e}"
    );

    let mut ws = Workspace::new(&a.model);
    reduced_dynamics(&a.model, &mut ws, 0.0, &s.q, &s.v, None).unwrap();
    let u = ws.u_full().clone();
    let mut sum = 0.0;
    for ty in &a.tyres {
        let st = ty.state(&ws, u.as_slice());
        let p = ty.params();
        assert!(st.fz > 0.0, "{} carries no load", ty.wheel_name());
        // r_d = r_k - F_z / C_w: at rest the damper is idle, so the deflection is exactly the
        // spring's; 1e-6 m is far above rounding (~1e-15 m) and far below the deflection
        // (~5 cm), so any damping, offset or radius error in the contact would show.
        let expected = p.free_radius - st.fz / p.stiffness;
        println!(
            "{}: fz {:.3} N, rd {:.6} m (r_k - F_z/C_w = {:.6} m)",
            ty.wheel_name(),
            st.fz,
            st.rd,
            expected
        );
        assert!(
            (st.rd - expected).abs() < 1e-6,
            "{}: rd {} vs r_k - F_z/C_w {}",
            ty.wheel_name(),
            st.rd,
            expected
        );
        // No traction or rolling resistance at rest.
        assert_eq!(st.rolling, 0.0);
        sum += st.fz;
    }
    if let Some(soil) = &a.soil {
        for k in 0..soil.len() {
            let (o, _, _) = soil.opener(&ws, k);
            assert!(o.depth > 0.0, "opener {k} out of the soil at rest");
            sum += o.fz;
        }
    }
    let mut mass = 8600.0;
    assert_eq!(cfg.tractor.total_mass(), mass);
    if let Some(sp) = &cfg.sower {
        mass += sp.frame.mass + 2.0 * sp.wheel.mass;
    }
    assert!((a.model.total_mass() - mass).abs() < 1e-9 * mass);
    let weight = mass * G;
    let rel = sum / weight - 1.0;
    println!(
        "sower {sower}: sum of normal forces {sum:.3} N, weight {weight:.3} N ({:+.2e})",
        rel
    );
    // 0.1 %: the equilibrium is solved to |v_dot| < 1e-9 m/s², so the balance is exact to
    // ~1e-10; a lost element (an opener, a wheel) or a mis-directed ground force (along the
    // wheel's axis rather than the ground normal) would break it by far more.
    assert!(
        rel.abs() < 1e-3,
        "normal forces {sum} N vs weight {weight} N"
    );
}

#[test]
fn static_equilibrium_tractor_alone() {
    check_statics(false);
}

#[test]
fn static_equilibrium_with_sower() {
    check_statics(true);
}

// ---------------------------------------------------------------------------------------
// Straight running
// ---------------------------------------------------------------------------------------

fn max_abs_yaw(cols: &[String], rows: &[Vec<f64>], bodies: &[&str]) -> f64 {
    let mut m = 0.0f64;
    for b in bodies {
        let k = col(cols, &format!("{b}.yaw"));
        for r in rows {
            m = m.max(r[k].abs());
        }
    }
    m
}

#[test]
fn straight_running_on_flat_ground_has_no_yaw() {
    let (a, s) = build(&config(true, SPEED), flat());
    let (cols, rows) = rows(&a, &s, 4.0, 100.0);
    let yaw = max_abs_yaw(&cols, &rows, &["front", "rear", "sower"]);
    println!("flat: max |yaw| = {yaw:e} rad");
    // Mirror symmetry: nothing in the model breaks left-right symmetry on flat ground, so yaw
    // is rounding (~1e-17 rad); 1e-6 rad is the bound.
    assert!(yaw < 1e-6, "yaw {yaw} rad on flat ground");
    let y = rows.iter().map(|r| r[col(&cols, "front.y")].abs());
    assert!(y.fold(0.0, f64::max) < 1e-6);
}

/// 20 s of the whole assembly on the paper's seedbed at 2.8 m/s, sampled at 200 Hz, and the
/// ground height under the front-left wheel's centre at each sample. (Not at the tyre's contact
/// point: that is the foot of the perpendicular from the centre onto the ground's tangent
/// plane, which on the seedbed's steep short waves runs up to 7 cm ahead of or behind the
/// centre and preferentially samples the slopes, which biases the statistics.)
struct SeedbedRun {
    cols: Vec<String>,
    rows: Vec<Vec<f64>>,
    ground_fl: Vec<f64>,
}

fn seedbed_run() -> &'static SeedbedRun {
    static RUN: OnceLock<SeedbedRun> = OnceLock::new();
    RUN.get_or_init(|| {
        let tractor = TractorParams::khtz_242k();
        let field: Arc<dyn HeightField> =
            Arc::new(PaperField::Seedbed.two_track(tractor.track).unwrap());
        let (a, s) = build(&config(true, SPEED), Arc::clone(&field));
        let cols = output::columns(&a);
        let mut rows = Vec::new();
        let mut ground_fl = Vec::new();
        let t0 = std::time::Instant::now();
        let sum = simulate_ws(&a, &s, 20.0, 200.0, 1e-6, |ws, t, u| {
            let mut row = vec![t];
            output::row(&a, ws, u, &mut row);
            rows.push(row);
            let _ = u;
            let c = ws.pose(a.wheels[0]).translation;
            ground_fl.push(field.h(c.x, c.y));
        });
        println!(
            "seedbed run: {:?} wall, {} rhs evaluations",
            t0.elapsed(),
            sum.stats.rhs_evals
        );
        SeedbedRun {
            cols,
            rows,
            ground_fl,
        }
    })
}

#[test]
fn straight_running_on_the_seedbed_keeps_yaw_small() {
    let run = seedbed_run();
    // The machine starts from its static equilibrium on the uneven ground, tilted, with the
    // sower's heading 0; the sower's axle edge turns it by the roll change of the first
    // metres, and that start transient decays over the run. The first-order bound below is
    // for the ride itself: it is checked on the second half of the run.
    let window = |t0: f64, t1: f64, name: &str| {
        let k = col(&run.cols, name);
        run.rows
            .iter()
            .filter(|r| r[0] >= t0 && r[0] < t1)
            .fold(0.0f64, |m, r| m.max(r[k].abs()))
    };
    let max_of = |name: &str| window(10.0, f64::INFINITY, name);
    // The transient decays (the sower's heading has no stiffness of its own but its axle
    // edge aligns it with its path): the second half is below half of the start.
    let (early, late) = (window(0.0, 5.0, "sower.yaw"), max_of("sower.yaw"));
    assert!(
        late < 0.5 * early,
        "sower yaw {early:e} early, {late:e} late"
    );
    // No drift: the heading oscillates about zero.
    let k = col(&run.cols, "sower.yaw");
    let tail: Vec<f64> = run
        .rows
        .iter()
        .filter(|r| r[0] >= 2.0)
        .map(|r| r[k])
        .collect();
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    assert!(mean.abs() < 0.1 * late, "mean sower yaw {mean:e}");
    let tractor_yaw = max_of("front.yaw").max(max_of("rear.yaw"));
    let sower_yaw = max_of("sower.yaw");
    let (roll, pitch) = (max_of("front.roll"), max_of("front.pitch"));
    let (rear_roll, sower_roll) = (max_of("rear.roll"), max_of("sower.roll"));
    println!(
        "seedbed: max |yaw| tractor {tractor_yaw:.2e} rad, sower {sower_yaw:.2e} rad; max |roll| \
         front {roll:.2e}, rear {rear_roll:.2e}, sower {sower_roll:.2e}; max |pitch| {pitch:.2e}"
    );
    // Tractor: both axles' no-side-slip conditions act along horizontal directions and sit
    // on bodies that are yaw-rigid to each other at psi = 0 (the rear one on the articulation
    // body, before the oscillation pin's roll), 2.86 m apart: no yaw freedom at first order.
    // The field's roll and pitch could enter at second order (roll x pitch ~ 1e-5 rad here),
    // as an oscillation about zero. Measured: ~2e-10 rad. 1e-6 rad, ten times below
    // roll x pitch, catches any first-order coupling.
    assert!(
        tractor_yaw < 1e-6,
        "tractor yaw {tractor_yaw} rad on the seedbed"
    );
    // Sower: it rolls on the spherical hitch, h_D = 0.55 m above the ground, and its axle
    // cannot slip sideways, so roll steers it (first order): the ground point under its axle
    // would move sideways by (sower roll + rear roll) x h_D, which the edge turns into a yaw
    // of that over the hitch-to-axle distance L_s = 2.2 m. Bound: twice that estimate.
    let t = TractorParams::khtz_242k();
    let s = SowerParams::vega_8_profi();
    let (h_d, l_s) = (t.hitch[1], t.hitch[0] - s.wheel_x);
    let bound = 2.0 * (sower_roll + rear_roll) * h_d / l_s;
    assert!(
        sower_yaw < bound,
        "sower yaw {sower_yaw} rad on the seedbed (bound {bound})"
    );
    // And it does not drift: the heading at the end is within the same bound.
    let last = run.rows.last().unwrap()[col(&run.cols, "sower.yaw")];
    assert!(last.abs() < bound);
}

// ---------------------------------------------------------------------------------------
// Articulated steering
// ---------------------------------------------------------------------------------------

/// Algebraic (Kåsa) least-squares circle through points: centre and radius.
fn fit_circle(p: &[(f64, f64)]) -> ((f64, f64), f64, f64) {
    let mut ata = Matrix3::zeros();
    let mut atb = Vector3::zeros();
    for &(x, y) in p {
        let row = Vector3::new(x, y, 1.0);
        ata += row * row.transpose();
        atb += row * (-(x * x + y * y));
    }
    let sol = ata.lu().solve(&atb).expect("circle fit");
    let (cx, cy) = (-sol[0] / 2.0, -sol[1] / 2.0);
    let r = (cx * cx + cy * cy - sol[2]).sqrt();
    let worst = p
        .iter()
        .map(|&(x, y)| (((x - cx).powi(2) + (y - cy).powi(2)).sqrt() - r).abs())
        .fold(0.0, f64::max);
    ((cx, cy), r, worst)
}

#[test]
fn constant_articulation_angle_gives_the_steering_circle() {
    let psi = 0.2;
    let mut cfg = config(false, SPEED);
    cfg.tractor.articulation_angle = psi;
    let t = cfg.tractor;
    let (a, s) = build(&cfg, flat());
    // The front axle centre in the front half-frame (origin at its centre of mass).
    let axle = Vec3::new(
        t.front_axle - t.front.com[0],
        0.0,
        t.axle_height - t.front.com[1],
    );
    let mut pts = Vec::new();
    simulate_ws(&a, &s, 8.0, 50.0, 1e-6, |ws, time, _u| {
        if time >= 3.0 {
            let p = ws.pose(a.front).act_point(&axle);
            pts.push((p.x, p.y));
        }
    });
    let (centre, r, worst) = fit_circle(&pts);
    let expected = (t.front_axle * psi.cos() + t.rear_axle) / psi.sin();
    println!(
        "circle: R = {r:.4} m (centre {centre:?}, worst residual {worst:.2e} m), kinematics {expected:.4} m, {:+.3} %",
        100.0 * (r / expected - 1.0)
    );
    // Positive psi turns the front half left: the centre lies to the left (+Y).
    assert!(centre.1 > 0.0);
    // 1 %: the kinematic radius holds for knife edges at the axles' ground points; the
    // model's edges sit under the axles in the tilted (pitched, rolled) frames and the tyres
    // deflect, which moves the measured point by millimetres on a 14 m circle (< 0.1 %).
    assert!((r / expected - 1.0).abs() < 0.01, "R {r} vs {expected}");
    // The trajectory is a circle after the transient, not just fitted by one.
    assert!(worst < 0.01 * expected);
}

// ---------------------------------------------------------------------------------------
// Wheel spin, radius and skid
// ---------------------------------------------------------------------------------------

#[test]
fn steady_wheel_spin_matches_radius_and_skid() {
    // Start from the static equilibrium so that the ride oscillation is small and decays.
    // The sower's wheels on their spin dynamics (5), not the preset's rolling constraint, so
    // that the towed wheels' braking slip is checked too.
    let dynamic = |speed: f64| {
        let mut c = config(true, speed);
        c.sower.as_mut().unwrap().wheel_spin = mta_models::params::WheelSpin::Dynamic;
        c
    };
    let (a0, mut s0) = build(&dynamic(0.0), flat());
    static_solve(&a0, &mut s0);
    let (a, mut s) = build(&dynamic(SPEED), flat());
    s.q.clone_from(&s0.q);
    let mut last = Vec::new();
    simulate_ws(&a, &s, 20.0, 2.0, 1e-6, |ws, _t, u| {
        last = a.tyres.iter().map(|ty| ty.state(ws, u)).collect();
    });
    for (ty, st) in a.tyres.iter().zip(&last) {
        let driven = !ty.wheel_name().starts_with('s');
        // Driving (omega r_d > v): skid delta = 1 - v/(omega r_d), so omega = v/(r_d(1 - delta)),
        // the reading of eq. (5). Braked (the towed sower wheels, omega r_d < v): the slip
        // ratio is normalised by v instead, kappa = omega r_d / v - 1, so omega = v(1 + kappa)/r_d.
        let predicted = if driven {
            st.vx / (st.rd * (1.0 - st.slip))
        } else {
            st.vx * (1.0 + st.slip) / st.rd
        };
        let rel = st.omega / predicted - 1.0;
        println!(
            "{}: omega {:.6} rad/s, v {:.6} m/s, rd {:.6} m, slip {:+.5}, predicted {:.6} ({rel:+.2e})",
            ty.wheel_name(),
            st.omega,
            st.vx,
            st.rd,
            st.slip,
            predicted
        );
        // 1e-6 relative: slip is defined from the wheel's absolute spin, omega is the spin
        // joint's rate relative to the carrier; they differ by the carrier's pitch rate. The
        // load transfer of traction and draft starts a pitch oscillation that decays with a
        // time constant of about 1.7 s (tyre damping ratio ~5 %): after 20 s the pitch rate
        // is ~1e-7 rad/s, 3e-8 of the spin.
        assert!(rel.abs() < 1e-6, "{}: {rel:e}", ty.wheel_name());
        if driven {
            // Driven wheels: positive skid within the paper's 0-15 %.
            assert!(st.slip > 0.0 && st.slip < 0.15, "{}", st.slip);
        } else {
            // Towed sower wheels are braked by their rolling resistance: negative slip.
            assert!(st.slip < 0.0);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Lift-off
// ---------------------------------------------------------------------------------------

#[test]
fn dropped_tractor_has_no_ground_force_while_airborne_and_lands() {
    let (a, mut s) = build(&config(false, SPEED), flat());
    let z = a.model.q_index("front.z").unwrap();
    s.q[z] += 0.2;
    let n = a.tyres.len();
    let (mut airborne, mut unloaded, mut landed_at) = (vec![0; n], vec![0; n], vec![None; n]);
    let mut end_loaded = vec![true; n];
    simulate_ws(&a, &s, 3.5, 1000.0, 1e-6, |ws, t, u| {
        for (k, ty) in a.tyres.iter().enumerate() {
            let st = ty.state(ws, u);
            let p = ty.params();
            assert!(st.fz >= 0.0, "tyre pulls: fz {}", st.fz);
            if st.rd >= p.free_radius {
                // Centre farther from the ground than the free radius: in the air.
                airborne[k] += 1;
                assert_eq!(
                    st.fz,
                    0.0,
                    "{} airborne at {t} with fz {}",
                    ty.wheel_name(),
                    st.fz
                );
            }
            if st.fz == 0.0 {
                unloaded[k] += 1;
                assert_eq!(st.rolling, 0.0, "rolling resistance without load at {t}");
                assert_eq!(st.fx, 0.0);
                assert_eq!(st.fy, 0.0);
            } else if landed_at[k].is_none() {
                landed_at[k] = Some(t);
            }
            if t > 3.0 {
                end_loaded[k] &= st.fz > 0.0;
            }
        }
    });
    for (k, ty) in a.tyres.iter().enumerate() {
        println!(
            "{}: {} samples airborne, {} unloaded, first contact at {:?} s",
            ty.wheel_name(),
            airborne[k],
            unloaded[k],
            landed_at[k]
        );
        // Free fall of 0.2 m (less the design deflection) takes about 0.2 s: at 1 kHz well
        // over 100 samples must be airborne. The tyres' low damping (ratio ~5 %) makes the
        // tractor bounce: contact holds for good once the rebound speed is below the static
        // deflection times the bounce frequency (0.047 m x 14.5 rad/s = 0.7 m/s), after about
        // seven bounces and 1.6 s, so at 3 s every wheel must stay on the ground.
        assert!(airborne[k] > 100, "{}", ty.wheel_name());
        let t_land = landed_at[k].expect("lands");
        assert!(t_land > 0.15 && t_land < 0.3, "landed at {t_land}");
        assert!(
            end_loaded[k],
            "{} not on the ground at the end",
            ty.wheel_name()
        );
    }
}

// ---------------------------------------------------------------------------------------
// The field as the wheels see it
// ---------------------------------------------------------------------------------------

#[test]
fn seedbed_under_the_front_left_wheel_meets_the_paper_statistics() {
    let run = seedbed_run();
    let mut h = run.ground_fl.clone();
    let n = h.len() as f64;
    let mean = h.iter().sum::<f64>() / n;
    let std = (h.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    h.sort_by(f64::total_cmp);
    let range = h[h.len() - 1] - h[0];
    let median = h[h.len() / 2];
    let t = PaperField::Seedbed.targets();
    for (name, got, want) in [
        ("range", range, t.range),
        ("median", median, t.median),
        ("std", std, t.std),
    ] {
        let rel = got / want - 1.0;
        println!(
            "ground under fl: {name} {got:.5} m vs {want:.5} m ({:+.2} %)",
            100.0 * rel
        );
        // 5 %: the tolerance for the generated fields; here it also covers sampling at
        // 200 Hz (a 24.8 Hz harmonic's crest is missed by at most 0.3 % of the range) and the
        // window [1.4, 57.4] m instead of [0, 56] m.
        assert!(rel.abs() < 0.05, "{name}: {got} vs {want}");
    }
}

// ---------------------------------------------------------------------------------------
// Frequencies scale with speed
// ---------------------------------------------------------------------------------------

/// Frequency of the largest Hann-windowed DFT amplitude of `x` (sampled at `rate`) in
/// `[f_lo, f_hi]`, on a 0.005 Hz grid.
fn dominant_frequency(x: &[f64], rate: f64, f_lo: f64, f_hi: f64) -> f64 {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> = (0..n)
        .map(|k| (x[k] - mean) * (0.5 - 0.5 * (TAU * k as f64 / n as f64).cos()))
        .collect();
    let (mut best, mut best_f) = (0.0, f_lo);
    let mut f = f_lo;
    while f <= f_hi {
        let (mut re, mut im) = (0.0, 0.0);
        for (k, wk) in w.iter().enumerate() {
            let ph = TAU * f * k as f64 / rate;
            re += wk * ph.cos();
            im += wk * ph.sin();
        }
        let p = re * re + im * im;
        if p > best {
            best = p;
            best_f = f;
        }
        f += 0.005;
    }
    best_f
}

#[test]
fn profile_induced_frequency_scales_with_speed() {
    // The wheelbase is eleven wavelengths, so that both axles are excited in phase and the
    // heave forcing is strongest.
    let tractor = TractorParams::khtz_242k();
    let wavelength = (tractor.front_axle + tractor.rear_axle) / 11.0;
    let profile = HarmonicProfile::new(
        0.0,
        vec![SpatialHarmonic {
            amplitude: 0.005,
            wavenumber: 1.0 / wavelength,
            phase: 0.0,
        }],
    )
    .unwrap();
    let ground: Arc<dyn HeightField> =
        Arc::new(TwoTrack::new(profile.clone(), profile, tractor.track).unwrap());
    let rate = 500.0;
    let mut found = Vec::new();
    for speed in [2.0, 3.0] {
        // From the static equilibrium, so that the body modes (1-3 Hz) start nearly at rest.
        let (a0, mut s0) = build(&config(false, 0.0), flat());
        static_solve(&a0, &mut s0);
        let (a, mut s) = build(&config(false, speed), Arc::clone(&ground));
        s.q.clone_from(&s0.q);
        let (cols, rows) = rows(&a, &s, 5.0, rate);
        let k = col(&cols, "tractor.az");
        let az: Vec<f64> = rows.iter().filter(|r| r[0] >= 1.0).map(|r| r[k]).collect();
        let f = dominant_frequency(&az, rate, 5.0, 40.0);
        println!(
            "speed {speed} m/s: dominant az frequency {f:.3} Hz (v/lambda = {:.3} Hz)",
            speed / wavelength
        );
        found.push(f);
    }
    let ratio = found[1] / found[0];
    // 2 %: the frequency grid (0.005 Hz) and the Hann window's resolution of a pure tone in
    // 4 s (peak located to well under 0.1 Hz) make the ratio's error below 1 %.
    assert!((ratio / 1.5 - 1.0).abs() < 0.02, "ratio {ratio} vs 1.5");
    // And the frequency is the spatial frequency crossed at speed: f = v / lambda.
    assert!((found[0] / (2.0 / wavelength) - 1.0).abs() < 0.02);
}

// ---------------------------------------------------------------------------------------
// Tyre curves (unit level)
// ---------------------------------------------------------------------------------------

/// The speed governor holds a creeping target as well as the working speed: its
/// feed-forward is the resistance at the target, with the rolling resistance's and the draft's
/// regularisation below about 0.1 m/s (the full values drove a target of 0.05 m/s at 0.09 m/s).
/// What is left is the proportional governor's steady error, (feed-forward − resistance)/K_p:
/// the feed-forward puts the whole weight on the tractor's tyres, while the sower's wheels
/// carry part of it on theirs. Measured: 0.3 % (tractor) and 2.2 % (assembly) at 0.05 m/s,
/// 0.2 % at 2.8 m/s; the bound is 5 %.
#[test]
fn governor_holds_creeping_and_working_speeds() {
    for sower in [false, true] {
        for target in [0.05, SPEED] {
            let (a, s) = build(&config(sower, target), flat());
            let (cols, rows) = rows(&a, &s, 8.0, 20.0);
            let (t, vx) = (col(&cols, "t"), col(&cols, "tractor.vx"));
            let late: Vec<f64> = rows.iter().filter(|r| r[t] >= 4.0).map(|r| r[vx]).collect();
            let mean = late.iter().sum::<f64>() / late.len() as f64;
            assert!(
                (mean / target - 1.0).abs() < 0.05,
                "sower {sower}, target {target} m/s: mean forward speed {mean} m/s"
            );
        }
    }
}

#[test]
fn skid_polynomial_is_monotone_on_0_to_15_percent_and_inverts() {
    let s = SkidPolynomial::default();
    s.check().unwrap();
    let p_max = s.max_force();
    // Monotone: skid strictly increasing on a fine grid of forces up to 15 % skid.
    let mut prev = s.skid(0.0);
    assert_eq!(prev, 0.0);
    for k in 1..=10_000 {
        let p = p_max * k as f64 / 10_000.0;
        let d = s.skid(p);
        assert!(d > prev, "not increasing at P = {p}");
        assert!(s.slope(p) > 0.0);
        prev = d;
    }
    assert!((prev - 0.15).abs() < 1e-9);
    // Inverse: both ways within 1e-9 (the Newton iteration stops at 1e-12 relative).
    for k in 0..=1500 {
        let d = 0.15 * k as f64 / 1500.0;
        let p = s.invert(d);
        assert!((s.skid(p) - d).abs() < 1e-9, "skid(invert({d}))");
        if p > 0.0 {
            assert!((s.invert(s.skid(p)) / p - 1.0).abs() < 1e-9);
        }
    }
    // The force is odd in the skid, scales with the load, and saturates beyond 15 %.
    let fz = s.reference_load;
    assert!((s.force(0.05, fz) + s.force(-0.05, fz)).abs() < 1e-9);
    assert!((s.force(0.05, 2.0 * fz) / s.force(0.05, fz) - 2.0).abs() < 1e-12);
    assert_eq!(s.force(0.3, fz), s.force(0.15, fz));
}

#[test]
fn magic_formula_peaks_at_mu_fz() {
    for m in [
        MagicFormula::longitudinal_soil(),
        MagicFormula::lateral_soil(),
    ] {
        let fz = 20e3;
        // Peak where C atan(Bx - E(Bx - atan Bx)) = pi/2: solve for x by bisection.
        let arg = |x: f64| {
            let bx = m.b * x;
            m.c * (bx - m.e * (bx - bx.atan())).atan()
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if arg(mid) < FRAC_PI_2 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let x_peak = 0.5 * (lo + hi);
        assert!((m.force(x_peak, fz) - m.mu * fz).abs() < 1e-9 * fz);
        // No larger value anywhere on a grid of slips, and odd symmetry.
        let max = (0..=20_000)
            .map(|k| m.force(k as f64 * 1e-4, fz))
            .fold(f64::MIN, f64::max);
        assert!(max <= m.mu * fz * (1.0 + 1e-12));
        assert!((m.force(-0.1, fz) + m.force(0.1, fz)).abs() < 1e-9);
        assert_eq!(m.force(0.1, 0.0), 0.0);
        assert_eq!(m.force(0.1, -1.0), 0.0);
        println!(
            "peak at slip {x_peak:.4}: {:.1} N = mu F_z",
            m.force(x_peak, fz)
        );
    }
}

// ---------------------------------------------------------------------------------------
// Driveline, towed wheels, initial state
// ---------------------------------------------------------------------------------------

#[test]
fn rigid_driveline_turns_the_four_wheels_together() {
    // The preset's driveline is a constraint u_fl = u_fr = u_rl = u_rr on the spin joints'
    // rates relative to their half-frames; on the seedbed the four wheels see different
    // ground, so any leak of the constraint would show. The `omega` columns are those rates.
    let run = seedbed_run();
    let wheels = ["fl", "fr", "rl", "rr"];
    let idx: Vec<usize> = wheels
        .iter()
        .map(|w| col(&run.cols, &format!("wheel.{w}.omega")))
        .collect();
    let mut worst: f64 = 0.0;
    for r in &run.rows {
        for &k in &idx[1..] {
            worst = worst.max((r[k] - r[idx[0]]).abs() / r[idx[0]].abs());
        }
    }
    println!("rigid driveline: max relative spin difference {worst:e}");
    // u = G v + g holds the rows to rounding at every evaluation.
    assert!(worst < 1e-12, "{worst:e}");
    // The free (coupled) driveline lets them differ over the same field.
    let mut cfg = config(true, SPEED);
    cfg.tractor.driveline = mta_models::params::Driveline::Coupled;
    let field: Arc<dyn HeightField> =
        Arc::new(PaperField::Seedbed.two_track(cfg.tractor.track).unwrap());
    let (a, s) = build(&cfg, Arc::clone(&field));
    let (cols, rows) = rows(&a, &s, 2.0, 100.0);
    let (fl, rr) = (col(&cols, "wheel.fl.omega"), col(&cols, "wheel.rr.omega"));
    let spread = rows
        .iter()
        .map(|r| (r[fl] - r[rr]).abs())
        .fold(0.0, f64::max);
    println!("coupled driveline: max |omega_fl - omega_rr| {spread:e} rad/s");
    assert!(spread > 1e-4, "{spread:e}");
}

#[test]
fn towed_sower_wheels_roll_without_slip_at_their_design_radius() {
    // With `wheel_spin = "rolling"` each support wheel's material point at the design radius
    // below its centre has no horizontal longitudinal velocity: omega_abs r_e = e1 . v_C,
    // with omega_abs the wheel's absolute angular velocity about its axle.
    let cfg = config(true, SPEED);
    let r_e = cfg.sower.as_ref().unwrap().axle_height;
    let field: Arc<dyn HeightField> =
        Arc::new(PaperField::Seedbed.two_track(cfg.tractor.track).unwrap());
    let (a, s) = build(&cfg, field);
    let sower_wheels = &a.wheels[4..];
    let mut worst: f64 = 0.0;
    simulate_ws(&a, &s, 2.0, 100.0, 1e-6, |ws, _t, _u| {
        for &w in sower_wheels {
            let pose = ws.pose(w);
            let axis = pose.rotation * Vec3::y();
            let e1 = axis.cross(&Vec3::z()).normalize();
            let vc = ws.point_velocity(w, &pose.translation);
            let omega = ws.angular_velocity_world(w).dot(&axis);
            worst = worst.max((omega * r_e - e1.dot(&vc)).abs());
        }
    });
    for ty in &a.tyres[4..] {
        let mut ws = Workspace::new(&a.model);
        let u = appell::reduced::velocities_from_pseudo(&a.model, &mut ws, 0.0, &s.q, &s.v)
            .map(|_| ws.u_full().clone_owned())
            .unwrap();
        appell::kinematics::update_kinematics(&a.model, &mut ws, &s.q, u.as_slice()).unwrap();
        let st = ty.state(&ws, u.as_slice());
        // No slip-based force on a constrained wheel: its longitudinal force is the rolling
        // resistance (the constraint carries the rest).
        assert_eq!(st.slip, 0.0);
        assert!(st.fz > 0.0);
        assert_eq!(st.fx, st.rolling);
    }
    println!("rolling sower wheels: max |omega r_e - v_x| {worst:e} m/s");
    assert!(worst < 1e-12, "{worst:e}");
}

#[test]
fn initial_state_is_the_static_equilibrium_on_rough_ground() {
    // On the ploughed field (the wheels on different heights and slopes) the initial state must
    // leave no pseudo-acceleration in the parked machine (brakes on: forward motion and spins
    // held, since slip-based tyre forces vanish at rest): the tyres and the soil carry the
    // weight where the machine stands. The design geometry starts off equilibrium by the
    // roughness under the wheels.
    let cfg = config(true, SPEED);
    let field: Arc<dyn HeightField> =
        Arc::new(PaperField::Ploughed.two_track(cfg.tractor.track).unwrap());
    let (a, s) = build(&cfg, Arc::clone(&field));
    let parked = a.parked().unwrap();
    let accel = |q: &[f64]| {
        let mut ws = Workspace::new(&parked.model);
        appell::reduced::choose_partition(&parked.model, &mut ws, 0.0, q).unwrap();
        let v0 = vec![0.0; parked.model.nv()];
        reduced_dynamics(&parked.model, &mut ws, 0.0, q, &v0, None)
            .unwrap()
            .amax()
    };
    let settled = accel(&s.q);
    let raw = accel(&a.design_state(&*field).unwrap().q);
    println!("initial pseudo-accelerations (parked): settled {settled:e}, design geometry {raw:e}");
    // The solve's tolerance is 1e-10 on the largest pseudo-acceleration (modes::equilibrium).
    assert!(settled <= 1e-8, "{settled:e}");
    assert!(raw > 1e3 * settled.max(1e-12));
    // Moving at the working speed from there.
    let mut ws = Workspace::new(&a.model);
    appell::reduced::velocities_from_pseudo(&a.model, &mut ws, 0.0, &s.q, &s.v).unwrap();
    let vx = ws.u_full()[a.model.u_index("front.vx").unwrap()];
    assert!((vx - SPEED).abs() < 1e-12, "{vx}");
}

/// Parked on flat ground (speed 0, governor target 0) after a small push: the tractor comes
/// to rest and stays there, and the integrator does not crawl. Taken literally, the constant
/// rolling resistance of eq. (2), $-\mu F_z \operatorname{sign} v$, flips by $2\mu F_z$
/// (≈ 5 kN per wheel) at every sign change of the creeping contact speed.
#[test]
fn parked_tractor_comes_to_rest_without_chatter() {
    let (a, mut s) = build(&config(false, 0.0), flat());
    let m = &a.model;
    let mut ws = Workspace::new(m);
    appell::reduced::velocities_from_pseudo(m, &mut ws, s.t, &s.q, &s.v).unwrap();
    // A 5 cm/s push forward.
    let mut u = ws.u_full().as_slice().to_vec();
    u[m.u_index("front.vx").expect("front.vx")] += 0.05;
    appell::reduced::pseudo_from_velocities(&ws, &u, &mut s.v);
    let front = m.body_id("front").expect("front");
    let mut v_late = 0.0f64;
    let summary = simulate_ws(&a, &s, 3.0, 100.0, 1e-6, |ws, t, _| {
        if t > 2.5 {
            v_late = v_late.max(ws.com_velocity(front).norm());
        }
    });
    let st = summary.stats;
    println!("{st:?}, speed after 2.5 s at most {v_late:e} m/s");
    assert!(v_late < 1e-3, "still moving: {v_late} m/s");
    assert!(st.rejected < 20 && st.accepted < 1000, "{st:?}");
}

/// A working speed that is not finite is refused when the start is formed, naming it (it
/// used to pass into the state and stop the run at t = 0 with "non-finite state").
#[test]
fn a_non_finite_speed_is_refused_at_the_start() {
    let ground = flat();
    for speed in [f64::NAN, f64::INFINITY] {
        let a = Assembly::build(&config(false, speed), Arc::clone(&ground)).expect("builds");
        for e in [
            a.initial_state(&*ground).unwrap_err(),
            a.design_state(&*ground).unwrap_err(),
        ] {
            assert!(
                matches!(e, appell::DynamicsError::NonFinite { what: "speed", .. }),
                "{e}"
            );
        }
    }
}
