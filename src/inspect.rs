//! `mta inspect`: the dynamics of a tree at one state, as one JSON object.
//!
//! Keys: `joints` (velocity names in column order), `mass_matrix`, `bias` ($h$ with
//! $M\dot u + h = \tau$), `gravity` ($h$ at zero velocity), `qdd` (forward dynamics for the
//! state's `tau`), `kinetic_energy`, and `bodies`: for every link with mass, `com` (world),
//! `w_c` (3 × n, world axes) and `w_omega` (3 × n, the link's own axes). This is the format of
//! the Pinocchio reference fixtures in `tests/data/trees`.

use std::collections::BTreeMap;

use appell::dynamics::{bias, crba, forward_dynamics, gravity, kinetic_energy};
use appell::kinematics::{frame_pose, update_kinematics};
use appell::structural::{frame_angular_jacobian, point_jacobian};
use appell::{DynamicsError, Model, Workspace};
use nalgebra::{DMatrix, Matrix3xX};
use serde::Serialize;

use crate::state_file::StateVectors;

/// Per-link output.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct LinkReport {
    /// World position of the link's centre of mass.
    pub com: [f64; 3],
    /// CoM velocity Jacobian (3 rows × n), world axes.
    pub w_c: Vec<Vec<f64>>,
    /// Angular velocity Jacobian (3 rows × n), the link's own axes.
    pub w_omega: Vec<Vec<f64>>,
}

/// The whole `inspect` output.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct InspectReport {
    /// Velocity names in column order.
    pub joints: Vec<String>,
    /// Joint-space mass matrix (rows).
    pub mass_matrix: Vec<Vec<f64>>,
    /// Bias $h(q, u)$.
    pub bias: Vec<f64>,
    /// Generalized gravity $h(q, 0)$.
    pub gravity: Vec<f64>,
    /// Forward dynamics $\dot u$ for the state's `tau`.
    pub qdd: Vec<f64>,
    /// Kinetic energy, J.
    pub kinetic_energy: f64,
    /// Links with mass, by name.
    pub bodies: BTreeMap<String, LinkReport>,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn rows3(m: &Matrix3xX<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// Computes the report for `model` at `state`.
pub fn inspect(model: &Model, state: &StateVectors) -> Result<InspectReport, DynamicsError> {
    let mut ws = Workspace::new(model);
    let (q, v, tau) = (&state.q, &state.v, &state.tau);
    let g = gravity(model, &mut ws, q)?.as_slice().to_vec();
    let h = bias(model, &mut ws, q, v)?.as_slice().to_vec();
    let qdd = forward_dynamics(model, &mut ws, q, v, tau)?
        .as_slice()
        .to_vec();
    update_kinematics(model, &mut ws, q, v)?;
    let mass = rows(crba(model, &mut ws));
    let ke = kinetic_energy(model, &ws);
    let mut bodies = BTreeMap::new();
    let mut wc = Matrix3xX::zeros(model.nu());
    let mut wo = Matrix3xX::zeros(model.nu());
    for (k, frame) in model.frames().iter().enumerate() {
        let Some(inertia) = frame.inertia.filter(|i| i.mass > 0.0) else {
            continue;
        };
        let id = model
            .frame_id(&frame.name)
            .expect("frame listed by the model");
        debug_assert_eq!(id.index(), k);
        let pose = frame_pose(model, &ws, id);
        let com = pose.act_point(&inertia.com);
        match frame.body {
            Some(b) => point_jacobian(model, &ws, b, &com, &mut wc),
            None => wc.fill(0.0),
        }
        frame_angular_jacobian(model, &ws, id, &mut wo);
        bodies.insert(
            frame.name.clone(),
            LinkReport {
                com: [com.x, com.y, com.z],
                w_c: rows3(&wc),
                w_omega: rows3(&wo),
            },
        );
    }
    // A state the dynamics overflow at (a velocity of 1e200) gives infinities that JSON would
    // print as null: an error instead, as `mta simulate` reports it.
    finite("gravity", &g)?;
    finite("bias", &h)?;
    finite("qdd", &qdd)?;
    finite("mass_matrix", &mass.concat())?;
    finite("kinetic_energy", &[ke])?;
    Ok(InspectReport {
        joints: model.u_names().to_vec(),
        mass_matrix: mass,
        bias: h,
        gravity: g,
        qdd,
        kinetic_energy: ke,
        bodies,
    })
}

/// The first non-finite entry of the result `what`, as an error.
fn finite(what: &'static str, x: &[f64]) -> Result<(), DynamicsError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(DynamicsError::NonFinite {
            what,
            index,
            value: x[index],
        }),
        None => Ok(()),
    }
}
