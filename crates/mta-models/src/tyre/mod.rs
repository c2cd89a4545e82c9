//! The wheel and its tyre (the paper's Fig. 3, eqs. (1)-(6)) as an `appell` force element.
//!
//! A wheel is a body on a spin joint (revolute about its lateral axis $a$) of a carrier (a
//! half-frame or the sower frame). Each evaluation the tyre finds, under the wheel centre
//! $C$, the ground height $h$ and normal $n$ of the terrain, averaged over the contact patch
//! (a moving-average stand-in for the tyre's enveloping of short obstacles; Schmeitz's
//! tandem-cam model is the refined form); with $d = C_z - h$ the height of the centre above
//! that ground (vertical, as the paper's wheel sees $h(t)$ under it; the force acts along $n$):
//!
//! * radial deflection $\Delta r = r_k - d$ and dynamic radius $r_d = r_k - \max(\Delta r, 0)$ (5);
//! * normal force $F_z = \max(0,\ C_w \Delta r + k_w \dot{\Delta r})$ for $\Delta r > 0$, else 0:
//!   the tyre never pulls the wheel down and lifts off;
//! * longitudinal slip (skid) $\kappa = (\omega r_d - v_x)/\max(|\omega r_d|, |v_x|, v_\epsilon)$,
//!   equal to $\delta = 1 - v_x/(\omega r_d)$ when driving, so that steady rolling gives
//!   $\omega = v_x / (r_d (1 - \delta))$;
//! * traction $P_k(\kappa)$ from the inverted skid polynomial (6) or the Magic Formula;
//! * rolling resistance $P_f$ (2)-(4), zero when $F_z \le 0$;
//! * side force: none when the axle carries a no-side-slip constraint, else the Magic Formula
//!   on the slip angle $\alpha = \arctan(v_y/|v_x|)$;
//! * friction circle: $(P_k, F_y)$ scaled down to $\mu F_z$ when it exceeds it.
//!
//! The ground force $F_z n + P_k e_x + F_y e_y$ acts at the contact point $C - d\\,n$ and the
//! rolling resistance as the moment $-P_f r_d$ about the spin axis (the forward shift of the
//! contact pressure), so the spin equation is $J_k \dot\omega = M_k - r_d (P_k + P_f)$,
//! eq. (5), with the drive torque $M_k$ applied on the spin joint by the
//! [`drive`](crate::drive) governor.

pub mod magic;
pub mod rolling;
pub mod skid;

use std::sync::Arc;

use appell::constraint::{UnknownReference, resolve_frame};
use appell::{BodyId, ForceElement, ForceFault, Model, Transform, Vec3, Workspace};

pub use magic::MagicFormula;
pub use rolling::RollingResistance;
pub use skid::{SkidError, SkidInverse, SkidPolynomial};

use crate::terrain::HeightField;

/// How the tyre makes its longitudinal force.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Traction {
    /// The inverted skid polynomial of eq. (6).
    Skid(SkidPolynomial),
    /// Pacejka's Magic Formula on the slip ratio.
    MagicFormula(MagicFormula),
}

/// Parameters of one tyre.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TyreParams {
    /// Free (unloaded) radius $r_k$, m.
    pub free_radius: f64,
    /// Radial stiffness $C_w$, N/m.
    pub stiffness: f64,
    /// Radial damping $k_w$, N s/m.
    pub damping: f64,
    /// Rolling resistance.
    pub rolling: RollingResistance,
    /// Longitudinal force model.
    pub traction: Traction,
    /// Lateral Magic Formula (used when the axle has no side-slip constraint).
    pub lateral: MagicFormula,
    /// Adhesion limit $\mu$ of the friction circle.
    pub adhesion: f64,
    /// Speed below which the slip ratio is regularised, m/s.
    pub slip_speed: f64,
    /// Length of the contact patch over which the tyre envelops the surface, m (0: point
    /// contact; at most the diameter $2 r_k$).
    pub patch_length: f64,
}

