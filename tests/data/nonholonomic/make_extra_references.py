#!/usr/bin/env python3
"""Extra reference trajectories for the classical nonholonomic systems.

Independent of the project's code: equations of motion from SymPy's KanesMethod,
integrated with SciPy's DOP853 (rtol = atol = 1e-12), sampled at t = k/20 s; every case is
cross-checked against a second formulation, SymPy's LagrangesMethod with the nonholonomic
constraints as multiplier equations (in coordinates and their rates), integrated the same
way.  Conventions (frames, coordinates, speeds, CSV columns) are those of the shared
references `<system>.json` / `<system>_1.csv` next to this script.

Writes `<system>_<k>.csv` for k = 2, 3, 4 (k = 2, 3: new initial conditions, k = 4: changed
parameters) and `extra_references.json` (parameters, initial conditions, checks, versions).

    python3 make_extra_references.py          # from this folder (or any folder)
"""

import json
import math
import os
import platform

import numpy as np
import scipy
import sympy as sm
import sympy.physics.mechanics as me
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
RATE = 20.0
T_END = 10.0
TOL = dict(rtol=1e-12, atol=1e-12)
t = me.dynamicsymbols._t


def fmt(x):
    return repr(float(x))


# --------------------------------------------------------------------------------------
# Chaplygin sleigh
# --------------------------------------------------------------------------------------
def sleigh_equations():
    x, y, th = me.dynamicsymbols("x y theta")
    u1, u2, u3 = me.dynamicsymbols("u1 u2 u3")
    m, izz, a = sm.symbols("m Izz a", positive=True)
    N = me.ReferenceFrame("N")
    B = N.orientnew("B", "Axis", [th, N.z])
    B.set_ang_vel(N, u3 * N.z)
    O = me.Point("O")
    O.set_vel(N, 0)
    G = O.locatenew("G", x * N.x + y * N.y)
    G.set_vel(N, u1 * B.x + u2 * B.y)
    P = G.locatenew("P", -a * B.x)
    P.v2pt_theory(G, N, B)
    kd = [
        x.diff(t) - (u1 * sm.cos(th) - u2 * sm.sin(th)),
        y.diff(t) - (u1 * sm.sin(th) + u2 * sm.cos(th)),
        th.diff(t) - u3,
    ]
    body = me.RigidBody("sleigh", G, B, m, (me.inertia(B, 0, 0, izz), G))
    km = me.KanesMethod(
        N,
        q_ind=[x, y, th],
        u_ind=[u1, u3],
        u_dependent=[u2],
        kd_eqs=kd,
        velocity_constraints=[P.vel(N).dot(B.y)],
    )
    km.kanes_equations([body], [])
    q, u, p = [x, y, th], [u1, u2, u3], [m, izz, a]
    kane = kane_functions(km, q, u, p)
    # Lagrange multipliers in (q, q').
    qd = [s.diff(t) for s in q]
    vG = x.diff(t) * N.x + y.diff(t) * N.y
    lag_B = N.orientnew("Bl", "Axis", [th, N.z])
    L = sm.Rational(1, 2) * m * vG.dot(vG) + sm.Rational(1, 2) * izz * th.diff(t) ** 2
    vP = vG + (th.diff(t) * N.z).cross(-a * lag_B.x)
    lm = me.LagrangesMethod(L, q, nonhol_coneqs=[vP.dot(lag_B.y)], frame=N)
    lm.form_lagranges_equations()
    lag = lagrange_functions(lm, q, qd, p)
    # Speeds from (q, q').
    speeds = sm.lambdify(
        (q, qd, p),
        [vG.dot(lag_B.x), vG.dot(lag_B.y), th.diff(t)],
        "numpy",
    )
    return dict(kane=kane, lagrange=lag, speeds_of_qd=speeds, nq=3, nu=3)


def sleigh_energy(q, u, p):
    m, izz, a = p
    return 0.5 * m * (u[0] ** 2 + u[1] ** 2) + 0.5 * izz * u[2] ** 2


def sleigh_residual(q, u, p):
    m, izz, a = p
    return [u[1] - a * u[2]]


def sleigh_dependent(q, ind, p):
    """(u1, u3) given -> (u1, u2, u3)."""
    m, izz, a = p
    return [ind[0], a * ind[1], ind[1]]


def sleigh_qdot(q, u, p):
    th = q[2]
    return [
        u[0] * math.cos(th) - u[1] * math.sin(th),
        u[0] * math.sin(th) + u[1] * math.cos(th),
        u[2],
    ]


