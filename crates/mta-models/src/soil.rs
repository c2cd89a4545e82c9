//! The soil's reaction on the sower's working bodies (openers).
//!
//! Each opener group is a point $O$ of the sower frame that works at depth
//! $d = \bar h(O_x, O_y) - O_z$ below the surface, $\bar h$ the surface height averaged over
//! the opener's footprint along its travel (the continuous mean,
//! [`HeightField::segment_mean`]) (the disc and press wheel ride over clods shorter
//! than that). The soil pushes it up with a spring on the depth and a damper on the
//! opener's vertical velocity through the soil (which is at rest), and drags it back with a draft proportional to the depth:
//! $$P_z = \max\big(0,\ k_s d - c_s \dot O_z\big),\qquad P_x = -P_{x0}\\,\frac{\max(d, 0)}{d_0}\tanh(v_x/v_s),$$
//! both zero when the opener is out of the soil ($d \le 0$). The strong damping $c_s$ of the
//! soil is why the sower vibrates less than the tractor (the paper's Discussion). The paper
//! applies the resultant $(P_x, P_y, P_z)$ at $(hP_x, hP_y, hP_z)$ from the sower's centre of
//! mass; here it is split over opener groups across the width so that the soil also resists
//! roll.

use std::sync::Arc;

use appell::constraint::{UnknownReference, resolve_frame};
use appell::{BodyId, ForceElement, ForceFault, Model, Transform, Vec3, Workspace};

use crate::math::tanh;
use crate::terrain::HeightField;

/// Parameters of the soil reaction on the openers.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoilParams {
    /// Nominal working depth $d_0$, m.
    pub depth: f64,
    /// Vertical soil stiffness on all openers together $k_s$, N/m.
    pub stiffness: f64,
    /// Vertical soil damping on all openers together $c_s$, N s/m.
    pub damping: f64,
    /// Draft at the nominal depth, all openers together $P_{x0}$, N.
    pub draft: f64,
    /// Speed scale of the draft's onset $v_s$, m/s.
    pub draft_speed: f64,
    /// Length over which an opener's depth control averages the surface, m (0: the surface
    /// right at the opener).
    pub footprint: f64,
}

/// The soil force element on a set of opener points of one body.
#[derive(Clone, Debug)]
pub struct OpenerSoil {
    name: String,
    body: String,
    body_id: Option<BodyId>,
    /// The opener points as given, in the axes of the named body or frame.
    given: Vec<Vec3>,
    /// The same in the body's axes, and the named frame's pose in the body when `body` names
    /// a frame fixed to it (its x axis is the heading; [`bind`](ForceElement::bind) sets them).
    points: Vec<Vec3>,
    frame: Option<Transform>,
    params: SoilParams,
    terrain: Arc<dyn HeightField>,
    /// Per opener: the stiffness and damping shares $k_s/N$, $c_s/N$, the draft per metre of
    /// depth $P_{x0}/(N d_0)$, and $1/v_s$ (formed once: no division per opener).
    coefficients: Coefficients,
}

/// [`SoilParams`] shared among the opener points, with the reciprocals the forces need.
#[derive(Clone, Copy, Debug)]
struct Coefficients {
    stiffness: f64,
    damping: f64,
    draft_per_depth: f64,
    inv_draft_speed: f64,
}

impl Coefficients {
    fn new(p: &SoilParams, points: usize) -> Self {
        let share = 1.0 / points as f64;
        Self {
            stiffness: share * p.stiffness,
            damping: share * p.damping,
            draft_per_depth: share * p.draft / p.depth,
            inv_draft_speed: 1.0 / p.draft_speed,
        }
    }
}

/// Depth and forces at one opener point.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct OpenerState {
    /// Working depth, m (negative when out of the soil).
    pub depth: f64,
    /// Vertical reaction, N.
    pub fz: f64,
    /// Draft (negative: backwards), N.
    pub fx: f64,
}