impl TyreParams {
    /// Checks every value; names the first bad one.
    pub fn validate(&self) -> Result<(), &'static str> {
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if !pos(self.free_radius) {
            return Err("free_radius");
        }
        if !pos(self.stiffness) {
            return Err("stiffness");
        }
        if !(self.damping.is_finite() && self.damping >= 0.0) {
            return Err("damping");
        }
        if !self.rolling.is_valid() {
            return Err("rolling");
        }
        match &self.traction {
            Traction::Skid(s) => s.check().map_err(|_| "traction")?,
            Traction::MagicFormula(m) => {
                if ![m.b, m.c, m.mu, m.e].iter().all(|x| x.is_finite()) {
                    return Err("traction");
                }
            }
        }
        if !pos(self.adhesion) {
            return Err("adhesion");
        }
        if !pos(self.slip_speed) {
            return Err("slip_speed");
        }
        // A contact patch longer than the tyre's diameter is not one.
        if !(self.patch_length >= 0.0 && self.patch_length <= 2.0 * self.free_radius) {
            return Err("patch_length");
        }
        Ok(())
    }
}

/// What a tyre sees and produces at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct TyreState {
    /// Spin rate of the wheel relative to its carrier (joint rate), rad/s.
    pub omega: f64,
    /// Dynamic radius $r_d$, m.
    pub rd: f64,
    /// Normal force $F_z$, N.
    pub fz: f64,
    /// Net longitudinal force of the wheel on its axle in steady rolling: traction $P_k$
    /// less the rolling resistance $P_f$, N.
    pub fx: f64,
    /// Lateral force on the wheel, N.
    pub fy: f64,
    /// Longitudinal slip ratio κ.
    pub slip: f64,
    /// Rolling resistance (signed, along the travel), N.
    pub rolling: f64,
    /// Contact point (world).
    pub contact: Vec3,
    /// Ground normal, forward and lateral unit vectors (world).
    pub axes: [Vec3; 3],
    /// Forward speed of the wheel centre, m/s.
    pub vx: f64,
}

/// A tyre force element on one wheel body.
#[derive(Clone, Debug)]
pub struct Tyre {
    name: String,
    wheel: String,
    spin_joint: String,
    wheel_id: Option<BodyId>,
    /// The pose of the named frame in the wheel body, when `wheel` names a frame fixed to the
    /// body rather than the body itself.
    frame: Option<Transform>,
    spin_u: Option<usize>,
    params: TyreParams,
    side_force: bool,
    /// The wheel's spin is held to rolling without slip by a constraint: no slip-based force.
    rolling: bool,
    terrain: Arc<dyn HeightField>,
    /// The skid polynomial's inverse, prepared once (`Traction::Skid` only).
    skid: Option<SkidInverse>,
}

impl Tyre {
    /// A tyre on `wheel` (spin joint `spin_joint`) rolling on `terrain`. `wheel` names the
    /// wheel body, whose frame origin is then the wheel centre and whose y axis the spin axis,
    /// or a frame fixed to it ([`Model::body_of_frame`]: a link merged into the wheel body by
    /// a fixed joint, or a user frame) with that origin and y axis — for a wheel described
    /// otherwise, as a URDF wheel link spinning about its z axis. With `side_force` false the
    /// lateral force is left to a no-side-slip constraint.
    pub fn new(
        name: impl Into<String>,
        wheel: impl Into<String>,
        spin_joint: impl Into<String>,
        params: TyreParams,
        side_force: bool,
        terrain: Arc<dyn HeightField>,
    ) -> Self {
        Self {
            name: name.into(),
            wheel: wheel.into(),
            spin_joint: spin_joint.into(),
            wheel_id: None,
            frame: None,
            spin_u: None,
            params,
            side_force,
            rolling: false,
            terrain,
            skid: match params.traction {
                Traction::Skid(s) => Some(SkidInverse::new(s)),
                Traction::MagicFormula(_) => None,
            },
        }
    }
    /// For a wheel whose spin a rolling constraint ties to its forward speed: the longitudinal
    /// ground force is then the constraint's reaction, so the tyre adds no slip-based force
    /// (only the rolling resistance, as a moment on the spin that reaches the frame through the
    /// constraint) and reports slip 0.
    pub fn rolling_without_slip(mut self) -> Self {
        self.rolling = true;
        self
    }
    /// The parameters.
    pub fn params(&self) -> &TyreParams {
        &self.params
    }
    /// The wheel's name.
    pub fn wheel_name(&self) -> &str {
        &self.wheel
    }

