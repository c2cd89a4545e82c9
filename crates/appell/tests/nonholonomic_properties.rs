//! Properties of the constrained (Maggi / Gibbs–Appell) equations on random trees with random
//! velocity constraints, against an independent formulation: the Lagrange-multiplier (KKT)
//! system of the same constrained tree, built from the holonomic mass matrix (CRBA) and bias
//! (RNEA), and finite differences of the constraint residual along the motion for
//! $\gamma = \dot b - \dot A u$. Plus the error paths of the partition (redundant,
//! conflicting, singular) and the rheonomic and slipping built-ins.
//!
//! The random trees come from a seed (proptest draws the body count and the seed; a failure
//! prints both, so a case is reproducible with `tree_from_seed`).

use std::ops::ControlFlow;

use appell::dynamics::{bias, mass_matrix};
use appell::integrate::Settings;
use appell::reduced::{
    MassProjection, choose_partition, reduced_dynamics, set_partition, velocities_from_pseudo,
};
use appell::simulation::{Method, SimOptions, simulate};
use appell::spatial::axis_angle;
use appell::{
    Direction, DrivenJoint, DynamicsError, Inertia, JointCoupling, JointKind, Mat3, Model,
    ModelBuilder, Plane, PointVelocity, RollingContact, State, TimeFunction, Transform, Vec3,
    WORLD, Workspace,
};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

// ------------------------------------------------------------------ random numbers

/// SplitMix64: a tiny deterministic generator for the tree shapes.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn index(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    fn vec3(&mut self, s: f64) -> Vec3 {
        Vec3::new(
            self.uniform(-s, s),
            self.uniform(-s, s),
            self.uniform(-s, s),
        )
    }
    fn unit(&mut self) -> Vec3 {
        loop {
            let v = self.vec3(1.0);
            let n = v.norm();
            if n > 0.2 && n <= 1.0 {
                return v / n;
            }
        }
    }
    fn rotation(&mut self) -> Mat3 {
        let axis = self.unit();
        axis_angle(&axis, self.uniform(-3.0, 3.0))
    }
}

// ------------------------------------------------------------------ random constrained trees

/// A random tree of `n_bodies` bodies (revolute, prismatic, spherical and free joints, random
/// placements and inertias) with random point-velocity and knife-edge constraints (at most
/// `nu - 1` rows, some with prescribed time-dependent values), and a random state.
struct Sample {
    model: Model,
    t: f64,
    q: Vec<f64>,
    v: Vec<f64>,
    tau: Vec<f64>,
}

fn tree_from_seed(n_bodies: usize, seed: u64) -> Sample {
    let mut rng = Rng(seed);
    let mut b = ModelBuilder::new();
    let mut names: Vec<String> = Vec::new();
    let mut nq_total = 0;
    for i in 0..n_bodies {
        let name = format!("b{i}");
        // Principal moments with the triangle inequality, random principal axes.
        let (j1, j2) = (rng.uniform(0.05, 1.0), rng.uniform(0.05, 1.0));
        let j3 = rng.uniform((j1 - j2).abs() + 0.01, j1 + j2);
        let r = rng.rotation();
        let inertia = r * Mat3::from_diagonal(&Vec3::new(j1, j2, j3)) * r.transpose();
        b.body(
            &name,
            Inertia::new(rng.uniform(0.5, 5.0), rng.vec3(0.3), inertia),
        );
        let parent = if i == 0 || rng.index(4) == 0 {
            WORLD.to_string()
        } else {
            names[rng.index(names.len())].clone()
        };
        let kind = match rng.index(4) {
            0 => JointKind::Revolute { axis: rng.unit() },
            1 => JointKind::Prismatic { axis: rng.unit() },
            2 => JointKind::Spherical,
            _ => JointKind::Free,
        };
        nq_total += kind.nq();
        let placement = Transform::from_xyz_rpy(rng.vec3(0.5), rng.vec3(3.0));
        b.joint(format!("j{i}"), kind, parent, &name, placement);
        names.push(name);
    }
    let nu = nq_total; // nq == nu for every joint kind
    let n_rows = 1 + rng.index(nu.saturating_sub(1).clamp(1, 5));
    let n_rows = n_rows.min(nu - 1);
    for k in 0..n_rows {
        let body = names[rng.index(names.len())].clone();
        let point = rng.vec3(0.4);
        let dir = rng.unit();
        let c = match rng.index(3) {
            0 => PointVelocity::new(format!("c{k}"), body, point, Direction::World(dir)),
            1 => PointVelocity::new(format!("c{k}"), body, point, Direction::Body(dir)),
            _ => PointVelocity::knife_edge(format!("c{k}"), body, point, dir),
        };
        let c = if rng.index(2) == 0 {
            let (a0, a1, w) = (
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(0.5, 3.0),
            );
            c.with_value(TimeFunction::new(move |t| {
                let (s, co) = (w * t).sin_cos();
                [a0 + a1 * s, a1 * w * co, -a1 * w * w * s]
            }))
        } else {
            c
        };
        b.constraint(c);
    }
    let model = b.build().expect("valid random model");
    // Cardan pitch kept well inside ±π/2.
    let q = (0..model.nq()).map(|_| rng.uniform(-1.2, 1.2)).collect();
    let v = (0..model.nv()).map(|_| rng.uniform(-2.0, 2.0)).collect();
    let tau = (0..model.nu()).map(|_| rng.uniform(-5.0, 5.0)).collect();
    Sample {
        model,
        t: rng.uniform(0.0, 2.0),
        q,
        v,
        tau,
    }
}

