//! Where applied loads act: forces put on the workspace by `Workspace::apply_force` act in the
//! joint-space dynamics until cleared; the reduced equations (the right-hand side of a
//! simulation) clear them and apply the model's force elements only, so that an evaluation
//! depends on (t, q, v) alone. The same force as a `ForceElement` gives the same acceleration
//! in both paths.

use appell::constraint::{UnknownReference, resolve_body};
use appell::dynamics::forward_dynamics;
use appell::kinematics::update_kinematics;
use appell::reduced::reduced_dynamics;
use appell::{
    BodyId, ForceElement, ForceFault, Inertia, JointKind, Model, ModelBuilder, Transform, Vec3,
    WORLD, Workspace,
};

/// The bob in the pendulum's body frame (at the hinge): 1 m below.
const BOB: Vec3 = Vec3::new(0.0, 0.0, -1.0);

/// A horizontal push on the bob of a pendulum (hinge about y, bob 1 m below).
#[derive(Clone, Debug)]
struct Push {
    body: Option<BodyId>,
}

impl ForceElement for Push {
    fn name(&self) -> &str {
        "push"
    }
    fn bind(&mut self, model: &Model) -> Result<(), UnknownReference> {
        self.body = Some(resolve_body(model, "bob")?);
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
        let body = self.body.expect("bound");
        let at = ws.pose(body).act_point(&BOB);
        ws.apply_force(body, &at, &Vec3::new(5.0, 0.0, 0.0));
        Ok(())
    }
}

fn pendulum(push: bool) -> Model {
    let mut b = ModelBuilder::new();
    b.body("bob", Inertia::point(1.0, BOB));
    b.joint(
        "hinge",
        JointKind::Revolute { axis: Vec3::y() },
        WORLD,
        "bob",
        Transform::identity(),
    );
    if push {
        b.force(Push { body: None });
    }
    b.build().expect("valid")
}

#[test]
fn workspace_forces_act_in_joint_space_and_force_elements_in_the_reduced_equations() {
    let (q, u) = ([0.0], [0.0]);
    let plain = pendulum(false);
    let mut ws = Workspace::new(&plain);
    let free = forward_dynamics(&plain, &mut ws, &q, &u, &[0.0]).unwrap()[0];
    // At the bottom, at rest, gravity gives no torque.
    assert_eq!(free, 0.0);

    update_kinematics(&plain, &mut ws, &q, &u).unwrap();
    let bob = plain.body_id("bob").unwrap();
    let at = ws.pose(bob).act_point(&BOB);
    ws.apply_force(bob, &at, &Vec3::new(5.0, 0.0, 0.0));
    let pushed = forward_dynamics(&plain, &mut ws, &q, &u, &[0.0]).unwrap()[0];
    // 5 N at 1 m below a hinge about y on 1 kg m²: q̈ = r × F / I about y = -5.
    assert!((pushed + 5.0).abs() < 1e-12, "{pushed}");

    // The reduced equations drop the workspace's force and clear it for later calls.
    let reduced = reduced_dynamics(&plain, &mut ws, 0.0, &q, &u, None).unwrap()[0];
    assert_eq!(reduced, free);
    let after = forward_dynamics(&plain, &mut ws, &q, &u, &[0.0]).unwrap()[0];
    assert_eq!(after, free);

    // The same push as a force element acts in the reduced equations, as it did above.
    let model = pendulum(true);
    let mut ws = Workspace::new(&model);
    let with_element = reduced_dynamics(&model, &mut ws, 0.0, &q, &u, None).unwrap()[0];
    assert!((with_element - pushed).abs() < 1e-12, "{with_element}");
}