    /// Contact geometry and forces on the current kinematics (positions and velocities).
    ///
    /// # Panics
    /// If the tyre is not bound to a model: a tyre made with [`Tyre::new`] is bound only in
    /// the copy that [`ModelBuilder::build`](appell::ModelBuilder::build) keeps, so read the
    /// states through the tyres the model holds (`Assembly::tyres`), not through the value
    /// passed to the builder. Also if `ws` is not a workspace of that model or `u` is shorter
    /// than its joint velocities.
    pub fn state(&self, ws: &Workspace, u: &[f64]) -> TyreState {
        self.evaluate(ws, u).0
    }

    /// [`state`](Self::state), the spin axis (world) and the traction $P_k$, inlined into
    /// [`apply`](ForceElement::apply) so that the state stays in registers there and the pose
    /// is read once.
    #[inline(always)]
    fn evaluate(&self, ws: &Workspace, u: &[f64]) -> (TyreState, Vec3, f64) {
        let body = self.wheel_id.expect(
            "Tyre used before it was bound to a model (ModelBuilder::build binds its copy)",
        );
        let p = &self.params;
        let pose = ws.pose(body);
        let (c, axis) = crate::frames::origin_and_axis(pose, self.frame.as_ref(), 1);
        let (h, gx, gy) = self.enveloped_ground(c.x, c.y, &axis);
        // The normal N = (-g_x, -g_y, 1) and the forward M = a × N unnormalised: with
        // |a × n| = |M|/|N|, e_x = M/|M| does not wait for n, and the two square roots and
        // reciprocals run side by side rather than one after the other.
        let big_n = Vec3::new(-gx, -gy, 1.0);
        let big_m = axis.cross(&big_n);
        let norm_m = big_m.norm();
        let (inv_n, inv_m) = (1.0 / big_n.norm(), 1.0 / norm_m);
        let n = big_n * inv_n;
        let ex = big_m * inv_m;
        let ey = n.cross(&ex);
        // Vertical distance to the patch-mean ground, as the paper's wheel sees h(t) under it
        // (eqs. (1), (20)). The distance to the tangent plane, (C_z - h) n_z, would add
        // -r g^2/2: on steep short waves (seedbed slopes up to 0.57) a second harmonic and
        // sidebands that no field component has (docs/reproduction.md, "Sensitivity").
        let d = c.z - h;
        let contact = c - n * d;
        let vc = ws.point_velocity(body, &c);
        let omega_rel = u[self.spin_u.expect("bound")];
        let w = ws.angular_velocity_world(body).dot(&axis);
        let deflection = p.free_radius - d;
        let ddot = vc.z - gx * vc.x - gy * vc.y;
        // v·M formed while |M| is still being taken.
        let vx_m = vc.dot(&big_m);
        let vx = vx_m * inv_m;
        let rd = p.free_radius - deflection.max(0.0);
        let vr = w * rd;
        // (v_r - v_x)/max(|v_r|, |v_x|, v_ε) with numerator and denominator scaled by |M|:
        // the slip does not wait for the reciprocal 1/|M|, only for |M|.
        let slip = if self.rolling {
            0.0
        } else {
            let vr_m = vr * norm_m;
            (vr_m - vx_m) / vr_m.abs().max(vx_m.abs()).max(p.slip_speed * norm_m)
        };
        let mut state = TyreState {
            omega: omega_rel,
            rd,
            slip,
            contact,
            axes: [n, ex, ey],
            vx,
            ..Default::default()
        };
        let fz = (p.stiffness * deflection - p.damping * ddot).max(0.0);
        // Lifted off, or the damper outweighs the spring: no ground force.
        if deflection <= 0.0 || fz <= 0.0 {
            return (state, axis, 0.0);
        }
        let mut pk = match (&p.traction, &self.skid) {
            _ if self.rolling => 0.0,
            (_, Some(inverse)) => inverse.force(slip, fz),
            (Traction::Skid(s), None) => s.force(slip, fz),
            (Traction::MagicFormula(m), _) => m.force(slip, fz),
        };
        let mut fy = if self.side_force {
            let vy = vc.dot(&ey);
            -p.lateral.force(vy.atan2(vx.abs().max(p.slip_speed)), fz)
        } else {
            0.0
        };
        let limit = p.adhesion * fz;
        let total = if fy == 0.0 {
            pk.abs()
        } else {
            (pk * pk + fy * fy).sqrt()
        };
        if total > limit {
            pk *= limit / total;
            fy *= limit / total;
        }
        let pf = p.rolling.force(fz, vx, p.slip_speed);
        state.fz = fz;
        state.fx = pk + pf;
        state.fy = fy;
        state.rolling = pf;
        (state, axis, pk)
    }
}