fn max_abs<'a>(x: impl IntoIterator<Item = &'a f64>) -> f64 {
    x.into_iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// $A u - b$ at $(t, q)$ for joint velocities `u` (on a scratch workspace).
fn residual_vector(model: &Model, t: f64, q: &[f64], u: &[f64]) -> DVector<f64> {
    let mut ws = Workspace::new(model);
    choose_partition(model, &mut ws, t, q).expect("partition near the sample");
    ws.constraint_matrix() * DVector::from_column_slice(u) - ws.constraint_rhs()
}

/// The solution of the multiplier (KKT) form of the constrained equations,
/// $\begin{bmatrix} M & A^T \\ A & 0 \end{bmatrix}\begin{bmatrix}\dot u \\ -\lambda\end{bmatrix}
///  = \begin{bmatrix}\tau - h \\ \gamma\end{bmatrix}$, with $M$ and $h$ from the holonomic
/// algorithms at the same $(q, u)$.
fn kkt_udot(
    model: &Model,
    q: &[f64],
    u: &[f64],
    tau: &[f64],
    a: &DMatrix<f64>,
    gamma: &DVector<f64>,
) -> DVector<f64> {
    let (nu, m) = (model.nu(), a.nrows());
    let mut ws = Workspace::new(model);
    let mass = mass_matrix(model, &mut ws, q).expect("mass matrix").clone();
    let h = bias(model, &mut ws, q, u).expect("bias").clone();
    let mut k = DMatrix::zeros(nu + m, nu + m);
    k.view_mut((0, 0), (nu, nu)).copy_from(&mass);
    k.view_mut((0, nu), (nu, m)).copy_from(&a.transpose());
    k.view_mut((nu, 0), (m, nu)).copy_from(a);
    let mut rhs = DVector::zeros(nu + m);
    for i in 0..nu {
        rhs[i] = tau[i] - h[i];
    }
    rhs.rows_mut(nu, m).copy_from(gamma);
    // The multipliers can be ~1e11 (stiff constraint combinations of the random trees), and a
    // plain LU solve is then good to ~1e-10 of |λ| in u̇ too: for the regression draw
    // (4, 16491028468201106357) it was off by 7e-3 where the reduced equations are within 5e-7.
    // Two steps of iterative refinement with the residual in double-double make the reference
    // the exact solution of the f64 data to working precision.
    let lu = k.clone().full_piv_lu();
    let mut x = lu.solve(&rhs).expect("KKT system regular");
    for _ in 0..2 {
        let r = residual_dd(&k, &x, &rhs);
        x += lu.solve(&r).expect("KKT system regular");
    }
    x.rows(0, nu).into_owned()
}

/// $b - K x$ with every product and sum carried in double-double (Knuth's two-sum, the
/// two-product by a fused multiply-add), rounded once at the end.
fn residual_dd(k: &DMatrix<f64>, x: &DVector<f64>, b: &DVector<f64>) -> DVector<f64> {
    DVector::from_fn(b.len(), |i, _| {
        let (mut hi, mut lo) = (b[i], 0.0f64);
        for j in 0..x.len() {
            let p = -k[(i, j)] * x[j];
            let p_err = (-k[(i, j)]).mul_add(x[j], -p);
            let s = hi + p;
            let t = s - hi;
            lo += ((hi - (s - t)) + (p - t)) + p_err;
            hi = s;
        }
        hi + lo
    })
}

/// Central difference of $r(t) = A(q(t), t)\,u(t) - b(q(t), t)$ along the motion
/// ($q$ advanced by $H(q) u$, $u$ by $\dot u$; the second-order terms of the path cancel in
/// the central difference), Richardson-extrapolated from steps $h$ and $h/2$; since
/// $\dot r = A\dot u - \gamma$ this gives $\gamma_{fd} = A \dot u - \dot r_{fd}$.
/// Error $O(h^4)$ plus rounding $O(\epsilon/h)$.
fn gamma_fd(
    model: &Model,
    t: f64,
    q: &[f64],
    u: &[f64],
    udot: &[f64],
    a: &DMatrix<f64>,
    h: f64,
) -> DVector<f64> {
    let mut qdot = vec![0.0; model.nq()];
    model.q_dot(q, u, &mut qdot).expect("q_dot");
    let at = |s: f64| {
        let qs: Vec<f64> = q.iter().zip(&qdot).map(|(x, d)| x + s * d).collect();
        let us: Vec<f64> = u.iter().zip(udot).map(|(x, d)| x + s * d).collect();
        residual_vector(model, t + s, &qs, &us)
    };
    let d = |h: f64| (at(h) - at(-h)) / (2.0 * h);
    let rdot = (d(h / 2.0) * 4.0 - d(h)) / 3.0;
    a * DVector::from_column_slice(udot) - rdot
}

/// Largest errors seen, relative to their tolerances' scales (for the report).
#[derive(Default, Debug, Clone, Copy)]
struct Worst {
    ag: f64,
    agb: f64,
    udot: f64,
    gamma: f64,
}

thread_local! {
    static WORST: std::cell::Cell<Worst> = std::cell::Cell::new(Worst::default());
}

fn note(f: impl FnOnce(&mut Worst)) {
    WORST.with(|w| {
        let mut x = w.get();
        f(&mut x);
        w.set(x);
    });
}

/// Checks one sample; `Err` describes the failure, `Ok(false)` rejects a degenerate draw
/// (dependent rows or a nearly singular partition).
/// [`check_sample_with`] for both ways of forming the reduced mass matrix.
fn check_sample(s: &Sample) -> Result<bool, String> {
    let mut accepted = true;
    for projection in [MassProjection::PseudoVelocity, MassProjection::JointSpace] {
        accepted &= check_sample_with(s, projection).map_err(|e| format!("{projection:?}: {e}"))?;
    }
    Ok(accepted)
}

fn check_sample_with(s: &Sample, projection: MassProjection) -> Result<bool, String> {
    let model = &s.model;
    let mut ws = Workspace::new(model);
    ws.set_mass_projection(projection);
    match choose_partition(model, &mut ws, s.t, &s.q) {
        Ok(()) => {}
        Err(DynamicsError::RedundantConstraints { .. })
        | Err(DynamicsError::ConflictingConstraints { .. }) => return Ok(false),
        Err(e) => return Err(format!("partition: {e}")),
    }
    // Nearly singular configurations (G, g, w of size 1e3 and more) are rejected: there
    // the finite-difference check below loses its meaning, not the equations theirs.
    if ws.partition_quality() < 1e-3 {
        return Ok(false);
    }
    velocities_from_pseudo(model, &mut ws, s.t, &s.q, &s.v).map_err(|e| e.to_string())?;
    reduced_dynamics(model, &mut ws, s.t, &s.q, &s.v, Some(&s.tau))
        .map_err(|e| format!("reduced dynamics: {e}"))?;
    let a = ws.constraint_matrix().clone();
    let b = ws.constraint_rhs().clone();
    let g = ws.g().clone();
    let gv = ws.g_vec().clone();
    let (nu, nv) = (model.nu(), model.nv());
    if g.shape() != (nu, nv) || a.shape() != (nu - nv, nu) {
        return Err(format!("shapes: A {:?}, G {:?}", a.shape(), g.shape()));
    }
    // A G = 0 and A g = b, relative to the sizes involved.
    let sa = max_abs(a.iter());
    let ag = &a * &g;
    let tol_ag = 1e-10 * sa * max_abs(g.iter()).max(1.0);
    note(|w| w.ag = w.ag.max(max_abs(ag.iter()) / tol_ag * 1e-10));
    if max_abs(ag.iter()) > tol_ag {
        return Err(format!("|A G| = {:e} > {tol_ag:e}", max_abs(ag.iter())));
    }
    let agb = &a * &gv - &b;
    let tol_agb = 1e-10 * (sa * max_abs(gv.iter()) + max_abs(b.iter())).max(sa);
    note(|w| w.agb = w.agb.max(max_abs(agb.iter()) / tol_agb * 1e-10));
    if max_abs(agb.iter()) > tol_agb {
        return Err(format!(
            "|A g - b| = {:e} > {tol_agb:e}",
            max_abs(agb.iter())
        ));
    }
    // u = G v + g, and the independent components are v.
    let u = ws.u_full().clone();
    let ug = &g * DVector::from_column_slice(&s.v) + &gv;
    if max_abs((&u - &ug).iter()) > 1e-12 * max_abs(u.iter()).max(1.0) {
        return Err("u != G v + g".into());
    }
    for (j, &k) in ws.independent().iter().enumerate() {
        if u[k] != s.v[j] {
            return Err(format!("u[{k}] is not pseudo-velocity {j}"));
        }
    }
    // Reduced mass matrix: symmetric positive definite, equal to G^T M G.
    let mred = ws.reduced_mass_matrix().clone();
    let sm = max_abs(mred.iter());
    let asym = max_abs((&mred - mred.transpose()).iter());
    if asym > 1e-12 * sm {
        return Err(format!("G^T M G not symmetric ({asym:e})"));
    }
    let eig = mred.clone().symmetric_eigen();
    let lmin = eig.eigenvalues.min();
    if lmin <= 0.0 {
        return Err(format!(
            "G^T M G not positive definite (eigenvalue {lmin:e})"
        ));
    }
    let mut scratch = Workspace::new(model);
    let mass = mass_matrix(model, &mut scratch, &s.q).unwrap().clone();
    let gmg = g.transpose() * &mass * &g;
    if max_abs((&gmg - &mred).iter()) > 1e-11 * sm {
        return Err("reduced mass matrix != G^T M G".into());
    }
    // u̇ against the multiplier form.
    let udot = ws.udot_full().clone();
    let gamma = ws.constraint_gamma().clone();
    let reference = kkt_udot(model, &s.q, u.as_slice(), &s.tau, &a, &gamma);
    let cond = eig.eigenvalues.max() / lmin;
    let scale = max_abs(reference.iter()).max(1.0);
    let err = max_abs((&udot - &reference).iter());
    let tol = 1e-12 * cond.max(1.0) * scale + 1e-10 * scale;
    note(|w| w.udot = w.udot.max(err / scale));
    if err > tol {
        return Err(format!(
            "u̇ differs from the multiplier solution by {err:e} (tol {tol:e}, cond {cond:e})"
        ));
    }
    // u̇ = G v̇ + w satisfies the differentiated constraint A u̇ = γ.
    let au = &a * &udot - &gamma;
    if max_abs(au.iter()) > 1e-9 * (sa * max_abs(udot.iter()) + max_abs(gamma.iter())).max(1.0) {
        return Err(format!("A u̇ - γ = {:e}", max_abs(au.iter())));
    }
    // γ against finite differences of A u - b along the motion.
    // Step on the time scale of the motion (some draws have fast dependent velocities).
    let h = 1e-3 / max_abs(u.iter()).max(max_abs(udot.iter()).sqrt()).max(1.0);
    let fd = gamma_fd(model, s.t, &s.q, u.as_slice(), udot.as_slice(), &a, h);
    let gscale = (sa * max_abs(u.iter()) * max_abs(u.iter()).max(1.0))
        .max(max_abs(gamma.iter()))
        .max(1.0);
    let gerr = max_abs((&fd - &gamma).iter());
    note(|w| w.gamma = w.gamma.max(gerr / gscale));
    if gerr > 1e-8 * gscale {
        return Err(format!(
            "γ = {gamma:?} differs from finite differences {fd:?} by {gerr:e}"
        ));
    }
    Ok(true)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 2048,
        max_global_rejects: 1_000_000,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// On random constrained trees: A G = 0, A g = b, G^T M G symmetric positive definite,
    /// u̇ = G v̇ + w equal to the Lagrange-multiplier solution, γ equal to the derivative of
    /// the constraint along the motion.
    #[test]
    fn reduced_equations_match_multiplier_form(n_bodies in 1usize..6, seed in any::<u64>()) {
        let s = tree_from_seed(n_bodies, seed);
        prop_assume!(s.model.nu() >= 2);
        match check_sample(&s) {
            Ok(accepted) => prop_assume!(accepted),
            Err(msg) => {
                return Err(TestCaseError::fail(format!(
                    "tree_from_seed({n_bodies}, {seed}) [nu = {}, m = {}]: {msg}",
                    s.model.nu(),
                    s.model.n_constraint_rows()
                )))
            }
        }
    }
}

/// The draws are mostly usable (the rejection above does not hide everything).
#[test]
fn random_samples_are_mostly_accepted() {
    let mut accepted = 0;
    let total = 200;
    for seed in 0..total {
        let s = tree_from_seed(1 + (seed as usize % 5), seed);
        if s.model.nu() >= 2 && check_sample(&s).expect("property") {
            accepted += 1;
        }
    }
    eprintln!(
        "{accepted} of {total} accepted; largest relative errors {:?}",
        WORST.with(|w| w.get())
    );
    assert!(
        accepted * 10 >= total * 7,
        "only {accepted} of {total} accepted"
    );
}

// ------------------------------------------------------------------ small hand-made models

/// A planar body on a carrier (x, y prismatic, yaw revolute), the Chaplygin-sleigh skeleton.
fn planar_builder() -> ModelBuilder {
    let mut b = ModelBuilder::new();
    b.body("cx", Inertia::zero());
    b.joint(
        "x",
        JointKind::Prismatic { axis: Vec3::x() },
        WORLD,
        "cx",
        Transform::identity(),
    );
    b.body("cy", Inertia::zero());
    b.joint(
        "y",
        JointKind::Prismatic { axis: Vec3::y() },
        "cx",
        "cy",
        Transform::identity(),
    );
    b.body("sled", Inertia::diagonal(1.5, Vec3::zeros(), 0.1, 0.1, 0.2));
    b.joint(
        "theta",
        JointKind::Revolute { axis: Vec3::z() },
        "cy",
        "sled",
        Transform::identity(),
    );
    b
}

fn partition_error(model: &Model, q: &[f64]) -> DynamicsError {
    let mut ws = Workspace::new(model);
    choose_partition(model, &mut ws, 0.0, q).expect_err("dependent rows must be reported")
}

fn sorted(mut v: Vec<String>) -> Vec<String> {
    v.sort();
    v
}

#[test]
fn the_same_knife_edge_twice_is_redundant() {
    let mut b = planar_builder();
    for name in ["knife", "knife_again"] {
        b.constraint(PointVelocity::knife_edge(
            name,
            "sled",
            Vec3::new(-0.3, 0.0, 0.0),
            Vec3::y(),
        ));
    }
    let model = b.build().unwrap();
    match partition_error(&model, &[0.1, -0.2, 0.7]) {
        DynamicsError::RedundantConstraints { constraints } => {
            assert_eq!(sorted(constraints), ["knife", "knife_again"]);
        }
        e => panic!("expected RedundantConstraints, got {e:?}"),
    }
}

/// Two knife edges on one axle (same longitudinal position, different lateral offsets, same
/// lateral direction) constrain the same velocity: the two wheels of a rigid axle.
#[test]
fn two_parallel_knife_edges_on_one_axle_are_redundant() {
    let mut b = planar_builder();
    b.constraint(PointVelocity::knife_edge(
        "left_wheel",
        "sled",
        Vec3::new(-0.3, 0.4, 0.0),
        Vec3::y(),
    ));
    b.constraint(PointVelocity::knife_edge(
        "right_wheel",
        "sled",
        Vec3::new(-0.3, -0.4, 0.0),
        Vec3::y(),
    ));
    // A third, independent row: nothing of it is named.
    b.constraint(PointVelocity::new(
        "no_climb",
        "sled",
        Vec3::zeros(),
        Direction::World(Vec3::new(1.0, 1.0, 0.0)),
    ));
    let model = b.build().unwrap();
    match partition_error(&model, &[0.0, 0.0, 0.4]) {
        DynamicsError::RedundantConstraints { constraints } => {
            assert_eq!(sorted(constraints), ["left_wheel", "right_wheel"]);
        }
        e => panic!("expected RedundantConstraints, got {e:?}"),
    }
}

#[test]
fn the_same_row_with_different_values_conflicts() {
    let mut b = planar_builder();
    let row = |name: &str, value: f64| {
        PointVelocity::new(name, "sled", Vec3::zeros(), Direction::World(Vec3::x()))
            .with_value(TimeFunction::constant(value))
    };
    b.constraint(row("cruise_1", 1.0));
    b.constraint(row("cruise_2", 2.0));
    let model = b.build().unwrap();
    match partition_error(&model, &[0.0, 0.0, 0.3]) {
        DynamicsError::ConflictingConstraints { constraints } => {
            assert_eq!(sorted(constraints), ["cruise_1", "cruise_2"]);
        }
        e => panic!("expected ConflictingConstraints, got {e:?}"),
    }
    // The same value twice is merely redundant.
    let mut b = planar_builder();
    b.constraint(row("cruise_1", 1.0));
    b.constraint(row("cruise_2", 1.0));
    let model = b.build().unwrap();
    assert!(matches!(
        partition_error(&model, &[0.0, 0.0, 0.3]),
        DynamicsError::RedundantConstraints { .. }
    ));
}

#[test]
fn named_partitions() {
    let mut b = planar_builder();
    b.constraint(PointVelocity::knife_edge(
        "knife",
        "sled",
        Vec3::new(-0.3, 0.0, 0.0),
        Vec3::y(),
    ));
    let model = b.build().unwrap();
    let q = [0.0, 0.0, 0.0];
    let mut ws = Workspace::new(&model);
    // Heading 0: the knife-edge row is (-sin θ, cos θ, -a) = (0, 1, -0.3).
    set_partition(&model, &mut ws, 0.0, &q, &["x", "theta"]).unwrap();
    assert_eq!(ws.independent(), [0, 2]);
    assert_eq!(ws.dependent(), [1]);
    velocities_from_pseudo(&model, &mut ws, 0.0, &q, &[1.0, 2.0]).unwrap();
    let u = ws.u_full();
    assert_eq!((u[0], u[2]), (1.0, 2.0));
    assert!((u[1] - 0.6).abs() < 1e-15, "ẏ = a θ̇, got {}", u[1]);
    // The order of the names does not matter.
    set_partition(&model, &mut ws, 0.0, &q, &["theta", "x"]).unwrap();
    assert_eq!(ws.independent(), [0, 2]);
    // At θ = 0.5 every velocity enters the row: ẋ can be dependent.
    let q_turned = [0.0, 0.0, 0.5];
    set_partition(&model, &mut ws, 0.0, &q_turned, &["theta", "y"]).unwrap();
    assert_eq!(ws.dependent(), [0]);
    velocities_from_pseudo(&model, &mut ws, 0.0, &q_turned, &[0.4, 2.0]).unwrap();
    assert!(ws.constraint_residual(ws.u_full().as_slice()) < 1e-15);
    // ẋ does not enter the row at θ = 0: it cannot be dependent.
    let mut ws = Workspace::new(&model);
    assert_eq!(
        set_partition(&model, &mut ws, 0.0, &q, &["y", "theta"]),
        Err(DynamicsError::SingularPartition)
    );
    assert_eq!(
        set_partition(&model, &mut ws, 0.0, &q, &["x", "nope"]),
        Err(DynamicsError::UnknownVelocity {
            name: "nope".into()
        })
    );
    assert!(matches!(
        set_partition(&model, &mut ws, 0.0, &q, &["x"]),
        Err(DynamicsError::Dimension { .. })
    ));
}

fn dop853(rate: f64) -> SimOptions {
    SimOptions {
        method: Method::Dop853,
        settings: Settings::default()
            .rtol(1e-12)
            .atol(1e-12)
            .max_steps(1_000_000),
        sample_rate: Some(rate),
        switch_partitions: true,
    }
}

/// A double pendulum whose first joint follows $f(t) = 0.3 + 0.5\sin 2t$: $q_1 = f(t)$ over
/// the run (the constraint is on the velocity; the position follows by integration).
#[test]
fn driven_joint_follows_its_motion() {
    let f = |t: f64| {
        let (s, c) = (2.0 * t).sin_cos();
        [0.3 + 0.5 * s, 1.0 * c, -2.0 * s]
    };
    let mut b = ModelBuilder::new();
    b.body(
        "upper",
        Inertia::diagonal(2.0, Vec3::new(0.0, 0.0, -0.4), 0.05, 0.05, 0.01),
    );
    b.joint(
        "shoulder",
        JointKind::Revolute { axis: Vec3::y() },
        WORLD,
        "upper",
        Transform::identity(),
    );
    b.body(
        "lower",
        Inertia::diagonal(1.0, Vec3::new(0.0, 0.0, -0.3), 0.03, 0.03, 0.01),
    );
    b.joint(
        "elbow",
        JointKind::Revolute { axis: Vec3::y() },
        "upper",
        "lower",
        Transform::from_translation(Vec3::new(0.0, 0.0, -0.8)),
    );
    b.constraint(DrivenJoint::new("drive", "shoulder", TimeFunction::new(f)));
    let model = b.build().unwrap();
    assert_eq!(model.nv(), 1);
    let mut ws = Workspace::new(&model);
    let q0 = [f(0.0)[0], 0.2];
    choose_partition(&model, &mut ws, 0.0, &q0).unwrap();
    assert_eq!(ws.independent(), [1], "the elbow stays free");
    let state = State {
        t: 0.0,
        q: q0.to_vec(),
        v: vec![-0.5],
    };
    let (mut worst, mut worst_rate, mut samples) = (0.0f64, 0.0f64, 0);
    let mut obs = |_: &Model, _: &Workspace, t: f64, q: &[f64], u: &[f64], _: &[f64]| {
        worst = worst.max((q[0] - f(t)[0]).abs());
        worst_rate = worst_rate.max((u[0] - f(t)[1]).abs());
        samples += 1;
        ControlFlow::Continue(())
    };
    simulate(&model, &state, 3.0, &dop853(50.0), &mut obs).unwrap();
    assert_eq!(samples, 151);
    assert!(worst <= 1e-9, "driven joint off its motion by {worst:e}");
    assert!(worst_rate <= 1e-12, "driven rate off by {worst_rate:e}");
}

/// A wheel on a planar carrier (x, y, heading ψ) spinning about its axle, rolling on the
/// plane z = 0 with a prescribed slip ratio.
fn wheel_model(radius: f64, slip: TimeFunction) -> Model {
    let mut b = planar_builder_for_wheel();
    b.constraint(
        RollingContact::new(
            "tyre",
            "wheel",
            Vec3::zeros(),
            Vec3::y(),
            radius,
            Plane::horizontal(0.0),
        )
        .with_slip(slip),
    );
    b.build().unwrap()
}

fn planar_builder_for_wheel() -> ModelBuilder {
    let mut b = ModelBuilder::new();
    b.body("cx", Inertia::zero());
    b.joint(
        "x",
        JointKind::Prismatic { axis: Vec3::x() },
        WORLD,
        "cx",
        Transform::identity(),
    );
    b.body("cy", Inertia::zero());
    b.joint(
        "y",
        JointKind::Prismatic { axis: Vec3::y() },
        "cx",
        "cy",
        Transform::identity(),
    );
    b.body("fork", Inertia::diagonal(5.0, Vec3::zeros(), 0.2, 0.2, 0.3));
    b.joint(
        "psi",
        JointKind::Revolute { axis: Vec3::z() },
        "cy",
        "fork",
        Transform::identity(),
    );
    b.body(
        "wheel",
        Inertia::diagonal(2.0, Vec3::zeros(), 0.1, 0.2, 0.1),
    );
    b.joint(
        "spin",
        JointKind::Revolute { axis: Vec3::y() },
        "fork",
        "wheel",
        Transform::from_translation(Vec3::new(0.0, 0.0, 0.4)),
    );
    b
}

/// With slip ratio δ the wheel centre moves at $(1 - \delta)\,\omega r$ along its heading and
/// not sideways, over a whole run (here with a time-varying δ).
#[test]
fn rolling_contact_with_slip_sets_the_centre_speed() {
    let r = 0.4;
    let delta = |t: f64| {
        let (s, c) = (1.5 * t).sin_cos();
        [0.1 + 0.05 * s, 0.075 * c, -0.1125 * s]
    };
    let model = wheel_model(r, TimeFunction::new(delta));
    assert_eq!(model.nv(), 2);
    let wheel = model.body_id("wheel").unwrap();
    let spin = model.u_index("spin").unwrap();
    let psi = model.u_index("psi").unwrap();
    let state = State {
        t: 0.0,
        q: vec![0.0, 0.0, 0.3, 0.0],
        v: vec![0.0, 0.0],
    };
    // Start: choose the partition and set ψ̇ = 0.7, spin rate 5 (whichever are independent).
    let mut ws = Workspace::new(&model);
    set_partition(&model, &mut ws, 0.0, &state.q, &["psi", "spin"]).unwrap();
    let v0 = vec![0.7, 5.0];
    let state = State { v: v0, ..state };
    let mut worst = 0.0f64;
    let mut samples = 0;
    let mut obs = |_: &Model, ws: &Workspace, t: f64, q: &[f64], u: &[f64], _: &[f64]| {
        let heading = Vec3::new(q[psi].cos(), q[psi].sin(), 0.0);
        let lateral = Vec3::new(-q[psi].sin(), q[psi].cos(), 0.0);
        let vc = ws.point_velocity(wheel, &ws.pose(wheel).translation);
        let omega = u[spin];
        worst = worst
            .max((vc.dot(&heading) - (1.0 - delta(t)[0]) * omega * r).abs())
            .max(vc.dot(&lateral).abs())
            .max(vc.z.abs());
        samples += 1;
        ControlFlow::Continue(())
    };
    simulate(&model, &state, 2.0, &dop853(50.0), &mut obs).unwrap();
    assert_eq!(samples, 101);
    assert!(worst <= 1e-12, "centre speed off (1 - δ) ω r by {worst:e}");
    // Constant slip, single evaluation: speed = (1 - δ) ω r exactly.
    let model = wheel_model(r, TimeFunction::constant(0.25));
    let mut ws = Workspace::new(&model);
    let q = [1.0, 2.0, -0.4, 0.3];
    set_partition(&model, &mut ws, 0.0, &q, &["psi", "spin"]).unwrap();
    velocities_from_pseudo(&model, &mut ws, 0.0, &q, &[0.0, 4.0]).unwrap();
    let u = ws.u_full();
    let speed = (u[0] * u[0] + u[1] * u[1]).sqrt();
    assert!((speed - 0.75 * 4.0 * r).abs() < 1e-14, "speed {speed}");
}

/// γ of the rolling contact (the involved one: contact-point geometry turning with the wheel)
/// against finite differences, for a leaning, steering, spinning wheel on tilted planes,
/// with and without slip.
#[test]
fn rolling_contact_gamma_matches_finite_differences() {
    let mut rng = Rng(7);
    for case in 0..40 {
        let mut b = ModelBuilder::new();
        b.body("base", Inertia::diagonal(3.0, Vec3::zeros(), 0.1, 0.1, 0.1));
        b.joint(
            "float",
            JointKind::Free,
            WORLD,
            "base",
            Transform::identity(),
        );
        b.body(
            "wheel",
            Inertia::diagonal(1.0, Vec3::zeros(), 0.05, 0.1, 0.05),
        );
        let axis = rng.unit();
        b.joint(
            "spin",
            JointKind::Revolute { axis },
            "base",
            "wheel",
            Transform::from_xyz_rpy(rng.vec3(0.3), rng.vec3(1.0)),
        );
        let plane = Plane {
            point: rng.vec3(0.5),
            normal: (Vec3::z() + rng.vec3(0.3)).normalize(),
        };
        let contact = RollingContact::new("tyre", "wheel", rng.vec3(0.1), rng.unit(), 0.35, plane);
        let contact = match case % 3 {
            0 => contact,
            1 => contact.longitudinal_only(),
            _ => {
                let (a, w) = (rng.uniform(0.05, 0.2), rng.uniform(0.5, 2.0));
                contact.with_slip(TimeFunction::new(move |t| {
                    let (s, c) = (w * t).sin_cos();
                    [a * s, a * w * c, -a * w * w * s]
                }))
            }
        };
        b.constraint(contact);
        let model = b.build().unwrap();
        let q: Vec<f64> = (0..model.nq()).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let tau: Vec<f64> = (0..model.nu()).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let t = rng.uniform(0.0, 3.0);
        let s = Sample {
            model,
            t,
            q,
            v,
            tau,
        };
        if let Err(msg) = check_sample(&s) {
            panic!("rolling case {case}: {msg}");
        }
    }
}

/// `model` at a random state (Cardan pitch well inside ±π/2) with random forces.
fn random_sample(model: Model, rng: &mut Rng) -> Sample {
    let q: Vec<f64> = (0..model.nq()).map(|_| rng.uniform(-1.2, 1.2)).collect();
    let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-2.0, 2.0)).collect();
    let tau: Vec<f64> = (0..model.nu()).map(|_| rng.uniform(-3.0, 3.0)).collect();
    Sample {
        model,
        t: rng.uniform(0.0, 2.0),
        q,
        v,
        tau,
    }
}

