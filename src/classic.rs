//! The classical nonholonomic benchmark systems, built on `appell`: the rolling disc, the
//! Chaplygin sleigh and the articulated cart, in the conventions of the SymPy/Kane reference
//! data in `tests/data/nonholonomic` (see its README).
//!
//! Each system is a tree of (mostly massless) joints carrying its bodies, with the
//! nonholonomic constraints of `appell`. Its *speed measures* are the reference's speeds
//! ($u_1, u_2, \dots$): linear functions of the joint velocities used both to set the
//! initial state (the independent ones given, the dependent ones solved from the
//! constraints) and to report the motion in the reference's columns.

use std::ops::ControlFlow;

use appell::dynamics::{kinetic_energy, potential_energy};
use appell::kinematics::update_positions;
use appell::reduced::{choose_partition, pseudo_from_velocities};
use appell::simulation::{SimOptions, simulate};
use appell::{
    BodyId, DynamicsError, Inertia, JointKind, Model, ModelBuilder, Plane, PointVelocity,
    RollingContact, State, Transform, Vec3, WORLD, Workspace,
};
use nalgebra::{DMatrix, DVector};

/// One speed measure: $s = \text{dir} \cdot (\text{angular or linear velocity of a body point})$
/// or a joint rate.
#[derive(Clone, Debug)]
pub enum Speed {
    /// The rate of a one-degree-of-freedom joint.
    Joint(&'static str),
    /// Velocity of the origin of `body` along the `axis` of `frame_body` (body axes).
    Linear {
        /// The moving body.
        body: &'static str,
        /// The body whose axes give the direction.
        frame_body: &'static str,
        /// The direction in `frame_body`'s axes.
        axis: Vec3,
    },
    /// Angular velocity of `body` along the `axis` of `frame_body`.
    Angular {
        /// The moving body.
        body: &'static str,
        /// The body whose axes give the direction.
        frame_body: &'static str,
        /// The direction in `frame_body`'s axes.
        axis: Vec3,
    },
}

/// A classical system: its model, names and speed measures.
#[derive(Clone, Debug)]
pub struct Classic {
    /// The model (tree plus constraints).
    pub model: Model,
    /// CSV column names of the coordinates (the model's q order).
    pub q_names: Vec<&'static str>,
    /// Reference speed names and their measures.
    pub speeds: Vec<(&'static str, Speed)>,
    /// Indices (into `speeds`) of the speeds the user gives.
    pub independent: Vec<usize>,
}

fn massless_link(
    b: &mut ModelBuilder,
    name: &str,
    parent: &str,
    kind: JointKind,
    placement: Transform,
) {
    b.body(name, Inertia::zero());
    b.joint(name, kind, parent, name, placement);
}

/// Builds a planar carrier `x`, `y` (prismatic) and returns the name of its last link.
fn planar_carrier(b: &mut ModelBuilder) -> &'static str {
    massless_link(
        b,
        "x",
        WORLD,
        JointKind::Prismatic { axis: Vec3::x() },
        Transform::identity(),
    );
    massless_link(
        b,
        "y",
        "x",
        JointKind::Prismatic { axis: Vec3::y() },
        Transform::identity(),
    );
    "y"
}

/// The Chaplygin sleigh: CoM $G = (x, y)$, heading θ, knife edge at $P = G - a B_x$.
pub fn chaplygin_sleigh(m: f64, izz: f64, a: f64) -> Result<Classic, appell::ModelError> {
    let mut b = ModelBuilder::new();
    let carrier = planar_carrier(&mut b);
    b.body("sleigh", Inertia::diagonal(m, Vec3::zeros(), izz, izz, izz));
    b.joint(
        "theta",
        JointKind::Revolute { axis: Vec3::z() },
        carrier,
        "sleigh",
        Transform::identity(),
    );
    b.constraint(PointVelocity::knife_edge(
        "knife",
        "sleigh",
        Vec3::new(-a, 0.0, 0.0),
        Vec3::y(),
    ));
    Ok(Classic {
        model: b.build()?,
        q_names: vec!["x", "y", "theta"],
        speeds: vec![
            (
                "u1",
                Speed::Linear {
                    body: "sleigh",
                    frame_body: "sleigh",
                    axis: Vec3::x(),
                },
            ),
            (
                "u2",
                Speed::Linear {
                    body: "sleigh",
                    frame_body: "sleigh",
                    axis: Vec3::y(),
                },
            ),
            ("u3", Speed::Joint("theta")),
        ],
        independent: vec![0, 2],
    })
}

/// The articulated cart: rear body (CoM $(x, y)$, heading θ), hinge $H = G_r + l_r B_x$,
/// front body (angle β, CoM $H + l_f F_x$), a knife edge at each CoM.
pub fn articulated_cart(
    m_r: f64,
    i_r: f64,
    m_f: f64,
    i_f: f64,
    l_r: f64,
    l_f: f64,
) -> Result<Classic, appell::ModelError> {
    let mut b = ModelBuilder::new();
    let carrier = planar_carrier(&mut b);
    b.body("rear", Inertia::diagonal(m_r, Vec3::zeros(), i_r, i_r, i_r));
    b.joint(
        "theta",
        JointKind::Revolute { axis: Vec3::z() },
        carrier,
        "rear",
        Transform::identity(),
    );
    b.body(
        "front",
        Inertia::diagonal(m_f, Vec3::new(l_f, 0.0, 0.0), i_f, i_f, i_f),
    );
    b.joint(
        "beta",
        JointKind::Revolute { axis: Vec3::z() },
        "rear",
        "front",
        Transform::from_translation(Vec3::new(l_r, 0.0, 0.0)),
    );
    b.constraint(PointVelocity::knife_edge(
        "rear_axle",
        "rear",
        Vec3::zeros(),
        Vec3::y(),
    ));
    b.constraint(PointVelocity::knife_edge(
        "front_axle",
        "front",
        Vec3::new(l_f, 0.0, 0.0),
        Vec3::y(),
    ));
    Ok(Classic {
        model: b.build()?,
        q_names: vec!["x", "y", "theta", "beta"],
        speeds: vec![
            (
                "u1",
                Speed::Linear {
                    body: "rear",
                    frame_body: "rear",
                    axis: Vec3::x(),
                },
            ),
            (
                "u2",
                Speed::Linear {
                    body: "rear",
                    frame_body: "rear",
                    axis: Vec3::y(),
                },
            ),
            ("u3", Speed::Joint("theta")),
            ("u4", Speed::Joint("beta")),
        ],
        independent: vec![0, 3],
    })
}

/// The rolling disc: contact point $(x, y)$, yaw ψ, lean θ, spin φ,
/// $R = R_z(\psi) R_x(\theta) R_y(\varphi)$, centre $D = P + r L_z$, rolling without slip on
/// $z = 0$.
pub fn rolling_disc(m: f64, r: f64) -> Result<Classic, appell::ModelError> {
    let mut b = ModelBuilder::new();
    let carrier = planar_carrier(&mut b);
    massless_link(
        &mut b,
        "psi",
        carrier,
        JointKind::Revolute { axis: Vec3::z() },
        Transform::identity(),
    );
    massless_link(
        &mut b,
        "theta",
        "psi",
        JointKind::Revolute { axis: Vec3::x() },
        Transform::identity(),
    );
    let (a, c) = (m * r * r / 4.0, m * r * r / 2.0);
    b.body("disc", Inertia::diagonal(m, Vec3::zeros(), a, c, a));
    b.joint(
        "phi",
        JointKind::Revolute { axis: Vec3::y() },
        "theta",
        "disc",
        Transform::from_translation(Vec3::new(0.0, 0.0, r)),
    );
    b.constraint(RollingContact::new(
        "rolling",
        "disc",
        Vec3::zeros(),
        Vec3::y(),
        r,
        Plane::horizontal(0.0),
    ));
    Ok(Classic {
        model: b.build()?,
        q_names: vec!["x", "y", "psi", "theta", "phi"],
        speeds: vec![
            (
                "u1",
                Speed::Angular {
                    body: "disc",
                    frame_body: "theta",
                    axis: Vec3::x(),
                },
            ),
            (
                "u2",
                Speed::Angular {
                    body: "disc",
                    frame_body: "theta",
                    axis: Vec3::y(),
                },
            ),
            (
                "u3",
                Speed::Angular {
                    body: "disc",
                    frame_body: "theta",
                    axis: Vec3::z(),
                },
            ),
        ],
        independent: vec![0, 1, 2],
    })
}

/// Errors of setting up or running a classical system.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ClassicError {
    /// Wrong number of values for a flag.
    #[error("--{flag} takes {expected} comma-separated values, got {got}")]
    Count {
        /// The flag.
        flag: &'static str,
        /// Expected count.
        expected: usize,
        /// Given count.
        got: usize,
    },
    /// The speeds given do not determine the motion at this configuration.
    #[error("the given speeds do not determine the velocities at this configuration")]
    Undetermined,
    /// The dynamics failed.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The integration failed.
    #[error(transparent)]
    Integrate(#[from] appell::integrate::IntegrateError<DynamicsError>),
}

impl Classic {
    fn body(&self, name: &str) -> BodyId {
        self.model
            .body_id(name)
            .expect("classic systems name their bodies")
    }

