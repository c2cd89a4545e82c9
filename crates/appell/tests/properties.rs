//! Property tests over random trees built with [`ModelBuilder`], covering every joint kind:
//! revolute about random (and exact ±x/±y/±z) axes, prismatic, spherical, free (as a root and
//! below other bodies), fixed joints that merge links, and massless intermediate bodies with
//! massive descendants; random placements, inertias and states (Cardan pitch within ±1.2 rad).
//!
//! Tolerances:
//! * *Finite differences* (W_C, W_ω, a0_C, ε0): central differences with step h = 1e-6 along
//!   $\dot q = H(q)u$. With positions O(1) m and $|\dot q| \lesssim 15$, the truncation error
//!   $h^2 |\dddot x|/6$ is below 1e-9 and the rounding error $\epsilon |x| / h$ about 1e-10; the
//!   bound 1e-6 · (1 + |value|) leaves three orders of margin.
//! * *Algebraic identities* (energy, Gibbs–Appell sums against CRBA/RNEA, inverse of forward
//!   dynamics, the free joint against its six-joint chain): the two sides are computed by
//!   different but exact formulas, so they agree to rounding, a few hundred ε of the magnitudes
//!   involved; the bound is 1e-10 relative to those magnitudes. Comparing two *solutions* of
//!   $M \dot u = f$ (ABA vs Cholesky, mapped forward dynamics) is scaled by the condition
//!   number of M as well, the factor by which rounding is amplified in a solve.

use appell::dynamics::{
    bias, crba, forward_dynamics, forward_dynamics_crba, gravity, inverse_dynamics, kinetic_energy,
    mass_matrix,
};
use appell::kinematics::{update_kinematics, update_positions};
use appell::structural::{assemble_bias, assemble_mass_matrix, update_structural};
use appell::{Inertia, JointKind, Mat3, Model, ModelBuilder, Transform, Vec3, WORLD, Workspace};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

const CASES: u32 = 256;
const FD_STEP: f64 = 1e-6;
const FD_TOL: f64 = 1e-6;
const ALG_TOL: f64 = 1e-10;

// ------------------------------------------------------------------ random trees

#[derive(Clone, Debug)]
enum KindSpec {
    Revolute(Vec3),
    Prismatic(Vec3),
    Spherical,
    Free,
    Fixed,
}

#[derive(Clone, Debug)]
struct LinkSpec {
    parent_sel: usize,
    kind: KindSpec,
    xyz: Vec3,
    rpy: Vec3,
    massless: bool,
    mass: f64,
    com: Vec3,
    abc: Vec3,
    irpy: Vec3,
    /// Raw state in [-1, 1], scaled per joint kind.
    q: [f64; 6],
    u: [f64; 6],
    tau: [f64; 6],
}

fn vec3(range: std::ops::Range<f64>) -> impl Strategy<Value = Vec3> {
    prop::array::uniform3(range).prop_map(Vec3::from)
}

fn axis() -> impl Strategy<Value = Vec3> {
    prop_oneof![
        1 => (0usize..3, prop::bool::ANY).prop_map(|(k, neg)| {
            Vec3::ith(k, if neg { -1.0 } else { 1.0 })
        }),
        // Not normalised: the builder must normalise it.
        3 => vec3(-1.0..1.0).prop_filter("axis not too short", |a| a.norm() > 0.2),
    ]
}

fn kind() -> impl Strategy<Value = KindSpec> {
    prop_oneof![
        4 => axis().prop_map(KindSpec::Revolute),
        2 => axis().prop_map(KindSpec::Prismatic),
        2 => Just(KindSpec::Spherical),
        1 => Just(KindSpec::Free),
        2 => Just(KindSpec::Fixed),
    ]
}

fn link_spec() -> impl Strategy<Value = LinkSpec> {
    let geometry = (
        0usize..1000,
        kind(),
        vec3(-0.5..0.5),
        vec3(-3.2..3.2),
        prop::bool::weighted(0.3),
    );
    let mass = (
        0.5f64..5.0,
        vec3(-0.3..0.3),
        vec3(0.02..1.0),
        vec3(-3.2..3.2),
    );
    let state = (
        prop::array::uniform6(-1.0f64..1.0),
        prop::array::uniform6(-1.0f64..1.0),
        prop::array::uniform6(-1.0f64..1.0),
    );
    (geometry, mass, state).prop_map(
        |((parent_sel, kind, xyz, rpy, massless), (mass, com, abc, irpy), (q, u, tau))| LinkSpec {
            parent_sel,
            kind,
            xyz,
            rpy,
            massless,
            mass,
            com,
            abc,
            irpy,
            q,
            u,
            tau,
        },
    )
}