/// Checks the models `draw(seed)` builds for seeds 0..60, each at a random state drawn with
/// the generator it returns; at least 40 draws must be usable. Returns the $n_v$ of the usable
/// draws.
fn check_draws(draw: impl Fn(u64) -> (Model, Rng)) -> Vec<usize> {
    let mut checked = Vec::new();
    for seed in 0..60u64 {
        let (model, mut rng) = draw(seed);
        let nv = model.nv();
        match check_sample(&random_sample(model, &mut rng)) {
            Ok(true) => checked.push(nv),
            Ok(false) => {}
            Err(msg) => panic!("seed {seed}: {msg}"),
        }
    }
    assert!(checked.len() >= 40, "only {} usable draws", checked.len());
    checked
}

/// A builder holding the bodies and joints of `model` (no constraints), to extend.
fn rebuild(model: &Model) -> ModelBuilder {
    let mut b = ModelBuilder::new();
    for body in model.bodies() {
        b.body(&body.name, body.inertia);
        let parent = body
            .parent
            .map_or(WORLD.to_string(), |p| model.body(p).name.clone());
        b.joint(
            &body.joint.name,
            body.joint.kind,
            parent,
            &body.name,
            body.joint.placement,
        );
    }
    b
}

/// The driven joint's γ and the reduced equations with it, against the multiplier form.
#[test]
fn driven_joint_in_random_trees_matches_multiplier_form() {
    check_draws(|seed| {
        let base = tree_from_seed(2 + (seed as usize % 4), 1000 + seed);
        // Rebuild with a driven revolute/prismatic joint added as a new leaf.
        let mut rng = Rng(seed);
        let mut b = rebuild(&base.model);
        b.body("leaf", Inertia::diagonal(1.0, rng.vec3(0.3), 0.1, 0.1, 0.1));
        let parent = base.model.bodies()[rng.index(base.model.n_bodies())]
            .name
            .clone();
        b.joint(
            "driven",
            JointKind::Revolute { axis: rng.unit() },
            parent,
            "leaf",
            Transform::from_xyz_rpy(rng.vec3(0.5), rng.vec3(1.0)),
        );
        b.constraint(DrivenJoint::new(
            "drive",
            "driven",
            TimeFunction::new(|t| [t.sin(), t.cos(), -t.sin()]),
        ));
        b.constraint(PointVelocity::knife_edge(
            "edge",
            "leaf",
            rng.vec3(0.3),
            rng.unit(),
        ));
        (b.build().unwrap(), rng)
    });
}

