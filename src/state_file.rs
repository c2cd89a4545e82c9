//! The state file of `mta inspect` and `mta simulate`: coordinates, velocities and joint
//! forces keyed by name, `{"q": {name: value}, "v": {...}, "tau": {...}}`.
//!
//! Names are those of [`Model::q_names`](appell::Model::q_names) and
//! [`Model::u_names`](appell::Model::u_names) (a one-degree-of-freedom joint's own name). A
//! missing name means 0; an unknown name is an error.

use std::collections::BTreeMap;

use appell::Model;
use serde::Deserialize;
use thiserror::Error;

/// The raw contents of a state file.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateFile {
    /// Coordinates by name.
    #[serde(default)]
    pub q: BTreeMap<String, f64>,
    /// Velocities by name.
    #[serde(default)]
    pub v: BTreeMap<String, f64>,
    /// Joint forces by name.
    #[serde(default)]
    pub tau: BTreeMap<String, f64>,
}

/// What is wrong with a state file.
#[derive(Clone, Debug, PartialEq, Error)]
#[non_exhaustive]
pub enum StateFileError {
    /// A name that the model does not have.
    #[error("\"{section}\" names unknown joint '{name}'")]
    UnknownJoint {
        /// `q`, `v` or `tau`.
        section: &'static str,
        /// The name.
        name: String,
    },
    /// A value that is not finite.
    #[error("\"{section}\".\"{name}\" is not finite")]
    NonFinite {
        /// `q`, `v` or `tau`.
        section: &'static str,
        /// The name.
        name: String,
    },
}

/// Dense vectors in the model's order.
#[derive(Clone, Debug, PartialEq)]
pub struct StateVectors {
    /// Coordinates (length nq).
    pub q: Vec<f64>,
    /// Velocities (length nu).
    pub v: Vec<f64>,
    /// Joint forces (length nu).
    pub tau: Vec<f64>,
}

impl StateFile {
    /// Orders the values as the model's vectors.
    pub fn to_vectors(&self, model: &Model) -> Result<StateVectors, StateFileError> {
        Ok(StateVectors {
            q: dense("q", &self.q, model.q_names())?,
            v: dense("v", &self.v, model.u_names())?,
            tau: dense("tau", &self.tau, model.u_names())?,
        })
    }
}

fn dense(
    section: &'static str,
    map: &BTreeMap<String, f64>,
    names: &[String],
) -> Result<Vec<f64>, StateFileError> {
    let mut out = vec![0.0; names.len()];
    for (name, &value) in map {
        let k =
            names
                .iter()
                .position(|n| n == name)
                .ok_or_else(|| StateFileError::UnknownJoint {
                    section,
                    name: name.clone(),
                })?;
        if !value.is_finite() {
            return Err(StateFileError::NonFinite {
                section,
                name: name.clone(),
            });
        }
        out[k] = value;
    }
    Ok(out)
}
