//! Preallocated buffers for every algorithm: the right-hand side allocates nothing.

use nalgebra::{DMatrix, DVector, Matrix3xX, Matrix6, Matrix6xX};

use crate::error::DynamicsError;
use crate::model::{BodyId, Model};
use crate::spatial::{Force, Motion, SpatialInertia, Transform, Vec3};

/// Everything the algorithms write, allocated once for one [`Model`] by
/// [`Workspace::new`]. Results stay here and are readable after each call.
///
/// Spatial quantities are stored in world axes about the *reference point*
/// [`origin`](Self::origin), the root body's frame origin at the current configuration.
///
/// # Sizes
///
/// A workspace serves every model of the sizes it was made for, not only the model given to
/// [`Workspace::new`] (the evaluation plan lives in the model): the same numbers of bodies,
/// coordinates and velocities for the functions of [`kinematics`](crate::kinematics),
/// [`structural`](crate::structural) and [`dynamics`](crate::dynamics), and in addition
/// the same constraint rows (their number, and which of them have constant coefficients) for
/// those of [`reduced`](crate::reduced). [`check_sizes`](Self::check_sizes) tells whether it
/// fits a model. The dynamics functions that return a `Result` give
/// [`DynamicsError::WorkspaceMismatch`] for a workspace that does not fit; the few that
/// return their result directly ([`crba`](crate::dynamics::crba),
/// [`update_structural`](crate::structural::update_structural), the energies, ...) panic
/// (see their `# Panics` sections). A partition chosen for one model (the independent
/// velocities, [`choose_partition`](crate::reduced::choose_partition)) stays in use with
/// the next.
///
/// # Panics
///
/// The accessors that take a [`BodyId`] panic for an id beyond the workspace's bodies; an
/// id is a position in the model, so use ids of the model the workspace was evaluated for.
#[derive(Clone, Debug)]
pub struct Workspace {
    /// The sizes of the model it was made for.
    sizes: Sizes,
    pub(crate) origin: Vec3,
    pub(crate) pose: Vec<Transform>,
    pub(crate) jac: Matrix6xX<f64>,
    pub(crate) vel: Vec<Motion>,
    pub(crate) bias_acc: Vec<Motion>,
    pub(crate) acc0: Vec<Motion>,
    pub(crate) acc: Vec<Motion>,
    pub(crate) inertia_w: Vec<SpatialInertia>,
    pub(crate) com_w: Vec<Vec3>,
    pub(crate) ext: Vec<Force>,
    pub(crate) force: Vec<Force>,
    pub(crate) composite: Vec<SpatialInertia>,
    pub(crate) art: Vec<Matrix6<f64>>,
    pub(crate) pa: Vec<Force>,
    pub(crate) aba_u: Matrix6xX<f64>,
    pub(crate) aba_dinv: Vec<Matrix6<f64>>,
    pub(crate) aba_uu: DVector<f64>,
    pub(crate) mass: DMatrix<f64>,
    pub(crate) chol: DMatrix<f64>,
    pub(crate) h: DVector<f64>,
    pub(crate) gravity_tau: DVector<f64>,
    pub(crate) tau: DVector<f64>,
    pub(crate) udot: DVector<f64>,
    pub(crate) w_c: Vec<Matrix3xX<f64>>,
    pub(crate) w_omega: Vec<Matrix3xX<f64>>,
    pub(crate) a0_c: Vec<Vec3>,
    pub(crate) eps0: Vec<Vec3>,
    pub(crate) red: crate::reduced::Reduced,
    /// The positions pass's joint angles and their sines and cosines; `nq` long, which
    /// bounds the number of angles of every model of these sizes.
    pub(crate) angles: Vec<f64>,
    pub(crate) sines: Vec<f64>,
    pub(crate) cosines: Vec<f64>,
}

/// The sizes a workspace's buffers are made for (see [`Workspace`]).
#[derive(Clone, Debug, PartialEq, Eq)]
struct Sizes {
    n_bodies: usize,
    nq: usize,
    nu: usize,
    rows: usize,
    constant_rows: Vec<usize>,
}

