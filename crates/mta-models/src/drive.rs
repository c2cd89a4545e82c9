//! The drive: a speed governor that keeps the assembly at its working speed through the
//! wheel torques $M_k$, with the reaction on the half-frames.
//!
//! $$M_{total} = M_{ff} + K_p\\,(v^\* - v_x),\qquad M_k = M_{total}/n_{driven},$$
//! where $v_x$ is the forward speed of the reference body's origin along its own $x$ axis
//! and $M_{ff}$ a feed-forward torque (the static traction need times the wheel radius). Each
//! driven wheel gets $M_k = M_{total}/n + K_{lock}(\bar\omega - \omega_k)$: the driveline
//! coupling moves torque from a wheel that spins faster than the mean (e.g. one in the air) to
//! the others, as a locked 4WD driveline does, without changing the total. The torque acts on
//! each driven spin joint, so the joint-space force pushes the wheel forward and its carrier
//! backward.

use appell::constraint::{UnknownReference, resolve_frame};
use appell::{BodyId, ForceElement, ForceFault, Model, Transform, Workspace};

/// A proportional speed governor with feed-forward.
#[derive(Clone, Debug)]
pub struct SpeedGovernor {
    name: String,
    reference: String,
    reference_id: Option<BodyId>,
    /// The pose of the named frame in the reference body, when `reference` names a frame.
    frame: Option<Transform>,
    joints: Vec<String>,
    columns: Vec<usize>,
    target: f64,
    gain: f64,
    feed_forward: f64,
    max_torque: f64,
    lock: f64,
}

impl SpeedGovernor {
    /// Governs the forward speed of `reference` (a body, or a frame fixed to one) to `target`
    /// (m/s) with gain `gain` (N m per m/s, total) and feed-forward `feed_forward` (N m,
    /// total), sharing the torque equally over
    /// the spin joints `joints`, each limited to `max_torque`, with the driveline coupling
    /// `lock` (N m s/rad) pulling each wheel's spin rate towards the mean of the driven wheels.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: impl Into<String>,
        reference: impl Into<String>,
        joints: Vec<String>,
        target: f64,
        gain: f64,
        feed_forward: f64,
        max_torque: f64,
        lock: f64,
    ) -> Self {
        Self {
            name: name.into(),
            reference: reference.into(),
            reference_id: None,
            frame: None,
            joints,
            columns: Vec::new(),
            target,
            gain,
            feed_forward,
            max_torque,
            lock,
        }
    }
    /// Torque per driven wheel at forward speed `vx`.
    pub fn torque(&self, vx: f64) -> f64 {
        let total = self.feed_forward + self.gain * (self.target - vx);
        (total / self.joints.len().max(1) as f64).clamp(-self.max_torque, self.max_torque)
    }
    /// Forward speed of the reference on the current kinematics: the velocity of its origin
    /// along its x axis (the reference body's, or that of the frame fixed to it that
    /// `reference` names).
    pub fn forward_speed(&self, ws: &Workspace) -> f64 {
        let b = self.reference_id.expect("bound");
        let pose = ws.pose(b);
        let (origin, forward) = crate::frames::origin_and_axis(pose, self.frame.as_ref(), 0);
        ws.point_velocity(b, &origin).dot(&forward)
    }
}

impl ForceElement for SpeedGovernor {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, model: &Model) -> Result<(), UnknownReference> {
        let (body, frame) = resolve_frame(model, &self.reference)?;
        (self.reference_id, self.frame) = (Some(body), frame);
        self.columns = spin_columns(model, &self.joints)?;
        Ok(())
    }
    fn apply(
        &self,
        _m: &Model,
        ws: &mut Workspace,
        _t: f64,
        _q: &[f64],
        u: &[f64],
        tau: &mut [f64],
    ) -> Result<(), ForceFault> {
        let m = self.torque(self.forward_speed(ws));
        if !m.is_finite() {
            return Err(ForceFault::NonFinite { value: m });
        }
        let mean =
            self.columns.iter().map(|&k| u[k]).sum::<f64>() / self.columns.len().max(1) as f64;
        for &k in &self.columns {
            tau[k] += m + self.lock * (mean - u[k]);
        }
        Ok(())
    }
}

/// A rigid (locked) driveline: the driven wheels' spin rates relative to their carriers are
/// equal, $u_k - u_1 = 0$ for $k = 2 \dots n$ ($n - 1$ rows, $b = 0$, $\gamma = 0$).
///
/// The limit $K_{lock} \to \infty$ of the coupling in [`SpeedGovernor`]: a locked 4WD
/// driveline without axle or centre differentials. As a constraint it has no stiffness, where
/// a large coupling gain adds a fast mode $\lambda \approx -K_{lock}/J_k$ that limits an
/// explicit integrator's step.
#[derive(Clone, Debug)]
pub struct DrivelineLock {
    name: String,
    joints: Vec<String>,
    columns: Vec<usize>,
}

impl DrivelineLock {
    /// Locks the one-degree-of-freedom spin joints `joints` (at least two) together.
    pub fn new(name: impl Into<String>, joints: Vec<String>) -> Self {
        Self {
            name: name.into(),
            joints,
            columns: Vec::new(),
        }
    }
}

impl appell::Constraint for DrivelineLock {
    fn name(&self) -> &str {
        &self.name
    }
    fn dim(&self) -> usize {
        self.joints.len().saturating_sub(1)
    }
    fn bind(&mut self, model: &Model) -> Result<(), UnknownReference> {
        self.columns = spin_columns(model, &self.joints)?;
        Ok(())
    }
    fn rows(
        &self,
        _model: &Model,
        _ws: &Workspace,
        _t: f64,
        mut a: nalgebra::DMatrixViewMut<'_, f64>,
        b: &mut [f64],
    ) {
        for (r, &c) in self.columns.iter().skip(1).enumerate() {
            a[(r, self.columns[0])] = -1.0;
            a[(r, c)] = 1.0;
            b[r] = 0.0;
        }
    }
    fn gamma(&self, _model: &Model, _ws: &Workspace, _t: f64, _u: &[f64], gamma: &mut [f64]) {
        gamma.fill(0.0);
    }
    fn constant_rows(&self) -> bool {
        true
    }
}

/// Velocity columns of the one-degree-of-freedom joints `joints`.
fn spin_columns(model: &Model, joints: &[String]) -> Result<Vec<usize>, UnknownReference> {
    joints
        .iter()
        .map(|j| appell::constraint::resolve_one_dof_joint(model, j).map(|jt| jt.u_index))
        .collect()
}
