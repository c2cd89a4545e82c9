//! Force elements named by a frame fixed to a body (a merged link or a user frame,
//! [`appell::Model::body_of_frame`]): the frame's origin and axes in world coordinates.

use appell::{Transform, Vec3};

/// The origin and axis `k` (0: x, 1: y, 2: z) in world coordinates of the frame at `frame`
/// in a body at `pose`; with no frame, the body's own (exactly its translation and rotation
/// column, so that an element named by its body keeps its bits).
#[inline(always)]
pub(crate) fn origin_and_axis(
    pose: &Transform,
    frame: Option<&Transform>,
    k: usize,
) -> (Vec3, Vec3) {
    match frame {
        None => (pose.translation, pose.rotation.column(k).into_owned()),
        Some(x) => (
            pose.act_point(&x.translation),
            pose.rotation * x.rotation.column(k),
        ),
    }
}