def sleigh_analytic(tt, q0, u0, p):
    m, izz, a = p
    k = izz + m * a * a
    v = math.sqrt(u0[0] ** 2 + k / m * u0[2] ** 2)
    beta = a * m / k
    c0 = math.atanh(u0[0] / v)
    s = math.copysign(1.0, u0[2])
    z = beta * v * tt + c0
    u1 = v * np.tanh(z)
    u3 = s * math.sqrt(m / k) * v / np.cosh(z)
    th = q0[2] + s * math.sqrt(m / k) / beta * (np.arctan(np.sinh(z)) - math.atan(math.sinh(c0)))
    return dict(u1=u1, u3=u3, theta=th)


# --------------------------------------------------------------------------------------
# Articulated cart
# --------------------------------------------------------------------------------------
def cart_equations():
    x, y, th, be = me.dynamicsymbols("x y theta beta")
    u1, u2, u3, u4 = me.dynamicsymbols("u1 u2 u3 u4")
    m_r, i_r, m_f, i_f, l_r, l_f = sm.symbols("m_r I_r m_f I_f l_r l_f", positive=True)
    N = me.ReferenceFrame("N")
    B = N.orientnew("B", "Axis", [th, N.z])
    F = B.orientnew("F", "Axis", [be, B.z])
    B.set_ang_vel(N, u3 * N.z)
    F.set_ang_vel(N, (u3 + u4) * N.z)
    O = me.Point("O")
    O.set_vel(N, 0)
    Gr = O.locatenew("Gr", x * N.x + y * N.y)
    Gr.set_vel(N, u1 * B.x + u2 * B.y)
    H = Gr.locatenew("H", l_r * B.x)
    H.v2pt_theory(Gr, N, B)
    Gf = H.locatenew("Gf", l_f * F.x)
    Gf.v2pt_theory(H, N, F)
    kd = [
        x.diff(t) - (u1 * sm.cos(th) - u2 * sm.sin(th)),
        y.diff(t) - (u1 * sm.sin(th) + u2 * sm.cos(th)),
        th.diff(t) - u3,
        be.diff(t) - u4,
    ]
    rear = me.RigidBody("rear", Gr, B, m_r, (me.inertia(B, 0, 0, i_r), Gr))
    front = me.RigidBody("front", Gf, F, m_f, (me.inertia(F, 0, 0, i_f), Gf))
    # Dependent speeds (u2, u4): the constraint Jacobian [[1, 0], [cos(beta), l_f]] is never
    # singular (the shared reference used (u2, u3); this is a different elimination).
    km = me.KanesMethod(
        N,
        q_ind=[x, y, th, be],
        u_ind=[u1, u3],
        u_dependent=[u2, u4],
        kd_eqs=kd,
        velocity_constraints=[Gr.vel(N).dot(B.y), Gf.vel(N).dot(F.y)],
    )
    km.kanes_equations([rear, front], [])
    q, u = [x, y, th, be], [u1, u2, u3, u4]
    p = [m_r, i_r, m_f, i_f, l_r, l_f]
    kane = kane_functions(km, q, u, p)
    qd = [s.diff(t) for s in q]
    Bl = N.orientnew("Bl", "Axis", [th, N.z])
    Fl = Bl.orientnew("Fl", "Axis", [be, Bl.z])
    vGr = x.diff(t) * N.x + y.diff(t) * N.y
    vGf = (
        vGr
        + (th.diff(t) * N.z).cross(l_r * Bl.x)
        + ((th.diff(t) + be.diff(t)) * N.z).cross(l_f * Fl.x)
    )
    L = (
        sm.Rational(1, 2) * m_r * vGr.dot(vGr)
        + sm.Rational(1, 2) * i_r * th.diff(t) ** 2
        + sm.Rational(1, 2) * m_f * vGf.dot(vGf)
        + sm.Rational(1, 2) * i_f * (th.diff(t) + be.diff(t)) ** 2
    )
    lm = me.LagrangesMethod(L, q, nonhol_coneqs=[vGr.dot(Bl.y), vGf.dot(Fl.y)], frame=N)
    lm.form_lagranges_equations()
    lag = lagrange_functions(lm, q, qd, p)
    speeds = sm.lambdify(
        (q, qd, p),
        [vGr.dot(Bl.x), vGr.dot(Bl.y), th.diff(t), be.diff(t)],
        "numpy",
    )
    return dict(kane=kane, lagrange=lag, speeds_of_qd=speeds, nq=4, nu=4)


