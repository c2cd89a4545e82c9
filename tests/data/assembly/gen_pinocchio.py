#!/usr/bin/env python3
"""Pinocchio's dynamics of the assembly's tree (benches/data/assembly_tree.urdf) at seeded
random states: the reference of tests/assembly_tree_reference.rs.

usage: python3 gen_pinocchio.py  (with the `pin` package; writes pinocchio.json beside this file)

The URDF is written by this project's exporter (`mta urdf scenarios/assembly-seedbed.toml --one-dof --out benches/data/assembly_tree.urdf`); every
number in the JSON is computed by Pinocchio from it, nothing by this project.
"""
import json
import os

import numpy as np
import pinocchio as pin

here = os.path.dirname(os.path.abspath(__file__))
urdf = os.path.join(here, "..", "..", "..", "benches", "data", "assembly_tree.urdf")
model = pin.buildModelFromUrdf(urdf)
data = model.createData()
rng = np.random.default_rng(20261213)
states = []
for k in range(4):
    # Joint values within ±1 (m or rad), rates and torques within ±1 (the first state at rest).
    q = rng.uniform(-1.0, 1.0, model.nq)
    v = np.zeros(model.nv) if k == 0 else rng.uniform(-1.0, 1.0, model.nv)
    a = rng.uniform(-1.0, 1.0, model.nv)
    tau = rng.uniform(-1.0, 1.0, model.nv) * 1e3
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    states.append({
        "q": q.tolist(), "v": v.tolist(), "a": a.tolist(), "tau": tau.tolist(),
        "M": M.tolist(),
        "nle": pin.nonLinearEffects(model, data, q, v).tolist(),
        "gravity": pin.computeGeneralizedGravity(model, data, q).tolist(),
        "rnea": pin.rnea(model, data, q, v, a).tolist(),
        "aba": pin.aba(model, data, q, v, tau).tolist(),
        "kinetic_energy": float(pin.computeKineticEnergy(model, data, q, v)),
    })
out = {
    "generator": {"script": "tests/data/assembly/gen_pinocchio.py", "pinocchio": pin.__version__,
                  "numpy": np.__version__, "seed": 20261213},
    "joint_names": list(model.names)[1:],
    "total_mass": float(sum(i.mass for i in model.inertias)),
    "states": states,
}
with open(os.path.join(here, "pinocchio.json"), "w") as f:
    json.dump(out, f, indent=1)