    /// Row of speed measure `s` over the joint velocities, at the positions in `ws`.
    fn row(&self, ws: &Workspace, s: &Speed, out: &mut [f64]) {
        out.iter_mut().for_each(|x| *x = 0.0);
        let jac = ws.joint_jacobian();
        let axis_world =
            |frame_body: &str, axis: &Vec3| ws.pose(self.body(frame_body)).rotation * axis;
        match s {
            Speed::Joint(j) => out[self.model.joint(j).expect("named joint").u_index] = 1.0,
            Speed::Linear {
                body,
                frame_body,
                axis,
            } => {
                let b = self.body(body);
                let d = axis_world(frame_body, axis);
                let r = ws.pose(b).translation - ws.origin();
                for (k, o) in out.iter_mut().enumerate() {
                    if self.model.is_ancestor(self.model.velocity_owner(k), b) {
                        let c = jac.column(k);
                        let w = Vec3::new(c[0], c[1], c[2]);
                        *o = d.dot(&(Vec3::new(c[3], c[4], c[5]) + w.cross(&r)));
                    }
                }
            }
            Speed::Angular {
                body,
                frame_body,
                axis,
            } => {
                let b = self.body(body);
                let d = axis_world(frame_body, axis);
                for (k, o) in out.iter_mut().enumerate() {
                    if self.model.is_ancestor(self.model.velocity_owner(k), b) {
                        let c = jac.column(k);
                        *o = d.dot(&Vec3::new(c[0], c[1], c[2]));
                    }
                }
            }
        }
    }