impl Workspace {
    /// Allocates the buffers for `model` (and every model of its sizes, see [`Workspace`]).
    pub fn new(model: &Model) -> Self {
        let nb = model.n_bodies();
        let nu = model.nu();
        Self {
            sizes: Sizes {
                n_bodies: nb,
                nq: model.nq(),
                nu,
                rows: model.n_constraint_rows(),
                constant_rows: model.constant_rows().to_vec(),
            },
            origin: Vec3::zeros(),
            pose: vec![Transform::identity(); nb],
            jac: Matrix6xX::zeros(nu),
            vel: vec![Motion::zero(); nb],
            bias_acc: vec![Motion::zero(); nb],
            acc0: vec![Motion::zero(); nb],
            acc: vec![Motion::zero(); nb],
            inertia_w: vec![SpatialInertia::default(); nb],
            com_w: vec![Vec3::zeros(); nb],
            ext: vec![Force::zero(); nb],
            force: vec![Force::zero(); nb],
            composite: vec![SpatialInertia::default(); nb],
            art: vec![Matrix6::zeros(); nb],
            pa: vec![Force::zero(); nb],
            aba_u: Matrix6xX::zeros(nu),
            aba_dinv: vec![Matrix6::zeros(); nb],
            aba_uu: DVector::zeros(nu),
            mass: DMatrix::zeros(nu, nu),
            chol: DMatrix::zeros(nu, nu),
            h: DVector::zeros(nu),
            gravity_tau: DVector::zeros(nu),
            tau: DVector::zeros(nu),
            udot: DVector::zeros(nu),
            w_c: vec![Matrix3xX::zeros(nu); nb],
            w_omega: vec![Matrix3xX::zeros(nu); nb],
            a0_c: vec![Vec3::zeros(); nb],
            eps0: vec![Vec3::zeros(); nb],
            red: crate::reduced::Reduced::new(model),
            angles: vec![0.0; model.nq()],
            sines: vec![0.0; model.nq()],
            cosines: vec![0.0; model.nq()],
        }
    }

    /// Whether this workspace fits `model` (see [`Workspace`]): its numbers of bodies,
    /// coordinates, velocities and constraint rows, and which rows have constant
    /// coefficients, are the model's.
    ///
    /// # Errors
    ///
    /// [`DynamicsError::WorkspaceMismatch`] naming the first size that differs, with the
    /// model's value as `expected` and the workspace's as `found`.
    pub fn check_sizes(&self, model: &Model) -> Result<(), DynamicsError> {
        self.check_tree(model)?;
        self.check_constraints(model)
    }

    /// The tree's part of [`check_sizes`](Self::check_sizes): bodies, coordinates,
    /// velocities (what kinematics and the unconstrained dynamics need).
    #[inline]
    pub(crate) fn check_tree(&self, model: &Model) -> Result<(), DynamicsError> {
        let s = &self.sizes;
        if s.n_bodies == model.n_bodies() && s.nq == model.nq() && s.nu == model.nu() {
            Ok(())
        } else {
            Err(self.mismatch(model))
        }
    }

    /// The constraints' part of [`check_sizes`](Self::check_sizes).
    #[inline]
    fn check_constraints(&self, model: &Model) -> Result<(), DynamicsError> {
        let s = &self.sizes;
        if s.rows == model.n_constraint_rows() && s.constant_rows == model.constant_rows() {
            Ok(())
        } else {
            Err(self.mismatch(model))
        }
    }

    /// [`check_tree`](Self::check_tree) for the functions without a `Result`.
    #[inline]
    #[track_caller]
    pub(crate) fn assert_tree(&self, model: &Model) {
        if let Err(e) = self.check_tree(model) {
            panic!("{e}");
        }
    }

    /// The error naming the first size in which the workspace and `model` differ.
    #[cold]
    fn mismatch(&self, model: &Model) -> DynamicsError {
        let s = &self.sizes;
        let (model_rows, ws_rows) = (model.constant_rows(), &s.constant_rows);
        let counts = [
            ("bodies", model.n_bodies(), s.n_bodies),
            ("coordinates", model.nq(), s.nq),
            ("velocities", model.nu(), s.nu),
            ("constraint rows", model.n_constraint_rows(), s.rows),
            (
                "constant-coefficient constraint rows",
                model_rows.len(),
                ws_rows.len(),
            ),
        ];
        let first_row = model_rows
            .iter()
            .zip(ws_rows)
            .find(|(a, b)| a != b)
            .map(|(&a, &b)| ("constant-coefficient constraint row", a, b));
        let (what, expected, found) = counts
            .into_iter()
            .find(|(_, a, b)| a != b)
            .or(first_row)
            .unwrap_or(("bodies", s.n_bodies, s.n_bodies));
        DynamicsError::WorkspaceMismatch {
            what,
            expected,
            found,
        }
    }