def cart_vgf(q, u, p):
    m_r, i_r, m_f, i_f, l_r, l_f = p
    th, be = q[2], q[3]
    # In B axes: v_Gr = (u1, u2); + u3 z x l_r x_B + (u3 + u4) z x l_f x_F.
    vx = u[0] - l_f * (u[2] + u[3]) * math.sin(be)
    vy = u[1] + l_r * u[2] + l_f * (u[2] + u[3]) * math.cos(be)
    return vx, vy


def cart_energy(q, u, p):
    m_r, i_r, m_f, i_f, l_r, l_f = p
    vx, vy = cart_vgf(q, u, p)
    return (
        0.5 * m_r * (u[0] ** 2 + u[1] ** 2)
        + 0.5 * i_r * u[2] ** 2
        + 0.5 * m_f * (vx * vx + vy * vy)
        + 0.5 * i_f * (u[2] + u[3]) ** 2
    )


def cart_residual(q, u, p):
    m_r, i_r, m_f, i_f, l_r, l_f = p
    be = q[3]
    return [
        u[1],
        -u[0] * math.sin(be) + (u[1] + l_r * u[2]) * math.cos(be) + l_f * (u[2] + u[3]),
    ]


def cart_dependent(q, ind, p):
    """(u1, u4) given -> (u1, u2, u3, u4), as the project's example takes them."""
    m_r, i_r, m_f, i_f, l_r, l_f = p
    be = q[3]
    u1, u4 = ind
    u3 = (u1 * math.sin(be) - l_f * u4) / (l_r * math.cos(be) + l_f)
    return [u1, 0.0, u3, u4]


def cart_qdot(q, u, p):
    th = q[2]
    return [
        u[0] * math.cos(th) - u[1] * math.sin(th),
        u[0] * math.sin(th) + u[1] * math.cos(th),
        u[2],
        u[3],
    ]


# --------------------------------------------------------------------------------------
# Rolling disc
# --------------------------------------------------------------------------------------
def disc_equations():
    x, y, psi, th, phi = me.dynamicsymbols("x y psi theta phi")
    u1, u2, u3 = me.dynamicsymbols("u1 u2 u3")
    m, r, g = sm.symbols("m r g", positive=True)
    N = me.ReferenceFrame("N")
    Y = N.orientnew("Y", "Axis", [psi, N.z])
    L = Y.orientnew("L", "Axis", [th, Y.x])
    R = L.orientnew("R", "Axis", [phi, L.y])
    w_qd = R.ang_vel_in(N)
    R.set_ang_vel(N, u1 * L.x + u2 * L.y + u3 * L.z)
    # Contact point as a point of the disc: no velocity (rolling without slip).
    C = me.Point("C")
    C.set_vel(N, 0)
    D = C.locatenew("D", r * L.z)
    D.v2pt_theory(C, N, R)
    # Velocity of the geometric contact point (x, y) from v_D = v_P + r dL.z/dt.
    w_L = L.ang_vel_in(N).subs({psi.diff(t): u3 / sm.cos(th), th.diff(t): u1})
    vP = D.vel(N) - r * w_L.cross(L.z)
    kd = [
        x.diff(t) - vP.dot(N.x),
        y.diff(t) - vP.dot(N.y),
    ] + [me.dot(R.ang_vel_in(N) - w_qd, e) for e in (L.x, L.y, L.z)]
    inertia = me.inertia(L, m * r**2 / 4, m * r**2 / 2, m * r**2 / 4)
    disc = me.RigidBody("disc", D, R, m, (inertia, D))
    km = me.KanesMethod(N, q_ind=[x, y, psi, th, phi], u_ind=[u1, u2, u3], kd_eqs=kd)
    km.kanes_equations([disc], [(D, -m * g * N.z)])
    q, u, p = [x, y, psi, th, phi], [u1, u2, u3], [m, r, g]
    kane = kane_functions(km, q, u, p)
    # Lagrange multipliers in (q, q'): centre D = (x, y, 0) + r L.z, two no-slip rows.
    qd = [s.diff(t) for s in q]
    Yl = N.orientnew("Yl", "Axis", [psi, N.z])
    Ll = Yl.orientnew("Ll", "Axis", [th, Yl.x])
    Rl = Ll.orientnew("Rl", "Axis", [phi, Ll.y])
    w = Rl.ang_vel_in(N)
    rD = x * N.x + y * N.y + r * Ll.z
    vD = rD.dt(N)
    Il = me.inertia(Ll, m * r**2 / 4, m * r**2 / 2, m * r**2 / 4)
    lag_L = (
        sm.Rational(1, 2) * m * vD.dot(vD)
        + sm.Rational(1, 2) * w.dot(Il.dot(w))
        - m * g * rD.dot(N.z)
    )
    vcontact = vD + w.cross(-r * Ll.z)
    lm = me.LagrangesMethod(
        lag_L, q, nonhol_coneqs=[vcontact.dot(N.x), vcontact.dot(N.y)], frame=N
    )
    lm.form_lagranges_equations()
    lag = lagrange_functions(lm, q, qd, p)
    speeds = sm.lambdify((q, qd, p), [w.dot(Ll.x), w.dot(Ll.y), w.dot(Ll.z)], "numpy")
    return dict(kane=kane, lagrange=lag, speeds_of_qd=speeds, nq=5, nu=3)


