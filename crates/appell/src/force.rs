//! Force elements: applied loads that depend on the state (springs, dampers, tyres, soil,
//! drives). The model crate adds its own through the [`ForceElement`] trait.

use std::fmt::Debug;

use crate::constraint::UnknownReference;
use crate::model::Model;
use crate::workspace::Workspace;

/// Why a force element failed.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ForceFault {
    /// It produced a NaN or infinite value.
    #[error("non-finite force {value}")]
    NonFinite {
        /// The value.
        value: f64,
    },
    /// It was evaluated outside its domain (e.g. a table lookup out of range).
    #[error("outside its domain: {what}")]
    Domain {
        /// What was out of range.
        what: &'static str,
    },
}

/// Clones a boxed force element (implemented for every `ForceElement + Clone`).
pub trait ForceElementClone {
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn ForceElement>;
}

impl<T: ForceElement + Clone + 'static> ForceElementClone for T {
    fn clone_box(&self) -> Box<dyn ForceElement> {
        Box::new(self.clone())
    }
}

impl Clone for Box<dyn ForceElement> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// An applied load on the current kinematics. [`apply`](Self::apply) adds spatial forces
/// through [`Workspace::apply_force`] / [`Workspace::apply_torque`] (their generalized forces
/// are $W_P^T P$) and joint-space forces directly into `tau`. It must not allocate.
pub trait ForceElement: ForceElementClone + Debug + Send + Sync {
    /// Unique name, used in error messages.
    fn name(&self) -> &str;
    /// Resolves body and joint names once the tree is built.
    fn bind(&mut self, model: &Model) -> Result<(), UnknownReference>;
    /// Adds the element's loads at time `t`, coordinates `q` and joint velocities `u`.
    fn apply(
        &self,
        model: &Model,
        ws: &mut Workspace,
        t: f64,
        q: &[f64],
        u: &[f64],
        tau: &mut [f64],
    ) -> Result<(), ForceFault>;
}

/// A linear spring-damper on a one-degree-of-freedom joint:
/// $\tau = -k (q - q_0) - c\\,\dot q$.
///
/// On a joint that exists but is spherical, free or fixed, building the model fails with
/// [`ModelError::NotOneDofJoint`](crate::ModelError::NotOneDofJoint).
#[derive(Clone, Debug)]
pub struct JointSpringDamper {
    name: String,
    joint: String,
    index: Option<(usize, usize)>,
    stiffness: f64,
    damping: f64,
    rest: f64,
}

impl JointSpringDamper {
    /// Spring of `stiffness` (N m/rad or N/m) and `damping` on `joint`, at rest at `rest`.
    pub fn new(
        name: impl Into<String>,
        joint: impl Into<String>,
        stiffness: f64,
        damping: f64,
        rest: f64,
    ) -> Self {
        Self {
            name: name.into(),
            joint: joint.into(),
            index: None,
            stiffness,
            damping,
            rest,
        }
    }
}

impl ForceElement for JointSpringDamper {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, model: &Model) -> Result<(), UnknownReference> {
        let j = crate::constraint::resolve_one_dof_joint(model, &self.joint)?;
        self.index = Some((j.q_index, j.u_index));
        Ok(())
    }
    fn apply(
        &self,
        _m: &Model,
        _ws: &mut Workspace,
        _t: f64,
        q: &[f64],
        u: &[f64],
        tau: &mut [f64],
    ) -> Result<(), ForceFault> {
        let (iq, iu) = self.index.expect("bound");
        tau[iu] += -self.stiffness * (q[iq] - self.rest) - self.damping * u[iu];
        Ok(())
    }
}