impl OpenerSoil {
    /// Soil on the opener points `points` of `body`, the parameters shared equally among the
    /// points. `body` names the body (points in its axes, its x axis the forward direction) or
    /// a frame fixed to it ([`Model::body_of_frame`]: points in the frame's axes, its x axis
    /// forward).
    pub fn new(
        name: impl Into<String>,
        body: impl Into<String>,
        points: Vec<Vec3>,
        params: SoilParams,
        terrain: Arc<dyn HeightField>,
    ) -> Self {
        Self {
            name: name.into(),
            body: body.into(),
            body_id: None,
            coefficients: Coefficients::new(&params, points.len()),
            given: points.clone(),
            points,
            frame: None,
            params,
            terrain,
        }
    }
    /// The state of opener `k` on the current kinematics, with its world position and the
    /// horizontal forward unit vector of the body.
    pub fn opener(&self, ws: &Workspace, k: usize) -> (OpenerState, Vec3, Vec3) {
        let fwd = self.heading(ws);
        let (s, o) = self.opener_at(ws, &fwd, k);
        (s, o, fwd)
    }

    /// The body's horizontal forward unit vector, shared by its openers.
    fn heading(&self, ws: &Workspace) -> Vec3 {
        let pose = ws.pose(self.body_id.expect("bound"));
        let (_, fwd) = crate::frames::origin_and_axis(pose, self.frame.as_ref(), 0);
        // Two quotients by the length (side by side) rather than a reciprocal and products.
        let len = (fwd.x * fwd.x + fwd.y * fwd.y).sqrt();
        Vec3::new(fwd.x / len, fwd.y / len, 0.0)
    }

    /// The state and world position of opener `k`, the body's heading `fwd_h` (inlined into
    /// [`apply`](ForceElement::apply)'s loop).
    #[inline(always)]
    fn opener_at(&self, ws: &Workspace, fwd_h: &Vec3, k: usize) -> (OpenerState, Vec3) {
        let b = self.body_id.expect("bound");
        let o = ws.pose(b).act_point(&self.points[k]);
        // Surface averaged continuously over the opener's footprint along its travel.
        let (h, _) =
            self.terrain
                .segment_mean(o.x, o.y, (fwd_h.x, fwd_h.y), 0.5 * self.params.footprint);
        let depth = h - o.z;
        if depth <= 0.0 {
            let out = OpenerState {
                depth,
                fz: 0.0,
                fx: 0.0,
            };
            return (out, o);
        }
        let v = ws.point_velocity(b, &o);
        let c = &self.coefficients;
        // The damper resists the opener's own motion through the soil, which is at rest: its
        // vertical velocity, not the depth rate (that would add c_s v_x dh/dx, the surface
        // passing under the opener, and push the ground's short waves into the frame).
        let fz = (c.stiffness * depth - c.damping * v.z).max(0.0);
        let vx = v.dot(fwd_h);
        let fx = -c.draft_per_depth * depth * tanh(vx * c.inv_draft_speed);
        (OpenerState { depth, fz, fx }, o)
    }
    /// Number of opener points.
    pub fn len(&self) -> usize {
        self.points.len()
    }
    /// Whether there are no opener points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

impl ForceElement for OpenerSoil {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, model: &Model) -> Result<(), UnknownReference> {
        let (body, frame) = resolve_frame(model, &self.body)?;
        self.body_id = Some(body);
        // From what was given, so that binding again (a rebuilt model) does not move it twice.
        self.points.clone_from(&self.given);
        if let Some(x) = &frame {
            for p in &mut self.points {
                *p = x.act_point(p);
            }
        }
        self.frame = frame;
        Ok(())
    }
    fn apply(
        &self,
        _m: &Model,
        ws: &mut Workspace,
        _t: f64,
        _q: &[f64],
        _u: &[f64],
        _tau: &mut [f64],
    ) -> Result<(), ForceFault> {
        let b = self.body_id.expect("bound");
        let fwd = self.heading(ws);
        // The openers' forces summed into one wrench about the body origin: two updates of the
        // body's external force instead of one per opener.
        let origin = ws.pose(b).translation;
        let (mut force, mut moment, mut working) = (Vec3::zeros(), Vec3::zeros(), false);
        for k in 0..self.points.len() {
            let (s, o) = self.opener_at(ws, &fwd, k);
            if s.depth > 0.0 {
                let f = Vec3::z() * s.fz + fwd * s.fx;
                if !f.iter().all(|x| x.is_finite()) {
                    return Err(ForceFault::NonFinite { value: f.norm() });
                }
                force += f;
                moment += (o - origin).cross(&f);
                working = true;
            }
        }
        if working {
            ws.apply_force(b, &origin, &force);
            ws.apply_torque(b, &moment);
        }
        Ok(())
    }
}