def disc_energy(q, u, p):
    m, r, g = p
    th = q[3]
    # v_D = r u2 L.x - r u1 L.y (no slip).
    return (
        0.5 * m * r * r * (u[0] ** 2 + u[1] ** 2)
        + 0.5 * (m * r * r / 4 * (u[0] ** 2 + u[2] ** 2) + m * r * r / 2 * u[1] ** 2)
        + m * g * r * math.cos(th)
    )


def disc_residual(q, u, p):
    return [0.0]  # the no-slip condition is built into the kinematic equations


def disc_dependent(q, ind, p):
    return list(ind)


def disc_qdot(q, u, p):
    m, r, g = p
    psi, th = q[2], q[3]
    s = u[1] - u[2] * math.tan(th)
    return [r * s * math.cos(psi), r * s * math.sin(psi), u[2] / math.cos(th), u[0], s]


# --------------------------------------------------------------------------------------
# Shared machinery
# --------------------------------------------------------------------------------------
def kane_functions(km, q, u, p):
    """(M_full, F_full) of Kane's equations with the state in the natural (q, u) order.
    KanesMethod orders its speeds independent first, then dependent; permute."""
    assert list(km.q) == list(q)
    perm = [list(km.u).index(s) for s in u]  # natural index -> KanesMethod index
    fm = sm.lambdify((q, list(km.u), p), km.mass_matrix_full, "numpy")
    ff = sm.lambdify((q, list(km.u), p), km.forcing_full, "numpy")
    nq = len(q)
    inv = [0] * len(u)
    for i, k in enumerate(perm):
        inv[k] = i
    order = list(range(nq)) + [nq + i for i in inv]  # KanesMethod state index -> natural

    def mass(qq, uu, pp):
        uk = [uu[i] for i in inv]
        mm = np.asarray(fm(qq, uk, pp), float)
        # Unknowns are (q', u'_kane); reorder columns to (q', u'_natural).
        out = np.zeros_like(mm)
        for kcol, ncol in enumerate(order):
            out[:, ncol] = mm[:, kcol]
        return out

    def forcing(qq, uu, pp):
        uk = [uu[i] for i in inv]
        return np.asarray(ff(qq, uk, pp), float)

    return mass, forcing


def lagrange_functions(lm, q, qd, p):
    """(M_full, F_full) of the Lagrange-multiplier form in the state (q, q'), multipliers
    appended to the unknowns (SymPy's mass_matrix_full includes the differentiated
    constraints)."""
    mm = lm.mass_matrix_full
    ff = lm.forcing_full
    syms_q = q
    syms_qd = qd
    # Replace q' by plain symbols for lambdify.
    qd_s = sm.symbols(f"qd0:{len(q)}")
    sub = dict(zip(syms_qd, qd_s))
    mm = mm.xreplace(sub)
    ff = ff.xreplace(sub)
    fm = sm.lambdify((syms_q, qd_s, p), mm, "numpy")
    fF = sm.lambdify((syms_q, qd_s, p), ff, "numpy")
    n = len(q)
    return fm, fF, n


def integrate(rhs, y0, times):
    sol = solve_ivp(
        rhs,
        (times[0], times[-1]),
        y0,
        method="DOP853",
        t_eval=times,
        dense_output=False,
        **TOL,
    )
    assert sol.success, sol.message
    return sol.y.T, sol.nfev