fn tree_spec() -> impl Strategy<Value = Vec<LinkSpec>> {
    prop::collection::vec(link_spec(), 1..=7)
}

/// Parent of link `i` (`None`: the world). Link 0 hangs on the world; later links pick an
/// earlier link, or (rarely) the world.
fn parent_of(specs: &[LinkSpec], i: usize) -> Option<usize> {
    if i == 0 {
        return None;
    }
    let s = specs[i].parent_sel % (i + 2);
    if s >= i {
        if s == i + 1 { None } else { Some(i - 1) }
    } else {
        Some(s)
    }
}

/// Whether link `i` carries mass. A revolute or prismatic link may be massless only when a
/// child link that carries mass hangs on it by a revolute, prismatic or fixed joint: then the
/// mass matrix stays positive definite (for generic axes). A spherical or free child would
/// not do: its own joint can absorb the massless parent's motion, and the tree is singular.
/// Fixed links may always be massless (they only add to their parent); spherical and free
/// links carry mass.
fn massive_links(specs: &[LinkSpec]) -> Vec<bool> {
    let n = specs.len();
    let mut massive = vec![true; n];
    for i in (0..n).rev() {
        let child_mass = (i + 1..n).any(|j| {
            parent_of(specs, j) == Some(i)
                && massive[j]
                && !matches!(specs[j].kind, KindSpec::Spherical | KindSpec::Free)
        });
        massive[i] = match specs[i].kind {
            KindSpec::Fixed => !specs[i].massless,
            KindSpec::Revolute(_) | KindSpec::Prismatic(_) => !(specs[i].massless && child_mass),
            KindSpec::Spherical | KindSpec::Free => true,
        };
    }
    massive
}

fn inertia_of(s: &LinkSpec, massive: bool) -> Inertia {
    if !massive {
        return Inertia::zero();
    }
    let (a, b, c) = (s.abc.x, s.abc.y, s.abc.z);
    let principal = Mat3::from_diagonal(&Vec3::new(b + c, a + c, a + b)) * (0.5 * s.mass);
    Inertia::in_frame(s.mass, &Transform::from_xyz_rpy(s.com, s.irpy), principal)
}

fn link_name(i: usize) -> String {
    format!("l{i}")
}

fn joint_name(i: usize) -> String {
    format!("j{i}")
}

/// Scaled coordinates, velocities and forces of link `i`'s joint (in the joint's own order).
fn joint_state(s: &LinkSpec) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let pi = std::f64::consts::PI;
    let q = match s.kind {
        KindSpec::Revolute(_) => vec![pi * s.q[0]],
        KindSpec::Prismatic(_) => vec![0.5 * s.q[0]],
        KindSpec::Spherical => vec![pi * s.q[0], 1.2 * s.q[1], pi * s.q[2]],
        KindSpec::Free => vec![
            s.q[0],
            s.q[1],
            s.q[2],
            pi * s.q[3],
            1.2 * s.q[4],
            pi * s.q[5],
        ],
        KindSpec::Fixed => vec![],
    };
    let n = q.len();
    let u = s.u[..n].iter().map(|x| 2.0 * x).collect();
    let tau = s.tau[..n].iter().map(|x| 10.0 * x).collect();
    (q, u, tau)
}

/// How free joints are built: all as `JointKind::Free`, or that of one link as the
/// equivalent chain prismatic x, y, z then revolute z, y, x through massless links.
#[derive(Clone, Copy, PartialEq)]
enum FreeAs {
    Free,
    Chain(usize),
}