impl Tyre {
    /// Ground height and slopes under the centre, averaged continuously over the contact
    /// patch along the heading ([`HeightField::segment_mean`] over `patch_length`): the tyre
    /// envelops obstacles shorter than its patch, a harmonic of wavenumber $k$ passing with
    /// $\operatorname{sinc}(k\\,l_p/2)$.
    fn enveloped_ground(&self, x: f64, y: f64, axis: &Vec3) -> (f64, f64, f64) {
        // Heading (axis × z, horizontal), unit; two quotients by the length rather than a
        // reciprocal and two products: one operation less before the ground can be sampled.
        let len = (axis.x * axis.x + axis.y * axis.y).sqrt();
        let (h, (gx, gy)) = self.terrain.segment_mean(
            x,
            y,
            (axis.y / len, -axis.x / len),
            0.5 * self.params.patch_length,
        );
        (h, gx, gy)
    }
}

impl ForceElement for Tyre {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, model: &Model) -> Result<(), UnknownReference> {
        let (body, frame) = resolve_frame(model, &self.wheel)?;
        (self.wheel_id, self.frame) = (Some(body), frame);
        let j = appell::constraint::resolve_one_dof_joint(model, &self.spin_joint)?;
        self.spin_u = Some(j.u_index);
        Ok(())
    }
    fn apply(
        &self,
        _m: &Model,
        ws: &mut Workspace,
        _t: f64,
        _q: &[f64],
        u: &[f64],
        _tau: &mut [f64],
    ) -> Result<(), ForceFault> {
        let (s, axis, pk) = self.evaluate(ws, u);
        if s.fz == 0.0 {
            return Ok(());
        }
        let [n, ex, ey] = s.axes;
        let body = self.wheel_id.expect("bound");
        // Traction and side force at the contact; rolling resistance as the moment of the
        // forward-shifted pressure, opposing the spin (eq. (5): J w' = M - r_d (P_k + P_f)).
        let f = n * s.fz + ex * pk + ey * s.fy;
        let torque = axis * (s.rolling * s.rd);
        // Branch-free finiteness probe: 0 x is 0 for finite x, NaN otherwise.
        let probe = (f * 0.0 + torque * 0.0).sum();
        if probe.is_nan() {
            return Err(ForceFault::NonFinite { value: f.norm() });
        }
        ws.apply_force(body, &s.contact, &f);
        ws.apply_torque(body, &torque);
        Ok(())
    }
}