def run_case(eq, system, case, t_end=T_END):
    p = case["params"]
    q0 = case["q0"]
    u0 = case["u0_full"]
    times = np.arange(int(round(t_end * RATE)) + 1) / RATE
    fm, ff = eq["kane"]
    nq, nu = eq["nq"], eq["nu"]

    def kane_rhs(_t, s):
        q, u = s[:nq], s[nq:]
        return np.linalg.solve(np.asarray(fm(q, u, p), float), np.asarray(ff(q, u, p), float).ravel())

    ys, nfev = integrate(kane_rhs, np.array(q0 + u0, float), times)

    # Lagrange-multiplier cross-check in (q, q').
    lf_m, lf_f, n = eq["lagrange"]
    qd0 = system["qdot"](q0, u0, p)

    def lag_rhs(_t, s):
        q, qd = s[:n], s[n:]
        mm = np.asarray(lf_m(q, qd, p), float)
        f = np.asarray(lf_f(q, qd, p), float).ravel()
        return np.linalg.solve(mm, f)[: 2 * n]

    yl, _ = integrate(lag_rhs, np.array(q0 + qd0, float), times)
    ul = np.array([eq["speeds_of_qd"](s[:n], s[n:], p) for s in yl], float)
    diff_q = float(np.max(np.abs(yl[:, :n] - ys[:, :nq])))
    diff_u = float(np.max(np.abs(ul - ys[:, nq:])))

    energy = np.array([system["energy"](s[:nq], s[nq:], p) for s in ys])
    residual = max(
        max(abs(x) for x in system["residual"](s[:nq], s[nq:], p)) for s in ys
    )
    out = dict(
        energy_E0=float(energy[0]),
        energy_drift_abs=float(np.max(np.abs(energy - energy[0]))),
        energy_drift_rel=float(np.max(np.abs(energy - energy[0])) / abs(energy[0])),
        constraint_residual=float(residual),
        lagrange_max_abs_diff_q=diff_q,
        lagrange_max_abs_diff_u=diff_u,
        integrator=dict(nfev=int(nfev)),
    )
    for k, name in enumerate(system["columns"][1 : 1 + nq]):
        out[f"{name}_range"] = [float(ys[:, k].min()), float(ys[:, k].max())]
    if system["name"] == "chaplygin_sleigh":
        an = sleigh_analytic(times, q0, u0, p)
        out["analytic_max_abs_err"] = {
            "u1": float(np.max(np.abs(an["u1"] - ys[:, 3]))),
            "u3": float(np.max(np.abs(an["u3"] - ys[:, 5]))),
            "theta": float(np.max(np.abs(an["theta"] - ys[:, 2]))),
        }
    return times, ys, out


def check_shared(eq, system):
    """Reproduces the shared reference `<system>_1.csv` (made by another SymPy script) on
    this script's sample times: a check of the conventions used here."""
    with open(os.path.join(HERE, f"{system['name']}.json")) as f:
        ref = json.load(f)
    pars = ref["parameters"]
    params = [pars[k] for k in system["param_names"]]
    ic = ref["initial_conditions"][0]
    u0 = ic["u0"]
    if isinstance(u0, dict):
        u0 = [u0[k] for k in system["columns"][1 + len(ic["q0"]):]]
    case = dict(params=params, q0=ic["q0"], u0_full=u0)
    times, ys, _ = run_case(eq, system, case, t_end=ref["T"])
    data = np.loadtxt(os.path.join(HERE, f"{system['name']}_1.csv"), delimiter=",", skiprows=1)
    stride = int(round(ref["sample_rate_hz"] / RATE))
    sub = data[::stride]
    assert np.allclose(sub[:, 0], times, atol=1e-12, rtol=0)
    return float(np.max(np.abs(sub[:, 1:] - ys)))