/// Constant rows eliminated once per partition (a gear-type [`JointCoupling`] between two new
/// leaves, a [`DrivenJoint`] on one of them, random knife edges) against the multiplier form;
/// the coupling's row has two entries, so its elimination fills the other rows (P ≠ 0). The
/// draws span one to several eight-lane blocks of the projection (`reduced/projection.rs`),
/// full and padded.
#[test]
fn joint_coupling_in_random_trees_matches_multiplier_form() {
    let nvs = check_draws(|seed| {
        let base = tree_from_seed(2 + (seed as usize % 4), 2000 + seed);
        let mut rng = Rng(seed ^ 0x5eed);
        let mut b = rebuild(&base.model);
        for leaf in ["la", "lb", "lc"] {
            b.body(leaf, Inertia::diagonal(1.0, rng.vec3(0.3), 0.1, 0.2, 0.15));
            let parent = base.model.bodies()[rng.index(base.model.n_bodies())]
                .name
                .clone();
            b.joint(
                format!("j_{leaf}"),
                JointKind::Revolute { axis: rng.unit() },
                parent,
                leaf,
                Transform::from_xyz_rpy(rng.vec3(0.5), rng.vec3(1.0)),
            );
        }
        let ratio = rng.uniform(0.5, 3.0);
        b.constraint(
            JointCoupling::new("gear", [("j_la", 1.0), ("j_lb", -ratio)])
                .with_value(TimeFunction::new(|t| [0.0, 0.3 * t.cos(), -0.3 * t.sin()])),
        );
        b.constraint(DrivenJoint::new(
            "drive",
            "j_lc",
            TimeFunction::new(|t| [t.sin(), t.cos(), -t.sin()]),
        ));
        b.constraint(PointVelocity::knife_edge(
            "edge",
            "la",
            rng.vec3(0.3),
            rng.unit(),
        ));
        (b.build().unwrap(), rng)
    });
    for (what, hit) in [
        ("one padded block", nvs.iter().any(|&n| n < 8)),
        ("one full block", nvs.contains(&8)),
        (
            "more than one block",
            nvs.iter().any(|&n| n > 8 && n % 8 != 0),
        ),
    ] {
        assert!(hit, "no draw with {what}: n_v {nvs:?}");
    }
}