    /// The reference point (world coordinates) about which spatial quantities are stored.
    pub fn origin(&self) -> Vec3 {
        self.origin
    }
    /// World pose of a body frame (after [`update_kinematics`](crate::kinematics::update_kinematics)).
    pub fn pose(&self, body: BodyId) -> &Transform {
        &self.pose[body.0]
    }
    /// World position of a body's centre of mass.
    pub fn com(&self, body: BodyId) -> Vec3 {
        self.com_w[body.0]
    }
    /// Spatial velocity of a body (world axes, about [`origin`](Self::origin)).
    pub fn velocity(&self, body: BodyId) -> &Motion {
        &self.vel[body.0]
    }
    /// Angular velocity of a body in world axes.
    pub fn angular_velocity_world(&self, body: BodyId) -> Vec3 {
        self.vel[body.0].angular
    }
    /// World velocity of a body's centre of mass.
    pub fn com_velocity(&self, body: BodyId) -> Vec3 {
        self.vel[body.0].point_velocity(&(self.com_w[body.0] - self.origin))
    }
    /// Velocity of a body point given in world coordinates.
    #[inline]
    pub fn point_velocity(&self, body: BodyId, point: &Vec3) -> Vec3 {
        self.vel[body.0].point_velocity(&(point - self.origin))
    }
    /// The world-axes joint Jacobian (6 × nu, angular rows first, about
    /// [`origin`](Self::origin)): column $k$ is the spatial velocity that unit $u_k$ gives
    /// the bodies it moves.
    pub fn joint_jacobian(&self) -> &Matrix6xX<f64> {
        &self.jac
    }
    /// Structural matrix $W_{C,i}$ (3 × nu, world axes): $v_{C_i} = W_{C,i} u$. Valid after
    /// [`update_structural`](crate::structural::update_structural).
    pub fn w_c(&self, body: BodyId) -> &Matrix3xX<f64> {
        &self.w_c[body.0]
    }
    /// Structural matrix $W_{\omega,i}$ (3 × nu, body axes): $\omega_i = W_{\omega,i} u$.
    pub fn w_omega(&self, body: BodyId) -> &Matrix3xX<f64> {
        &self.w_omega[body.0]
    }
    /// Velocity-product acceleration of the centre of mass $a^0_{C_i}$ (world): the CoM
    /// acceleration at $\dot u = 0$.
    pub fn a0_c(&self, body: BodyId) -> Vec3 {
        self.a0_c[body.0]
    }
    /// Velocity-product angular acceleration $\varepsilon^0_i$ (body axes).
    pub fn eps0(&self, body: BodyId) -> Vec3 {
        self.eps0[body.0]
    }
    /// Joint-space mass matrix $M$ (after [`crba`](crate::dynamics::crba)).
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.mass
    }
    /// Bias $h$ with $M\dot u + h = \tau$ (after [`bias`](crate::dynamics::bias)).
    pub fn bias(&self) -> &DVector<f64> {
        &self.h
    }
    /// Generalized gravity (after [`gravity`](crate::dynamics::gravity)).
    pub fn gravity_forces(&self) -> &DVector<f64> {
        &self.gravity_tau
    }
    /// Joint accelerations of the last forward-dynamics call.
    pub fn udot(&self) -> &DVector<f64> {
        &self.udot
    }
    /// Joint forces of the last inverse-dynamics call.
    pub fn tau(&self) -> &DVector<f64> {
        &self.tau
    }

    /// Constraint matrix $A$ ($m \times n_u$) of the last reduced evaluation.
    pub fn constraint_matrix(&self) -> &DMatrix<f64> {
        &self.red.a
    }
    /// Constraint right-hand side $b$.
    pub fn constraint_rhs(&self) -> &DVector<f64> {
        &self.red.b
    }
    /// $\gamma = \dot b - \dot A u$ of the last reduced evaluation.
    pub fn constraint_gamma(&self) -> &DVector<f64> {
        &self.red.gamma
    }
    /// Pseudo-velocity matrix $G$ ($n_u \times n_v$): $u = G v + g$.
    pub fn g(&self) -> &DMatrix<f64> {
        &self.red.gmat
    }
    /// The vector $g$ of $u = G v + g$.
    pub fn g_vec(&self) -> &DVector<f64> {
        &self.red.gvec
    }
    /// $w$ of $\dot u = G \dot v + w$.
    pub fn w(&self) -> &DVector<f64> {
        &self.red.w
    }
    /// Joint velocities $u$ of the last reduced evaluation.
    pub fn u_full(&self) -> &DVector<f64> {
        &self.red.u
    }
    /// Joint accelerations $\dot u$ of the last reduced evaluation.
    pub fn udot_full(&self) -> &DVector<f64> {
        &self.red.udot
    }
    /// Pseudo-accelerations $\dot v$ of the last reduced evaluation.
    pub fn vdot(&self) -> &DVector<f64> {
        &self.red.vdot
    }
    /// Reduced mass matrix $\tilde M = G^T M G$.
    pub fn reduced_mass_matrix(&self) -> &DMatrix<f64> {
        &self.red.mred
    }
    /// Reduced force vector $\tilde F = G^T(\tau - h - M w)$.
    pub fn reduced_force(&self) -> &DVector<f64> {
        &self.red.fred
    }
    /// Joint forces used by the last reduced evaluation (given plus force elements').
    pub fn applied_tau(&self) -> &DVector<f64> {
        &self.red.tau
    }
    /// Indices of the independent velocities (the pseudo-velocities), ascending.
    pub fn independent(&self) -> &[usize] {
        &self.red.indep
    }
    /// Indices of the dependent velocities, ascending.
    pub fn dependent(&self) -> &[usize] {
        &self.red.dep
    }
    /// Constraint residual $\max_r |(A u - b)_r|$ for joint velocities `u` on the stored $A$, $b$.
    pub fn constraint_residual(&self, u: &[f64]) -> f64 {
        let a = &self.red.a;
        (0..a.nrows())
            .map(|r| ((0..a.ncols()).map(|c| a[(r, c)] * u[c]).sum::<f64>() - self.red.b[r]).abs())
            .fold(0.0, f64::max)
    }
    /// How [`reduced_dynamics`](crate::reduced::reduced_dynamics) forms $\tilde M$; by
    /// default [`MassProjection::cheaper_for`](crate::reduced::MassProjection::cheaper_for)
    /// the model.
    pub fn mass_projection(&self) -> crate::reduced::MassProjection {
        self.red.projection
    }
    /// Chooses how [`reduced_dynamics`](crate::reduced::reduced_dynamics) forms $\tilde M$
    /// (the results agree to rounding; the cost differs).
    pub fn set_mass_projection(&mut self, projection: crate::reduced::MassProjection) {
        self.red.projection = projection;
    }
    /// Smallest pivot of the dependent block relative to the largest entry of $A$.
    pub fn partition_quality(&self) -> f64 {
        self.red.quality
    }

    /// Removes every applied external force.
    pub fn clear_external_forces(&mut self) {
        self.ext.iter_mut().for_each(|f| *f = Force::zero());
    }
    /// Applies a force `force` (world axes, N) at the world point `point` of `body`; it acts
    /// in the joint-space dynamics calls (forward and inverse dynamics, the bias) until
    /// [`clear_external_forces`](Self::clear_external_forces). Call after the kinematics of
    /// the configuration it is meant for. The reduced equations
    /// ([`reduced_dynamics`](crate::reduced::reduced_dynamics), and so a simulation) clear
    /// these forces first and apply the model's force elements, which call this method:
    /// there a load belongs in a [`ForceElement`](crate::ForceElement).
    #[inline]
    pub fn apply_force(&mut self, body: BodyId, point: &Vec3, force: &Vec3) {
        let r = point - self.pose[body.0].translation;
        self.ext[body.0] += Force::new(r.cross(force), *force);
    }
    /// Applies a pure torque (world axes, N m) to `body`.
    #[inline]
    pub fn apply_torque(&mut self, body: BodyId, torque: &Vec3) {
        self.ext[body.0].angular += torque;
    }
    /// The external wrench on a body about the reference origin.
    pub(crate) fn ext_about_origin(&self, i: usize) -> Force {
        let f = &self.ext[i];
        let r = self.pose[i].translation - self.origin;
        Force::new(f.angular + r.cross(&f.linear), f.linear)
    }
}
