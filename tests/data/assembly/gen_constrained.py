#!/usr/bin/env python3
"""The assembly's tree under its kinds of velocity constraints, solved by Pinocchio's
dynamics and a Lagrange-multiplier (KKT) solve: the reference of
tests/assembly_constrained_reference.rs.

usage: python3 gen_constrained.py  (with the `pin` package; writes constrained.json beside it)

Tree: benches/data/assembly_tree.urdf (the presets' tree with one-DOF joints; this project's
URDF export). Constraints, nine rows, as the assembly has them (spec in the JSON):
  - "psi" driven at zero rate: u_psi = 0;
  - the locked driveline: u_k - u_spin_fl = 0 for the other three tractor wheels;
  - no side slip at the three axles: n . v_P = 0 at the midpoint P of each axle's wheel
    centres, n the body's y axis projected on the ground plane and normalised;
  - the two sower wheels rolling on the plane z = 0: e1 . (v_C + w x r d) = 0, d the unit
    vector from the centre towards the plane in the wheel plane, e1 = a x e_z / |a x e_z|.
Rows from Pinocchio's joint Jacobians (world axes); gamma = -(dA/dt) u by central differences
of A along q' = u (step 1e-6); u made consistent (A u = 0) by projecting random rates on the
null space of A; u' from [M A^T; A 0] [u'; l] = [tau - h; gamma] with Pinocchio's M (crba) and h
(nonLinearEffects). Nothing here is computed by this project's code.
"""
import json
import os

import numpy as np
import pinocchio as pin

here = os.path.dirname(os.path.abspath(__file__))
urdf = os.path.join(here, "..", "..", "..", "benches", "data", "assembly_tree.urdf")
model = pin.buildModelFromUrdf(urdf)
data = model.createData()
names = list(model.names)[1:]
col = {n: model.joints[model.getJointId(n)].idx_v for n in names}


def joint_of(body):
    """The joint whose child is the link `body` (its frame is the body frame)."""
    return model.frames[model.getFrameId(body)].parentJoint


def origin_of(joint):
    return np.array(model.jointPlacements[model.getJointId(joint)].translation)


def midpoint(a, b):
    return 0.5 * (origin_of(a) + origin_of(b))


RADIUS = 0.4
spec = {
    "driven": ["psi"],
    "locked": {"reference": "spin_fl", "others": ["spin_fr", "spin_rl", "spin_rr"]},
    "no_side_slip": [
        {"name": "front_axle", "body": "front", "point": midpoint("spin_fl", "spin_fr").tolist()},
        {"name": "rear_axle", "body": "rear", "point": midpoint("spin_rl", "spin_rr").tolist()},
        {"name": "sower_axle", "body": "sower", "point": midpoint("spin_sl", "spin_sr").tolist()},
    ],
    "rolling": [{"name": "rolling_" + w, "body": w, "radius": RADIUS} for w in ("sl", "sr")],
}


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def rows(q):
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    out = []
    for j in spec["driven"]:
        r = np.zeros(model.nv)
        r[col[j]] = 1.0
        out.append(r)
    ref = spec["locked"]["reference"]
    for j in spec["locked"]["others"]:
        r = np.zeros(model.nv)
        r[col[j]], r[col[ref]] = 1.0, -1.0
        out.append(r)
    for c in spec["no_side_slip"]:
        jid = joint_of(c["body"])
        oMi = data.oMi[jid]
        J = pin.getJointJacobian(model, data, jid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        arm = oMi.rotation @ np.array(c["point"])
        JP = J[:3] - skew(arm) @ J[3:]
        y = oMi.rotation[:, 1]
        h = np.array([y[0], y[1], 0.0])
        n = h / np.linalg.norm(h)
        out.append(n @ JP)
    for c in spec["rolling"]:
        jid = joint_of(c["body"])
        oMi = data.oMi[jid]
        J = pin.getJointJacobian(model, data, jid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        a = oMi.rotation[:, 1]
        nz = np.array([0.0, 0.0, 1.0])
        p = nz - a * (nz @ a)
        d = -p / np.linalg.norm(p)
        e1 = np.cross(a, nz) / np.linalg.norm(p)
        rd = c["radius"] * d
        out.append(e1 @ (J[:3] - skew(rd) @ J[3:]))
    return np.array(out)


rng = np.random.default_rng(20261214)
states = []
EPS = 1e-6
for k in range(4):
    q = rng.uniform(-0.3, 0.3, model.nq)
    A = rows(q)
    # Consistent rates: random ones projected on the null space of A.
    _, s, vt = np.linalg.svd(A)
    null = vt[len(s):].T
    u = null @ (null.T @ rng.uniform(-2.0, 2.0, model.nv))
    adot_u = (rows(q + EPS * u) - rows(q - EPS * u)) @ u / (2 * EPS)
    gamma = -adot_u
    tau = rng.uniform(-1.0, 1.0, model.nv) * 1e3
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    h = pin.nonLinearEffects(model, data, q, u)
    m = A.shape[0]
    kkt = np.block([[M, A.T], [A, np.zeros((m, m))]])
    sol = np.linalg.solve(kkt, np.concatenate([tau - h, gamma]))
    states.append({
        "q": q.tolist(), "u": u.tolist(), "tau": tau.tolist(),
        "udot": sol[:model.nv].tolist(),
        "constraint_residual": float(np.abs(A @ u).max()),
    })
out = {
    "generator": {"script": "tests/data/assembly/gen_constrained.py", "pinocchio": pin.__version__,
                  "numpy": np.__version__, "seed": 20261214, "fd_step": EPS},
    "joint_names": names,
    "constraints": spec,
    "states": states,
}
with open(os.path.join(here, "constrained.json"), "w") as f:
    json.dump(out, f, indent=1)