/// A named partition that makes a coupled velocity independent and its partner dependent
/// gives the same accelerations as the chosen one (same $u$).
#[test]
fn named_partition_through_a_coupling() {
    let mut b = ModelBuilder::new();
    b.body(
        "a",
        Inertia::diagonal(1.0, Vec3::new(0.1, 0.0, 0.0), 0.1, 0.2, 0.3),
    );
    b.body(
        "b",
        Inertia::diagonal(2.0, Vec3::new(0.0, 0.2, 0.0), 0.2, 0.1, 0.3),
    );
    b.joint(
        "ja",
        JointKind::Revolute { axis: Vec3::z() },
        WORLD,
        "a",
        Transform::identity(),
    );
    b.joint(
        "jb",
        JointKind::Revolute { axis: Vec3::x() },
        "a",
        "b",
        Transform::from_xyz_rpy(Vec3::new(0.5, 0.0, 0.0), Vec3::zeros()),
    );
    b.constraint(JointCoupling::new("gear", [("ja", 2.0), ("jb", -1.0)]));
    let model = b.build().unwrap();
    let q = [0.3, -0.4];
    let mut udots = Vec::new();
    for indep in ["ja", "jb"] {
        let mut ws = Workspace::new(&model);
        set_partition(&model, &mut ws, 0.0, &q, &[indep]).unwrap();
        // u = (0.5, 1.0) satisfies 2 u_a - u_b = 0.
        let v = [if indep == "ja" { 0.5 } else { 1.0 }];
        reduced_dynamics(&model, &mut ws, 0.0, &q, &v, Some(&[0.7, -0.2])).unwrap();
        assert!((ws.u_full()[0] - 0.5).abs() < 1e-15 && (ws.u_full()[1] - 1.0).abs() < 1e-15);
        udots.push(ws.udot_full().clone());
    }
    let d = (&udots[0] - &udots[1]).amax();
    assert!(
        d < 1e-12 * udots[0].amax(),
        "udot differs by {d:e}: {udots:?}"
    );
    // The coupling holds in the accelerations too.
    assert!((2.0 * udots[0][0] - udots[0][1]).abs() < 1e-12 * udots[0].amax());
}

/// Draws that once failed the property above (kept as regressions).
#[test]
fn regression_draws() {
    for (n, seed) in [(4usize, 16491028468201106357u64), (5, 8858099733719186434)] {
        let s = tree_from_seed(n, seed);
        if let Err(msg) = check_sample(&s) {
            panic!("tree_from_seed({n}, {seed}): {msg}");
        }
    }
}