/// The names of the six chain joints standing in for free joint `j`, in chain order, with
/// the free joint's coordinate (suffix) each one takes.
fn chain_joints(j: &str) -> [(String, &'static str); 6] {
    [
        (format!("{j}_px"), "x"),
        (format!("{j}_py"), "y"),
        (format!("{j}_pz"), "z"),
        (format!("{j}_rz"), "yaw"),
        (format!("{j}_ry"), "pitch"),
        (format!("{j}_rx"), "roll"),
    ]
}

struct Case {
    model: Model,
    q: Vec<f64>,
    u: Vec<f64>,
    tau: Vec<f64>,
}

fn build(specs: &[LinkSpec], free_as: FreeAs) -> Case {
    let massive = massive_links(specs);
    let mut b = ModelBuilder::new();
    for (i, s) in specs.iter().enumerate() {
        b.body(link_name(i), inertia_of(s, massive[i]));
    }
    for (i, s) in specs.iter().enumerate() {
        let parent = parent_of(specs, i).map_or(WORLD.to_string(), link_name);
        let placement = Transform::from_xyz_rpy(s.xyz, s.rpy);
        let kind = match s.kind {
            KindSpec::Revolute(axis) => JointKind::Revolute { axis },
            KindSpec::Prismatic(axis) => JointKind::Prismatic { axis },
            KindSpec::Spherical => JointKind::Spherical,
            KindSpec::Fixed => JointKind::Fixed,
            KindSpec::Free if free_as != FreeAs::Chain(i) => JointKind::Free,
            KindSpec::Free => {
                let chain = chain_joints(&joint_name(i));
                let axes = [
                    Vec3::x(),
                    Vec3::y(),
                    Vec3::z(),
                    Vec3::z(),
                    Vec3::y(),
                    Vec3::x(),
                ];
                let mut prev = parent;
                for (k, ((name, _), axis)) in chain.iter().zip(axes).enumerate() {
                    let kind = if k < 3 {
                        JointKind::Prismatic { axis }
                    } else {
                        JointKind::Revolute { axis }
                    };
                    let (child, x) = if k == 5 {
                        (link_name(i), Transform::identity())
                    } else {
                        let c = format!("{name}_link");
                        b.body(c.clone(), Inertia::zero());
                        (
                            c,
                            if k == 0 {
                                placement
                            } else {
                                Transform::identity()
                            },
                        )
                    };
                    b.joint(name.clone(), kind, prev, child.clone(), x);
                    prev = child;
                }
                continue;
            }
        };
        b.joint(joint_name(i), kind, parent, link_name(i), placement);
    }
    let model = b.build().expect("random trees are valid models");
    // State by name.
    let mut q = vec![f64::NAN; model.nq()];
    let mut u = vec![f64::NAN; model.nu()];
    let mut tau = vec![f64::NAN; model.nu()];
    for (i, s) in specs.iter().enumerate() {
        let (qs, us, ts) = joint_state(s);
        let j = joint_name(i);
        match &s.kind {
            KindSpec::Fixed => {}
            KindSpec::Free if free_as == FreeAs::Chain(i) => {
                // Chain coordinates X, Y, Z, γ, β, α; velocities are set by the callers
                // through the velocity transformation, here the raw values stand in.
                let order = [0, 1, 2, 5, 4, 3];
                for (k, (name, _)) in chain_joints(&j).iter().enumerate() {
                    let jt = model.joint(name).unwrap();
                    q[jt.q_index] = qs[order[k]];
                    u[jt.u_index] = us[k];
                    tau[jt.u_index] = ts[k];
                }
            }
            _ => {
                let jt = model.joint(&j).unwrap();
                q[jt.q_index..jt.q_index + qs.len()].copy_from_slice(&qs);
                u[jt.u_index..jt.u_index + us.len()].copy_from_slice(&us);
                tau[jt.u_index..jt.u_index + ts.len()].copy_from_slice(&ts);
            }
        }
    }
    assert!(q.iter().chain(&u).chain(&tau).all(|v| v.is_finite()));
    Case { model, q, u, tau }
}

fn cfg() -> ProptestConfig {
    // PROPTEST_CASES overrides the number of cases (e.g. for a long soak run).
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(CASES);
    ProptestConfig {
        cases,
        ..ProptestConfig::default()
    }
}

// ------------------------------------------------------------------ helpers

fn inf_norm(v: &DVector<f64>) -> f64 {
    v.amax()
}

fn sym_eigen(m: &DMatrix<f64>) -> (f64, f64) {
    let e = m.clone().symmetric_eigenvalues();
    (e.min(), e.max())
}

fn cond(m: &DMatrix<f64>) -> f64 {
    let (lo, hi) = sym_eigen(m);
    hi / lo
}

fn vee_skew(a: &Mat3) -> Vec3 {
    Vec3::new(
        0.5 * (a[(2, 1)] - a[(1, 2)]),
        0.5 * (a[(0, 2)] - a[(2, 0)]),
        0.5 * (a[(1, 0)] - a[(0, 1)]),
    )
}

/// `q ± h q_dot`.
fn perturbed(model: &Model, q: &[f64], u: &[f64], h: f64) -> (Vec<f64>, Vec<f64>) {
    let mut qd = vec![0.0; model.nq()];
    model.q_dot(q, u, &mut qd).expect("pitch within ±1.2 rad");
    let plus = q.iter().zip(&qd).map(|(a, b)| a + h * b).collect();
    let minus = q.iter().zip(&qd).map(|(a, b)| a - h * b).collect();
    (plus, minus)
}

fn assert_close_vec3(what: &str, got: &Vec3, want: &Vec3, tol: f64) -> Result<(), TestCaseError> {
    let err = (got - want).amax();
    prop_assert!(
        err <= tol * (1.0 + want.amax()),
        "{what}: got {got:?}, expected {want:?}, error {err:e}"
    );
    Ok(())
}

// ------------------------------------------------------------------ properties

proptest! {
    #![proptest_config(cfg())]

    /// The system's right-hand side is (q̇, v̇) = (H(q) u, reduced_dynamics) with the Cardan
    /// rates from the positions pass's batched sines and cosines: within a few ulps of
    /// `Model::q_dot`'s, which takes them from libm (both within 1 ulp of the exact values).
    #[test]
    fn system_rhs_is_q_dot_and_reduced_dynamics(specs in tree_spec()) {
        use appell::integrate::OdeSystem;
        let c = build(&specs, FreeAs::Free);
        let (m, nq) = (&c.model, c.model.nq());
        let mut sys = appell::simulation::MultibodySystem::new(m);
        let y: Vec<f64> = c.q.iter().chain(&c.u).copied().collect();
        let mut dydt = vec![0.0; y.len()];
        sys.rhs(0.0, &y, &mut dydt).unwrap();
        let mut qdot = vec![0.0; nq];
        m.q_dot(&c.q, &c.u, &mut qdot).unwrap();
        for (k, (a, b)) in dydt[..nq].iter().zip(&qdot).enumerate() {
            prop_assert!((a - b).abs() <= 1e-14 * (1.0 + b.abs()) * (1.0 + inf_norm(&DVector::from_column_slice(&c.u))), "q̇[{k}] {a} against {b}");
        }
        let mut ws = Workspace::new(m);
        let vdot = appell::reduced::reduced_dynamics(m, &mut ws, 0.0, &c.q, &c.u, None).unwrap();
        prop_assert_eq!(&dydt[nq..], vdot.as_slice());
    }

    /// M is symmetric positive definite and equals the Gibbs–Appell sum over W_C, W_ω.
    #[test]
    fn mass_matrix_is_spd_and_equals_the_structural_sum(specs in tree_spec()) {
        let c = build(&specs, FreeAs::Free);
        let (m, nu) = (&c.model, c.model.nu());
        prop_assume!(nu > 0);
        let mut ws = Workspace::new(m);
        let mm = mass_matrix(m, &mut ws, &c.q).unwrap().clone();
        let scale = mm.amax();
        prop_assert!((&mm - mm.transpose()).amax() <= 1e-14 * scale, "not symmetric");
        let (lo, hi) = sym_eigen(&mm);
        prop_assert!(lo > 0.0 && lo > 1e-12 * hi, "eigenvalues {lo:e} .. {hi:e}");
        prop_assert!(mm.clone().cholesky().is_some());
        update_kinematics(m, &mut ws, &c.q, &c.u).unwrap();
        update_structural(m, &mut ws);
        let mut sum = DMatrix::zeros(nu, nu);
        assemble_mass_matrix(m, &ws, &mut sum);
        prop_assert!((&sum - &mm).amax() <= ALG_TOL * scale, "Σ WᵀmW differs from CRBA by {:e}", (&sum - &mm).amax());
        // Bias: the Gibbs–Appell sum against RNEA, gravity against RNEA at u = 0.
        let h = bias(m, &mut ws, &c.q, &c.u).unwrap().clone();
        update_structural(m, &mut ws);
        let mut h_sum = DVector::zeros(nu);
        assemble_bias(m, &ws, &mut h_sum);
        let hs = inf_norm(&h).max(1.0);
        prop_assert!((&h_sum - &h).amax() <= ALG_TOL * hs, "Σ bias differs from RNEA by {:e}", (&h_sum - &h).amax());
        let g = gravity(m, &mut ws, &c.q).unwrap().clone();
        let zero = vec![0.0; nu];
        let h0 = bias(m, &mut ws, &c.q, &zero).unwrap().clone();
        prop_assert!((&g - &h0).amax() <= ALG_TOL * inf_norm(&g).max(1.0));
    }

    /// W_C u is the velocity of every centre of mass and W_ω u the body-axes angular
    /// velocity, both from central finite differences of the poses along q_dot = H(q) u.
    #[test]
    fn structural_matrices_are_velocity_jacobians(specs in tree_spec()) {
        let c = build(&specs, FreeAs::Free);
        let m = &c.model;
        let nb = m.n_bodies();
        let mut ws = Workspace::new(m);
        let (qp, qm) = perturbed(m, &c.q, &c.u, FD_STEP);
        let poses = |ws: &mut Workspace, q: &[f64]| {
            update_positions(m, ws, q).unwrap();
            m.body_ids().map(|b| (ws.com(b), ws.pose(b).rotation)).collect::<Vec<_>>()
        };
        let plus = poses(&mut ws, &qp);
        let minus = poses(&mut ws, &qm);
        update_positions(m, &mut ws, &c.q).unwrap();
        update_structural(m, &mut ws);
        let u = DVector::from_column_slice(&c.u);
        for (i, b) in m.body_ids().enumerate() {
            let v_fd = (plus[i].0 - minus[i].0) / (2.0 * FD_STEP);
            let v = ws.w_c(b) * &u;
            assert_close_vec3(&format!("v_C of {}", m.body(b).name), &Vec3::from_column_slice(v.as_slice()), &v_fd, FD_TOL)?;
            let r = ws.pose(b).rotation;
            let rdot = (plus[i].1 - minus[i].1) / (2.0 * FD_STEP);
            let w_fd = vee_skew(&(r.transpose() * rdot));
            let w = ws.w_omega(b) * &u;
            assert_close_vec3(&format!("ω of {}", m.body(b).name), &Vec3::from_column_slice(w.as_slice()), &w_fd, FD_TOL)?;
            // The velocities of the kinematics pass agree with the matrices.
            update_kinematics(m, &mut ws, &c.q, &c.u).unwrap();
            let vc = ws.com_velocity(b);
            assert_close_vec3("com_velocity", &vc, &Vec3::from_column_slice(v.as_slice()), ALG_TOL)?;
        }
        prop_assert_eq!(nb, m.bodies().len());
    }

    /// ½ uᵀ M u equals Σ ½ m |v_C|² + ½ ωᵀ J ω with v_C = W_C u, ω = W_ω u.
    #[test]
    fn kinetic_energy_from_structural_matrices(specs in tree_spec()) {
        let c = build(&specs, FreeAs::Free);
        let m = &c.model;
        let mut ws = Workspace::new(m);
        update_kinematics(m, &mut ws, &c.q, &c.u).unwrap();
        update_structural(m, &mut ws);
        let u = DVector::from_column_slice(&c.u);
        let mut t_bodies = 0.0;
        for b in m.body_ids() {
            let inertia = &m.body(b).inertia;
            let v: Vec3 = Vec3::from_column_slice((ws.w_c(b) * &u).as_slice());
            let w: Vec3 = Vec3::from_column_slice((ws.w_omega(b) * &u).as_slice());
            t_bodies += 0.5 * inertia.mass * v.norm_squared() + 0.5 * w.dot(&(inertia.inertia * w));
        }
        let t_ws = kinetic_energy(m, &ws);
        let mm = crba(m, &mut ws).clone();
        let t_m = 0.5 * u.dot(&(&mm * &u));
        let scale = t_m.abs() + 1e-3 * ALG_TOL;
        prop_assert!((t_bodies - t_m).abs() <= ALG_TOL * scale, "Σ bodies {t_bodies} vs ½uᵀMu {t_m}");
        prop_assert!((t_ws - t_m).abs() <= ALG_TOL * scale, "kinetic_energy {t_ws} vs ½uᵀMu {t_m}");
    }

    /// Inverse dynamics of forward dynamics returns τ (ABA and CRBA + Cholesky), the two
    /// forward dynamics agree, and forward dynamics of inverse dynamics returns u̇.
    #[test]
    fn inverse_of_forward_dynamics(specs in tree_spec()) {
        let c = build(&specs, FreeAs::Free);
        let (m, nu) = (&c.model, c.model.nu());
        prop_assume!(nu > 0);
        let mut ws = Workspace::new(m);
        let mm = mass_matrix(m, &mut ws, &c.q).unwrap().clone();
        let h = bias(m, &mut ws, &c.q, &c.u).unwrap().clone();
        let tau = DVector::from_column_slice(&c.tau);
        let kappa = cond(&mm);
        let a = forward_dynamics(m, &mut ws, &c.q, &c.u, &c.tau).unwrap().clone();
        let b = forward_dynamics_crba(m, &mut ws, &c.q, &c.u, &c.tau).unwrap().clone();
        for (name, udot) in [("ABA", &a), ("CRBA", &b)] {
            let back = inverse_dynamics(m, &mut ws, &c.q, &c.u, udot.as_slice()).unwrap().clone();
            let scale = inf_norm(&tau) + inf_norm(&h) + mm.amax() * inf_norm(udot);
            let err = (&back - &tau).amax();
            prop_assert!(err <= ALG_TOL * scale, "{name}: |ID(FD(τ)) - τ| = {err:e}, scale {scale:e}");
        }
        let err = (&a - &b).amax();
        prop_assert!(err <= ALG_TOL * kappa * inf_norm(&a).max(1.0), "ABA vs CRBA: {err:e}, cond {kappa:e}");
        // The other way round, with u̇ = τ/10 as an arbitrary acceleration.
        let udot: Vec<f64> = c.tau.iter().map(|t| 0.1 * t).collect();
        let t2 = inverse_dynamics(m, &mut ws, &c.q, &c.u, &udot).unwrap().clone();
        let back = forward_dynamics(m, &mut ws, &c.q, &c.u, t2.as_slice()).unwrap().clone();
        let udot = DVector::from_vec(udot);
        let err = (&back - &udot).amax();
        prop_assert!(err <= ALG_TOL * kappa * (inf_norm(&udot) + 1.0), "FD(ID(u̇)): {err:e}, cond {kappa:e}");
        // And M u̇ + h = τ with the matrices themselves.
        let resid = (&mm * &a + &h - &tau).amax();
        prop_assert!(resid <= ALG_TOL * (inf_norm(&tau) + inf_norm(&h) + mm.amax() * inf_norm(&a)));
    }

    /// a0_C and ε0 are the time derivatives of W_C u and W_ω u along the motion at u̇ = 0.
    #[test]
    fn velocity_product_terms_are_derivatives(specs in tree_spec()) {
        let c = build(&specs, FreeAs::Free);
        let m = &c.model;
        let mut ws = Workspace::new(m);
        let u = DVector::from_column_slice(&c.u);
        let (qp, qm) = perturbed(m, &c.q, &c.u, FD_STEP);
        let vels = |ws: &mut Workspace, q: &[f64]| {
            update_positions(m, ws, q).unwrap();
            update_structural(m, ws);
            m.body_ids()
                .map(|b| (ws.w_c(b) * &u, ws.w_omega(b) * &u))
                .collect::<Vec<_>>()
        };
        let plus = vels(&mut ws, &qp);
        let minus = vels(&mut ws, &qm);
        update_kinematics(m, &mut ws, &c.q, &c.u).unwrap();
        update_structural(m, &mut ws);
        for (i, b) in m.body_ids().enumerate() {
            let a_fd = (plus[i].0 - minus[i].0) / (2.0 * FD_STEP);
            let e_fd = (plus[i].1 - minus[i].1) / (2.0 * FD_STEP);
            let name = &m.body(b).name;
            assert_close_vec3(&format!("a0_C of {name}"), &ws.a0_c(b), &Vec3::from_column_slice(a_fd.as_slice()), FD_TOL)?;
            assert_close_vec3(&format!("ε0 of {name}"), &ws.eps0(b), &Vec3::from_column_slice(e_fd.as_slice()), FD_TOL)?;
        }
    }

    /// A free joint (as the root, or below another body) equals prismatic x, y, z + revolute
    /// z, y, x (R = Rz Ry Rx) after the velocity transformation u_chain = T(q) u_free:
    /// M_free = Tᵀ M_chain T, h_free = Tᵀ (h_chain + M_chain Ṫ u), g_free = Tᵀ g_chain,
    /// and the forward dynamics map as u̇_free = T⁻¹ (u̇_chain − Ṫ u).
    #[test]
    fn free_joint_equals_six_joint_chain(mut specs in tree_spec(), pick in 0usize..7) {
        let k = pick % specs.len();
        specs[k].kind = KindSpec::Free;
        specs[k].massless = false;
        let a = build(&specs, FreeAs::Free);
        let b = build(&specs, FreeAs::Chain(k));
        let (ma, mb) = (&a.model, &b.model);
        prop_assert_eq!(ma.nu(), mb.nu());
        let nu = ma.nu();
        let jk = joint_name(k);
        let chain = chain_joints(&jk);
        // Column map for the velocities common to both models.
        let mut t = DMatrix::<f64>::zeros(nu, nu);
        for (ia, name) in ma.u_names().iter().enumerate() {
            if let Some(ib) = mb.u_index(name) {
                t[(ib, ia)] = 1.0;
            }
        }
        // The free joint's coordinates from the chain's, then H(q) from Model::q_dot.
        let mut qa = a.q.clone();
        for (name, suffix) in &chain {
            let jb = mb.joint(name).unwrap();
            qa[ma.q_index(&format!("{jk}.{suffix}")).unwrap()] = b.q[jb.q_index];
        }
        let mut hq = DMatrix::<f64>::zeros(ma.nq(), nu);
        let mut col = vec![0.0; ma.nq()];
        for c in 0..nu {
            let mut e = vec![0.0; nu];
            e[c] = 1.0;
            ma.q_dot(&qa, &e, &mut col).unwrap();
            hq.set_column(c, &DVector::from_column_slice(&col));
        }
        for (name, suffix) in &chain {
            let ib = mb.joint(name).unwrap().u_index;
            let iq = ma.q_index(&format!("{jk}.{suffix}")).unwrap();
            t.set_row(ib, &hq.row(iq));
        }
        let ua = DVector::from_column_slice(&a.u);
        let ub = &t * &ua;
        // Ṫ u: the chain's rate derivatives that keep the free joint's speeds constant, from
        // a probe of the six-joint chain alone: ṙ = −E⁻¹ ε0 with E = ∂ω/∂r.
        let mut probe = ModelBuilder::new();
        let mut prev = WORLD.to_string();
        for (n, (name, _)) in chain.iter().enumerate() {
            let body = format!("probe{n}");
            let inertia = if n == 5 { Inertia::diagonal(1.0, Vec3::zeros(), 1.0, 1.0, 1.0) } else { Inertia::zero() };
            probe.body(body.clone(), inertia);
            let kind = mb.joint(name).unwrap().kind;
            probe.joint(name.clone(), kind, prev, body.clone(), Transform::identity());
            prev = body;
        }
        let probe = probe.build().unwrap();
        let mut pws = Workspace::new(&probe);
        let pq: Vec<f64> = chain.iter().map(|(n, _)| b.q[mb.joint(n).unwrap().q_index]).collect();
        let pu: Vec<f64> = chain.iter().map(|(n, _)| ub[mb.joint(n).unwrap().u_index]).collect();
        update_kinematics(&probe, &mut pws, &pq, &pu).unwrap();
        update_structural(&probe, &mut pws);
        let tip = probe.body_id("probe5").unwrap();
        let e = pws.w_omega(tip).fixed_view::<3, 3>(0, 3).into_owned();
        let rdot = -e.try_inverse().unwrap() * pws.eps0(tip);
        let mut tdot_u = DVector::<f64>::zeros(nu);
        for (n, (name, _)) in chain.iter().enumerate().skip(3) {
            tdot_u[mb.joint(name).unwrap().u_index] = rdot[n - 3];
        }

        let mut wa = Workspace::new(ma);
        let mut wb = Workspace::new(mb);
        let m_a = mass_matrix(ma, &mut wa, &qa).unwrap().clone();
        let m_b = mass_matrix(mb, &mut wb, &b.q).unwrap().clone();
        let m_mapped = t.transpose() * &m_b * &t;
        let scale = m_a.amax();
        prop_assert!((&m_mapped - &m_a).amax() <= ALG_TOL * scale, "M: {:e}", (&m_mapped - &m_a).amax());

        let h_a = bias(ma, &mut wa, &qa, ua.as_slice()).unwrap().clone();
        let h_b = bias(mb, &mut wb, &b.q, ub.as_slice()).unwrap().clone();
        let h_mapped = t.transpose() * (&h_b + &m_b * &tdot_u);
        let hs = inf_norm(&h_a) + scale * (inf_norm(&ua) + 1.0).powi(2);
        prop_assert!((&h_mapped - &h_a).amax() <= ALG_TOL * hs, "h: {:e}", (&h_mapped - &h_a).amax());

        let g_a = gravity(ma, &mut wa, &qa).unwrap().clone();
        let g_b = gravity(mb, &mut wb, &b.q).unwrap().clone();
        prop_assert!((t.transpose() * &g_b - &g_a).amax() <= ALG_TOL * inf_norm(&g_a).max(1.0));

        // Forward dynamics: τ_chain = T⁻ᵀ τ_free (equal power), then map the accelerations.
        let tau_a = DVector::from_column_slice(&a.tau);
        let tau_b = t.transpose().lu().solve(&tau_a).unwrap();
        let udot_a = forward_dynamics(ma, &mut wa, &qa, ua.as_slice(), tau_a.as_slice()).unwrap().clone();
        let udot_b = forward_dynamics(mb, &mut wb, &b.q, ub.as_slice(), tau_b.as_slice()).unwrap().clone();
        let mapped = t.clone().lu().solve(&(&udot_b - &tdot_u)).unwrap();
        let kappa = cond(&m_a) * cond(&(t.transpose() * &t)).sqrt();
        let err = (&mapped - &udot_a).amax();
        prop_assert!(err <= ALG_TOL * kappa * (inf_norm(&udot_a) + 1.0), "u̇: {err:e}, cond {kappa:e}");

        update_kinematics(ma, &mut wa, &qa, ua.as_slice()).unwrap();
        update_kinematics(mb, &mut wb, &b.q, ub.as_slice()).unwrap();
        let (ta, tb) = (kinetic_energy(ma, &wa), kinetic_energy(mb, &wb));
        prop_assert!((ta - tb).abs() <= ALG_TOL * (ta + 1e-12), "T: {ta} vs {tb}");
    }

    /// URDF export: the tree written by `write_urdf` and read back has the same M and h (to
    /// the rounding of the placements' `rpy` angles); written with one-DOF chains for the
    /// ball and free joints, the same body poses and, at $\dot q = H(q)\,u$, the same kinetic
    /// energy.
    #[test]
    fn urdf_export_reads_back_the_same_dynamics(specs in tree_spec()) {
        use appell::urdf::{RootJoint, UrdfExport, parse_urdf, write_urdf};
        let c = build(&specs, FreeAs::Free);
        let m = &c.model;
        let back = parse_urdf(&write_urdf(m, &UrdfExport::default()).unwrap(), RootJoint::Fixed).unwrap();
        prop_assert_eq!(back.q_names(), m.q_names());
        let (mut ws, mut wb) = (Workspace::new(m), Workspace::new(&back));
        let mass = mass_matrix(m, &mut ws, &c.q).unwrap().clone();
        let mass_b = mass_matrix(&back, &mut wb, &c.q).unwrap().clone();
        let scale = 1.0 + mass.amax();
        prop_assert!((&mass_b - &mass).amax() <= ALG_TOL * scale, "M: {:e}", (&mass_b - &mass).amax());
        let h = bias(m, &mut ws, &c.q, &c.u).unwrap().clone();
        let h_b = bias(&back, &mut wb, &c.q, &c.u).unwrap().clone();
        let hscale = 1.0 + h.amax();
        prop_assert!((&h_b - &h).amax() <= ALG_TOL * hscale, "h: {:e}", (&h_b - &h).amax());

        let options = UrdfExport::default().with_one_dof_joints(true);
        let chain = parse_urdf(&write_urdf(m, &options).unwrap(), RootJoint::Fixed).unwrap();
        prop_assert_eq!(chain.nu(), m.nu());
        let mut qdot = vec![0.0; m.nq()];
        m.q_dot(&c.q, &c.u, &mut qdot).unwrap();
        let pick = |x: &[f64]| -> Vec<f64> {
            chain.q_names().iter().map(|n| x[m.q_index(n).unwrap()]).collect()
        };
        let mut wc = Workspace::new(&chain);
        update_kinematics(m, &mut ws, &c.q, &c.u).unwrap();
        update_kinematics(&chain, &mut wc, &pick(&c.q), &pick(&qdot)).unwrap();
        for body in m.body_ids() {
            let other = chain.body_id(&m.body(body).name).unwrap();
            let (p, pc) = (ws.pose(body), wc.pose(other));
            let err = (p.rotation - pc.rotation).amax().max((p.translation - pc.translation).amax());
            prop_assert!(err <= ALG_TOL * (1.0 + p.translation.amax()), "pose of {}: {err:e}", m.body(body).name);
        }
        let (t, tc) = (kinetic_energy(m, &ws), kinetic_energy(&chain, &wc));
        prop_assert!((t - tc).abs() <= ALG_TOL * (1.0 + t), "kinetic energy {t} against {tc}");
    }
}

/// The generator really produces every feature the properties claim to cover.
#[test]
fn generator_covers_every_joint_kind() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let (mut rev, mut pri, mut sph, mut free_root, mut free_inner) = (0, 0, 0, 0, 0);
    let (mut merged, mut massless_inner, mut exact_axis) = (0, 0, 0);
    for _ in 0..CASES {
        let specs = tree_spec().new_tree(&mut runner).unwrap().current();
        let massive = massive_links(&specs);
        let c = build(&specs, FreeAs::Free);
        for (i, s) in specs.iter().enumerate() {
            match &s.kind {
                KindSpec::Revolute(a) => {
                    rev += 1;
                    exact_axis += usize::from(a.iter().filter(|x| **x == 0.0).count() == 2);
                }
                KindSpec::Prismatic(_) => pri += 1,
                KindSpec::Spherical => sph += 1,
                KindSpec::Free if parent_of(&specs, i).is_none() => free_root += 1,
                KindSpec::Free => free_inner += 1,
                KindSpec::Fixed => merged += usize::from(parent_of(&specs, i).is_some()),
            }
            if !massive[i] && !matches!(s.kind, KindSpec::Fixed) {
                massless_inner += 1;
            }
        }
        assert!(c.model.nu() <= 42);
    }
    let counts = [
        rev,
        pri,
        sph,
        free_root,
        free_inner,
        merged,
        massless_inner,
        exact_axis,
    ];
    assert!(counts.iter().all(|&n| n > 0), "coverage {counts:?}");
}