    /// Joint velocities $u$ from the independent reference speeds at coordinates `q`:
    /// solves $[A; S_i]\\,u = [b; s_i]$.
    pub fn joint_velocities(
        &self,
        q: &[f64],
        independent: &[f64],
    ) -> Result<Vec<f64>, ClassicError> {
        let nu = self.model.nu();
        if independent.len() != self.independent.len() {
            return Err(ClassicError::Count {
                flag: "u",
                expected: self.independent.len(),
                got: independent.len(),
            });
        }
        let mut ws = Workspace::new(&self.model);
        choose_partition(&self.model, &mut ws, 0.0, q)?;
        let a = ws.constraint_matrix().clone();
        let b = ws.constraint_rhs().clone();
        let m = a.nrows();
        let mut sys = DMatrix::zeros(nu, nu);
        let mut rhs = DVector::zeros(nu);
        sys.rows_mut(0, m).copy_from(&a);
        rhs.rows_mut(0, m).copy_from(&b);
        let mut row = vec![0.0; nu];
        for (i, (&k, &value)) in self.independent.iter().zip(independent).enumerate() {
            self.row(&ws, &self.speeds[k].1, &mut row);
            sys.row_mut(m + i).copy_from_slice(&row);
            rhs[m + i] = value;
        }
        let u = sys.lu().solve(&rhs).ok_or(ClassicError::Undetermined)?;
        Ok(u.as_slice().to_vec())
    }

    /// All reference speeds of joint velocities `u` at the positions in `ws`.
    pub fn reference_speeds(&self, ws: &Workspace, u: &[f64]) -> Vec<f64> {
        let mut row = vec![0.0; u.len()];
        self.speeds
            .iter()
            .map(|(_, s)| {
                self.row(ws, s, &mut row);
                row.iter().zip(u).map(|(a, b)| a * b).sum()
            })
            .collect()
    }

    /// The CSV header: `t`, coordinates, reference speeds, `energy`.
    pub fn header(&self) -> String {
        let mut cols = vec!["t"];
        cols.extend(&self.q_names);
        cols.extend(self.speeds.iter().map(|(n, _)| *n));
        cols.push("energy");
        cols.join(",")
    }

    /// Simulates from `q0` with the independent reference speeds `u0` to `t_end`, sampling
    /// at `rate`; calls `row(t, values)` with the CSV row values (after `t`) at every sample,
    /// and returns the largest constraint residual $|A u - b|$ seen.
    pub fn run(
        &self,
        q0: &[f64],
        u0: &[f64],
        t_end: f64,
        options: &SimOptions,
        mut row: impl FnMut(f64, &[f64]),
    ) -> Result<f64, ClassicError> {
        if q0.len() != self.model.nq() {
            return Err(ClassicError::Count {
                flag: "q",
                expected: self.model.nq(),
                got: q0.len(),
            });
        }
        let u = self.joint_velocities(q0, u0)?;
        let mut ws = Workspace::new(&self.model);
        choose_partition(&self.model, &mut ws, 0.0, q0)?;
        let mut v = vec![0.0; self.model.nv()];
        pseudo_from_velocities(&ws, &u, &mut v);
        let state = State {
            t: 0.0,
            q: q0.to_vec(),
            v,
        };
        let mut residual = 0.0f64;
        let mut values = Vec::new();
        let mut observer =
            |model: &Model, ws: &Workspace, t: f64, q: &[f64], u: &[f64], _v: &[f64]| {
                residual = residual.max(ws.constraint_residual(u));
                values.clear();
                values.extend_from_slice(q);
                values.extend(self.reference_speeds(ws, u));
                values.push(kinetic_energy(model, ws) + potential_energy(model, ws));
                row(t, &values);
                ControlFlow::Continue(())
            };
        simulate(&self.model, &state, t_end, options, &mut observer)?;
        Ok(residual)
    }
}

/// Parses a comma-separated list of numbers.
pub fn parse_list(flag: &'static str, text: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .map_err(|_| format!("--{flag}: '{s}' is not a number"))
        })
        .collect()
}

/// Positions-only helper for tests: world position of a body origin at `q`.
pub fn body_origin(model: &Model, q: &[f64], body: &str) -> Result<Vec3, DynamicsError> {
    let mut ws = Workspace::new(model);
    update_positions(model, &mut ws, q)?;
    Ok(ws.pose(model.body_id(body).expect("body")).translation)
}