SYSTEMS = [
    dict(
        name="chaplygin_sleigh",
        equations=sleigh_equations,
        energy=sleigh_energy,
        residual=sleigh_residual,
        dependent=sleigh_dependent,
        qdot=sleigh_qdot,
        param_names=["m", "Izz_about_CoM", "a"],
        columns=["t", "x", "y", "theta", "u1", "u2", "u3"],
        independent=["u1", "u3"],
        base=[1.5, 0.2, 0.3],
        cases=[
            dict(ic=2, label="backwards start (u1 < 0), rotated and shifted",
                 q0=[0.5, -0.2, 0.7], ind=[-1.0, 1.5]),
            dict(ic=3, label="slow forward, fast negative turn",
                 q0=[0.0, 0.0, -1.0], ind=[0.3, -3.0]),
            dict(ic=4, label="changed parameters (m = 2.5, Izz = 0.05, a = 0.5)",
                 params=[2.5, 0.05, 0.5], q0=[1.0, 2.0, 0.25], ind=[-0.4, 2.0]),
        ],
    ),
    dict(
        name="articulated_cart",
        equations=cart_equations,
        energy=cart_energy,
        residual=cart_residual,
        dependent=cart_dependent,
        qdot=cart_qdot,
        param_names=["m_r", "I_r", "m_f", "I_f", "l_r", "l_f"],
        columns=["t", "x", "y", "theta", "beta", "u1", "u2", "u3", "u4"],
        independent=["u1", "u4"],
        base=[2.0, 0.1, 1.0, 0.05, 0.25, 0.35],
        cases=[
            dict(ic=2, label="large hinge rate (the joint-velocity partition has to switch)",
                 q0=[0.2, -0.1, 0.4, -0.2], ind=[0.8, 3.0]),
            dict(ic=3, label="reversing with a bent hinge",
                 q0=[0.0, 0.0, 0.0, 0.6], ind=[-0.5, 0.2]),
            dict(ic=4, label="changed parameters, front arm shorter than rear arm",
                 params=[3.0, 0.3, 0.8, 0.04, 0.4, 0.3],
                 q0=[0.0, 0.0, 1.0, 0.5], ind=[1.2, -1.5]),
        ],
    ),
    dict(
        name="rolling_disc",
        equations=disc_equations,
        energy=disc_energy,
        residual=disc_residual,
        dependent=disc_dependent,
        qdot=disc_qdot,
        param_names=["m", "r", "g"],
        columns=["t", "x", "y", "psi", "theta", "phi", "u1", "u2", "u3"],
        independent=["u1", "u2", "u3"],
        base=[2.0, 0.5, 9.81],
        cases=[
            dict(ic=2, label="leaning and precessing non-steadily",
                 q0=[0.0, 0.0, 0.0, 0.4, 0.0], ind=[0.2, 4.0, -0.5]),
            dict(ic=3, label="nearly upright, fast, wobbling",
                 q0=[1.0, -0.5, 0.3, 0.1, 0.2], ind=[0.0, 6.0, 0.4]),
            dict(ic=4, label="changed parameters (m = 3, r = 0.3)",
                 params=[3.0, 0.3, 9.81], q0=[0.0, 0.0, 0.0, 0.2, 0.0],
                 ind=[0.1, 7.0, -0.4]),
        ],
    ),
]


def main():
    meta = dict(
        description=(
            "Extra reference trajectories of the classical nonholonomic systems, made by "
            "make_extra_references.py (SymPy KanesMethod + SciPy DOP853, cross-checked with "
            "SymPy LagrangesMethod with multipliers). Conventions as in <system>.json."
        ),
        generator=dict(
            script="make_extra_references.py",
            python=platform.python_version(),
            sympy=sm.__version__,
            scipy=scipy.__version__,
            numpy=np.__version__,
            integrator=dict(method="DOP853", **TOL),
        ),
        T=T_END,
        sample_rate_hz=RATE,
        systems={},
    )
    for system in SYSTEMS:
        eq = system["equations"]()
        entry = dict(
            parameter_names=system["param_names"],
            csv_columns=system["columns"],
            independent_speeds=system["independent"],
            cases=[],
        )
        entry["shared_case_1_max_abs_diff"] = check_shared(eq, system)
        print(system["name"], "shared case 1:", entry["shared_case_1_max_abs_diff"])
        for case in system["cases"]:
            params = case.get("params", system["base"])
            u0 = system["dependent"](case["q0"], case["ind"], params)
            c = dict(params=params, q0=case["q0"], u0_full=u0)
            times, ys, checks = run_case(eq, system, c)
            fname = f"{system['name']}_{case['ic']}.csv"
            with open(os.path.join(HERE, fname), "w") as f:
                f.write(",".join(system["columns"]) + "\n")
                for tk, row in zip(times, ys):
                    f.write(",".join([fmt(tk)] + [fmt(v) for v in row]) + "\n")
            entry["cases"].append(
                dict(
                    ic=case["ic"],
                    label=case["label"],
                    csv=fname,
                    parameters=dict(zip(system["param_names"], params)),
                    q0=case["q0"],
                    u0=dict(zip(system["columns"][1 + len(case["q0"]):], u0)),
                    independent_u0=case["ind"],
                    **checks,
                )
            )
            print(system["name"], case["ic"], json.dumps(checks))
        meta["systems"][system["name"]] = entry
    with open(os.path.join(HERE, "extra_references.json"), "w") as f:
        json.dump(meta, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
