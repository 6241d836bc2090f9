#!/usr/bin/env python3
"""Independent numpy reference of the REMUS 100 AUV model (open loop).

The model is the one Fossen publishes for the REMUS 100 (Fossen 2021,
"Handbook of Marine Craft Hydrodynamics and Motion Control", 2nd ed., Wiley,
Sec. 8.4.2 and Ch. 3, 4, 6, 9), with the propulsion data of Allen, Vorus &
Prestero (2000). Prestero's thesis (2001) could not be read here, so every
number below is cited from PythonVehicleSimulator's `remus100.py` and
`gnc.py`, vendored unchanged at
`bench/PythonVehicleSimulator/src/python_vehicle_simulator/` (commit
c717e073d7a839dcb5956cf20c595132f1fa249a); "R:<n>" is a line of
`vehicles/remus100.py`, "G:<n>" a line of `lib/gnc.py`.

The code is written from the equations, not from those files: the rigid-body
matrix is the closed form of Fossen's Eq. (3.44), the Coriolis terms are the
Kirchhoff cross products of Theorem 3.2 (with the added-mass terms the source
removes written out, not zeroed in a matrix), the strip integral is
vectorised, Lamb's k-factors use atanh, and the kinematics are Eq. (2.18),
(2.41). Nothing here is read from the Rust crates.

State (15): x = [eta(6), nu(6), delta_r, delta_s, n]
    eta = [x y z phi theta psi]   NED position (m), zyx Euler angles (rad)
    nu  = [u v w p q r]           body velocities (m/s, rad/s); x forward,
                                  y starboard, z down
    delta_r, delta_s              actual rudder and stern-plane angles (rad)
    n                             actual propeller speed (rpm)
Input (3): u = [delta_r_c, delta_s_c, n_c] (rad, rad, rpm), as the source.

Function API (pure; params is the dict from `make_params`):
    derivative(x, u, params) -> xdot (15)
    step(x, u, h, params, method="source") -> x at t + h
        "source": the source's scheme (remus100.dynamics + gnc.attitudeEuler
                  as mainLoop.simulate calls them): nu and the actuators by
                  forward Euler from (eta_k, nu_k), then
                  eta_{k+1} = eta_k + h J(eta_k) nu_{k+1} (semi-implicit);
        "euler":  plain forward Euler on the whole state;
        "rk4":    classical Runge-Kutta 4 on the whole state;
        "held":   the actuators' wrench held over the step, RK4 on eta
                  and nu, the actuators' exact first-order step
                  (`step_held`).
    steady_cruise(rpm, params) -> x at the straight-and-level equilibrium
    simulate(case, ...) -> (t, X, U)

CLI:
    python3 bench/python/remus100_reference.py --case rpm_step --out FILE.csv
    cases: rpm_step | rudder_step | stern_plane_step  (see `case_inputs`)

Sign conventions (those of the source): a positive rudder angle gives a
negative (port) sway force at the tail and so a positive yaw rate (turn to
starboard); a positive stern-plane angle gives a negative (upward) heave
force at the tail, a negative pitch moment and so a dive. Positive rpm gives
forward thrust and a positive roll moment.
"""

import argparse
import csv
import math
import sys

import numpy as np

D2R = math.pi / 180.0

# ---------------------------------------------------------------------------
# Parameter table. Every number of the model is here, with its source.
# ---------------------------------------------------------------------------
TABLE = {
    # --- environment -------------------------------------------------------
    "rho": 1026.0,        # water density, kg/m^3. R:83; the same 1026 is
                          # hard-coded in G:212 (cross flow) and G:256 (lift)
    "g": 9.81,            # gravity, m/s^2. R:84
    # --- geometry and mass (Fossen 2021 Sec. 8.4.2: a prolate spheroid) ---
    "L": 1.6,             # length, m. R:110
    "diam": 0.19,         # hull diameter, m. R:111 (semi-axes a = L/2,
                          # b = diam/2, R:139-140)
    "r_bg": (0.0, 0.0, 0.02),  # CG w.r.t. the CO (centre of the spheroid), m. R:141
    "r_bb": (0.0, 0.0, 0.0),   # CB w.r.t. the CO, m. R:142
    # mass m = 4/3 pi rho a b^2 (spheroid displacement, neutrally buoyant
    # W = B, R:151, R:160-161); Ix = 2/5 m b^2, Iy = Iz = 1/5 m (a^2 + b^2)
    # (solid spheroid, R:152-154); M_RB in the CO by Fossen Eq. (3.44).
    # --- added mass: Lamb's k-factors (Fossen 2021 Sec. 8.4.2), R:168-178 --
    "r44": 0.3,           # A44 = r44 * Ix (roll added inertia ratio). R:164
    # A11 = k1 m, A22 = A33 = k2 m, A55 = A66 = k' Iy (R:178)
    # --- hull drag and lift -------------------------------------------------
    "S_ratio": 0.7,       # S = 0.7 L diam, the hull's reference (planform)
                          # area of the lift/drag law, m^2. R:138
    "Cd_axial": 0.42,     # axial drag coeff. on the frontal area pi b^2, from
                          # Allen et al. (2000). R:147; CD_0 = Cd pi b^2 / S, R:148
    "oswald_e": 0.7,      # Oswald efficiency of the body-lift drag law. G:307
    # body lift slope CL_alpha = pi AR / (1 + sqrt(1 + (AR/2)^2)), AR = diam^2/S
    # (G:308-311, Beard & McLain 2012 as Fossen uses it); linear lift, the
    # source calls it with blending sigma = 0 (G:323)
    # --- cross-flow drag (strip theory, Fossen 2021 Sec. 6.7) ---------------
    "cf_strips": 20,      # dx = L/20, strips at x = -L/2 + i dx, i = 0..20
                          # (21 points, both ends included). G:213-228
    "cf_B": 0.19,         # beam and "draft" of the strip: both = diam (R:353)
    "cf_T": 0.19,
    # 2D drag coefficient from Hoerner's curve at B/(2T) = 0.5, linear
    # interpolation between the digitised points (0.4933, 1.2108) and
    # (0.5585, 1.0836). G:189-198
    "hoerner_pts": ((0.4933, 1.2108), (0.5585, 1.0836)),
    # --- linear damping (Fossen 2021 Sec. 8.4.2 "low-speed" damping) -------
    "T_surge": 20.0,      # s, D11 = M11 / T_surge. R:203
    "T_sway": 20.0,       # s, D22 = M22 / T_sway. R:204
    "T_heave": 20.0,      # s, = T_sway. R:205
    "zeta_roll": 0.3,     # D44 = 2 zeta M44 w_roll, w = sqrt(W (z_g - z_b) / M44). R:206, R:185
    "zeta_pitch": 0.8,    # D55 likewise with M55. R:207, R:187
    "T_yaw": 1.0,         # s, D66 = M66 / T_yaw. R:208
    "lin_decay": 3.0,     # D11, D22 multiplied by exp(-3 U_r). R:349-350
    # --- control fins (two fins per surface) --------------------------------
    "S_fin": 0.00665,     # area of one fin, m^2. R:190
    "fins_r": 2,          # rudder: 2 fins, A_r = 2 S_fin. R:194
    "fins_s": 2,          # stern planes: 2 fins, A_s = 2 S_fin. R:199
    "CL_delta_r": 0.5,    # rudder lift coefficient (per rad). R:193
    "CL_delta_s": 0.7,    # stern-plane lift coefficient (per rad). R:197
    "x_r": -0.8,          # rudder position, m (= -a = -L/2). R:195
    "x_s": -0.8,          # stern-plane position, m (= -a). R:200
    # fin lift  Y_r = -1/2 rho U_rh^2 A_r CL_delta_r delta_r (R:367),
    #           Z_s = -1/2 rho U_rv^2 A_s CL_delta_s delta_s (R:370);
    # fin drag  X   = -1/2 rho U^2 A CL_delta delta^2 (R:363-364);
    # moments  M = -x_s Z_s, N = x_r Y_r (R:378-379).
    # --- propeller (Allen, Vorus & Prestero 2000; Fossen 2021 Sec. 9.1) ----
    "D_prop": 0.14,       # diameter, m (5.5 in). R:285
    "t_prop": 0.1,        # thrust deduction. R:286
    "wake_1mw": 0.944,    # Va = (1 - w) U = 0.944 U. R:288
    "Ja_max": 0.6632,     # advance number at 2.5 m/s, 1525 rpm. R:291
    "KT_0": 0.4566,       # Wageningen B3-71.8, P/D = 1, J = 0 (MSS). R:296
    "KQ_0": 0.0700,       # R:297
    "KT_max": 0.1798,     # same series at J = Ja_max. R:299
    "KQ_max": 0.0312,     # R:300
    # thrust  X = rho D^4 (KT_0 |n| n + (KT_max - KT_0)/Ja_max (Va/D) |n|)
    # torque  K = rho D^5 (KQ_0 |n| n + (KQ_max - KQ_0)/Ja_max (Va/D) |n|)
    # for n > 0 (rps), KT_0/KQ_0 term only for n <= 0 (R:307-319);
    # applied: surge (1 - t) X, roll K / 10 (R:374, R:377)
    "K_prop_scale": 0.1,  # roll moment scaled by 1/10 "to match exp. results". R:377
    # --- actuators (first order, amplitude limits) --------------------------
    "delta_max": 15.0 * D2R,  # rudder and stern-plane limit, rad. R:125-126
    "n_max": 1525.0,      # propeller limit, rpm. R:127
    "T_delta": 0.1,       # fin time constant, s. R:128
    "T_n": 1.0,           # propeller time constant, s. R:129
    "delta_rate_max": math.inf,  # fin rate limit, rad/s: NOT in the source
                                 # (inf reproduces it); kept for experiments
    # --- ocean current (R:254-258): irrotational, horizontal, constant in NED
    "V_c": 0.0,           # current speed, m/s
    "beta_c": 0.0,        # current direction, rad (from north, NED)
}


def make_params(**overrides):
    """The parameter dict: TABLE with overrides, plus derived quantities."""
    p = dict(TABLE)
    for k, v in overrides.items():
        if k not in p:
            raise KeyError("unknown parameter %r" % k)
        p[k] = v
    rho, L, diam = p["rho"], p["L"], p["diam"]
    a, b = L / 2.0, diam / 2.0
    r_g = np.array(p["r_bg"], float)
    r_b = np.array(p["r_bb"], float)

    # rigid body (prolate spheroid, uniform density)
    m = 4.0 / 3.0 * math.pi * rho * a * b * b
    Ix = 0.4 * m * b * b
    Iy = 0.2 * m * (a * a + b * b)
    Iz = Iy
    Ig = np.diag([Ix, Iy, Iz])
    S = _skew(r_g)
    MRB = np.zeros((6, 6))
    MRB[0:3, 0:3] = m * np.eye(3)
    MRB[0:3, 3:6] = -m * S
    MRB[3:6, 0:3] = m * S
    MRB[3:6, 3:6] = Ig - m * S @ S          # parallel-axis: I_o = I_g - m S(r)^2

    # added mass, Lamb's k-factors for a prolate spheroid
    e = math.sqrt(1.0 - (b / a) ** 2)
    L2 = 2.0 * math.atanh(e)                 # = ln((1+e)/(1-e))
    alpha0 = 2.0 * (1.0 - e * e) / e ** 3 * (0.5 * L2 - e)
    beta0 = 1.0 / (e * e) - (1.0 - e * e) / (2.0 * e ** 3) * L2
    k1 = alpha0 / (2.0 - alpha0)
    k2 = beta0 / (2.0 - beta0)
    kp = e ** 4 * (beta0 - alpha0) / (
        (2.0 - e * e) * (2.0 * e * e - (2.0 - e * e) * (beta0 - alpha0)))
    A = np.array([k1 * m, k2 * m, k2 * m, p["r44"] * Ix, kp * Iy, kp * Iy])

    M = MRB + np.diag(A)
    W = m * p["g"]
    Bu = W
    w_roll = math.sqrt(W * (r_g[2] - r_b[2]) / M[3, 3])
    w_pitch = math.sqrt(W * (r_g[2] - r_b[2]) / M[4, 4])
    D_lin = np.array([
        M[0, 0] / p["T_surge"],
        M[1, 1] / p["T_sway"],
        M[2, 2] / p["T_heave"],
        2.0 * p["zeta_roll"] * w_roll * M[3, 3],
        2.0 * p["zeta_pitch"] * w_pitch * M[4, 4],
        M[5, 5] / p["T_yaw"],
    ])

    S_ref = p["S_ratio"] * L * diam
    CD_0 = p["Cd_axial"] * math.pi * b * b / S_ref
    AR = diam * diam / S_ref
    CL_alpha = math.pi * AR / (1.0 + math.sqrt(1.0 + (AR / 2.0) ** 2))

    (x0h, y0h), (x1h, y1h) = p["hoerner_pts"]
    ratio = p["cf_B"] / (2.0 * p["cf_T"])
    if not (x0h <= ratio <= x1h):
        raise ValueError("Hoerner points do not bracket B/2T = %g" % ratio)
    Cd_2D = y0h + (ratio - x0h) * (y1h - y0h) / (x1h - x0h)
    n_s = int(p["cf_strips"])
    dx = L / n_s
    xs = -L / 2.0 + dx * np.arange(n_s + 1)

    p.update(
        a=a, b=b, r_g=r_g, r_b=r_b, m=m, Ix=Ix, Iy=Iy, Iz=Iz, MRB=MRB, A=A,
        M=M, Minv=np.linalg.inv(M), W=W, B=Bu, w_roll=w_roll, w_pitch=w_pitch,
        D_lin=D_lin, S_ref=S_ref, CD_0=CD_0, AR=AR, CL_alpha=CL_alpha,
        Cd_2D=Cd_2D, cf_x=xs, cf_dx=dx,
        A_r=p["fins_r"] * p["S_fin"], A_s=p["fins_s"] * p["S_fin"],
    )
    return p


def _skew(a):
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


# ---------------------------------------------------------------------------
# Model pieces
# ---------------------------------------------------------------------------
def kinematics(eta, nu):
    """eta_dot = J(eta) nu, zyx Euler angles (Fossen 2021 Eq. 2.18, 2.41)."""
    phi, th, psi = eta[3], eta[4], eta[5]
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(th), math.sin(th)
    cp, sp = math.cos(psi), math.sin(psi)
    u, v, w, pr, q, r = nu
    xd = cp * ct * u + (cp * st * sf - sp * cf) * v + (sp * sf + cp * cf * st) * w
    yd = sp * ct * u + (cp * cf + sf * st * sp) * v + (sp * st * cf - cp * sf) * w
    zd = -st * u + ct * sf * v + ct * cf * w
    tt = st / ct
    phid = pr + sf * tt * q + cf * tt * r
    thd = cf * q - sf * r
    psid = (sf * q + cf * r) / ct
    return np.array([xd, yd, zd, phid, thd, psid])


def coriolis_rb(nu, p):
    """C_RB(nu) nu from the kinetic energy (Fossen 2021 Theorem 3.2)."""
    n1, n2 = nu[0:3], nu[3:6]
    MRB = p["MRB"]
    h1 = MRB[0:3, 0:3] @ n1 + MRB[0:3, 3:6] @ n2     # dT/dnu1
    h2 = MRB[3:6, 0:3] @ n1 + MRB[3:6, 3:6] @ n2     # dT/dnu2
    return np.concatenate([np.cross(n2, h1), np.cross(n1, h1) + np.cross(n2, h2)])


def coriolis_added(nu, p):
    """C_A(nu) nu for diagonal M_A, with the terms the source removes
    (R:325-334: the surge terms, the Munk moments in pitch and yaw and the
    quadratic pitch terms) left out. Of the Kirchhoff products
    [nu2 x a1 ; nu1 x a1 + nu2 x a2], a1 = A[0:3] nu1, a2 = A[3:6] nu2, what
    remains is written out below."""
    u, v, w, pr, q, r = nu
    A11, A22, A33, A44, A55, A66 = p["A"]
    return np.array([
        0.0,
        -A33 * w * pr,
        A22 * v * pr,
        (A33 - A22) * v * w + (A66 - A55) * q * r,
        (A44 - A66) * pr * r,
        (A55 - A44) * pr * q,
    ])


def restoring(eta, p):
    """g(eta) for a submerged body (Fossen 2021 Eq. 4.6)."""
    W, B = p["W"], p["B"]
    rg, rb = p["r_g"], p["r_b"]
    phi, th = eta[3], eta[4]
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
    mx, my, mz = W * rg - B * rb
    return np.array([
        (W - B) * st,
        -(W - B) * ct * sf,
        -(W - B) * ct * cf,
        -my * ct * cf + mz * ct * sf,
        mz * st + mx * ct * cf,
        -mx * ct * sf - my * st,
    ])


def hull_lift_drag(nu_r, p):
    """Body lift and drag in the vertical plane at the angle of attack
    alpha = atan2(w_r, u_r), rotated from flow to body axes (G:236-338)."""
    alpha = math.atan2(nu_r[2], nu_r[0])
    Ur2 = nu_r[0] ** 2 + nu_r[1] ** 2 + nu_r[2] ** 2
    CL = p["CL_alpha"] * alpha
    CD = p["CD_0"] + CL * CL / (math.pi * p["oswald_e"] * p["AR"])
    qS = 0.5 * p["rho"] * Ur2 * p["S_ref"]
    FD, FL = qS * CD, qS * CL
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([-ca * FD + sa * FL, 0.0, -sa * FD - ca * FL, 0.0, 0.0, 0.0])


def cross_flow(nu_r, p):
    """Cross-flow drag in sway and yaw by strip theory (G:204-233)."""
    x = p["cf_x"]
    vloc = nu_r[1] + x * nu_r[5]
    f = -0.5 * p["rho"] * p["cf_T"] * p["Cd_2D"] * np.abs(vloc) * vloc * p["cf_dx"]
    return np.array([0.0, f.sum(), 0.0, 0.0, 0.0, (x * f).sum()])


def propeller(n_rpm, U, p):
    """Thrust (N) and torque (N m) from rpm, linear K_T(J), K_Q(J) (R:283-319).
    U is the vehicle's speed (the source uses the speed over ground, R:261, 288)."""
    D = p["D_prop"]
    n = n_rpm / 60.0
    rho = p["rho"]
    if n > 0.0:
        J_term = p["wake_1mw"] * U / D * abs(n) / p["Ja_max"]   # (Va/D)|n| / Ja_max
        T = rho * D ** 4 * (p["KT_0"] * abs(n) * n + (p["KT_max"] - p["KT_0"]) * J_term)
        Q = rho * D ** 5 * (p["KQ_0"] * abs(n) * n + (p["KQ_max"] - p["KQ_0"]) * J_term)
    else:
        T = rho * D ** 4 * p["KT_0"] * abs(n) * n
        Q = rho * D ** 5 * p["KQ_0"] * abs(n) * n
    return T, Q


def fins(delta_r, delta_s, nu_r, p):
    """Rudder and stern-plane forces: lift ~ delta, drag ~ delta^2, on the
    horizontal / vertical relative speed; zero at zero speed (R:358-370)."""
    q_h = 0.5 * p["rho"] * (nu_r[0] ** 2 + nu_r[1] ** 2)
    q_v = 0.5 * p["rho"] * (nu_r[0] ** 2 + nu_r[2] ** 2)
    kr = q_h * p["A_r"] * p["CL_delta_r"]
    ks = q_v * p["A_s"] * p["CL_delta_s"]
    Y = -kr * delta_r
    Z = -ks * delta_s
    X = -kr * delta_r * delta_r - ks * delta_s * delta_s
    return np.array([X, Y, Z, 0.0, -p["x_s"] * Z, p["x_r"] * Y])


def current_body(eta, nu, p):
    """Current in body axes and its time derivative (R:254-258): the source
    projects with the heading only."""
    ang = p["beta_c"] - eta[5]
    uc, vc = p["V_c"] * math.cos(ang), p["V_c"] * math.sin(ang)
    r = nu[5]
    return (np.array([uc, vc, 0.0, 0.0, 0.0, 0.0]),
            np.array([r * vc, -r * uc, 0.0, 0.0, 0.0, 0.0]))


def _limit(x, p):
    """Actuator states clipped to their amplitude limits (R:273-281)."""
    dm, nm = p["delta_max"], p["n_max"]
    return (min(max(x[12], -dm), dm), min(max(x[13], -dm), dm),
            min(max(x[14], -nm), nm))


def actuator_wrench(x, p):
    """The fins' and the propeller's wrench at the state x (actuator states
    clipped to their limits), on the relative velocity of x."""
    x = np.asarray(x, float)
    eta, nu = x[0:6], x[6:12]
    dr, ds, n = _limit(x, p)
    nu_c, _ = current_body(eta, nu, p)
    nu_r = nu - nu_c
    U = math.sqrt(nu[0] ** 2 + nu[1] ** 2 + nu[2] ** 2)
    T, Q = propeller(n, U, p)
    tau = fins(dr, ds, nu_r, p)
    tau[0] += (1.0 - p["t_prop"]) * T
    tau[3] += p["K_prop_scale"] * Q
    return tau


def body_acceleration(eta, nu, tau, p):
    """nu_dot under the actuator wrench tau: the hull's forces, Coriolis,
    damping and restoring terms at (eta, nu)."""
    nu_c, dnu_c = current_body(eta, nu, p)
    nu_r = nu - nu_c
    U_r = math.sqrt(nu_r[0] ** 2 + nu_r[1] ** 2 + nu_r[2] ** 2)
    D = p["D_lin"].copy()
    decay = math.exp(-p["lin_decay"] * U_r)
    D[0] *= decay
    D[1] *= decay
    rhs = (tau + hull_lift_drag(nu_r, p) + cross_flow(nu_r, p)
           - coriolis_rb(nu_r, p) - coriolis_added(nu_r, p) - D * nu_r
           - restoring(eta, p))
    return dnu_c + p["Minv"] @ rhs


def derivative(x, u, p):
    """xdot = f(x, u): the 15-state REMUS 100 ODE."""
    x = np.asarray(x, float)
    eta, nu = x[0:6], x[6:12]
    dr, ds, n = _limit(x, p)
    nu_dot = body_acceleration(eta, nu, actuator_wrench(x, p), p)

    rate = p["delta_rate_max"]
    dr_dot = min(max((u[0] - dr) / p["T_delta"], -rate), rate)
    ds_dot = min(max((u[1] - ds) / p["T_delta"], -rate), rate)
    n_dot = (u[2] - n) / p["T_n"]

    out = np.empty(15)
    out[0:6] = kinematics(eta, nu)
    out[6:12] = nu_dot
    out[12], out[13], out[14] = dr_dot, ds_dot, n_dot
    return out


def step_held(x, u, h, p):
    """One step of length h of a second scheme: the actuators' wrench taken
    at the step's start and held over it, RK4 on eta and nu under it (the
    hull's terms evaluated in every stage), then each actuator's exact
    first-order step toward its command clipped to its limit,
    x_c + (x - x_c) exp(-h / T) (no rate limit: the source has none)."""
    x = _project(x, p)
    tau = actuator_wrench(x, p)

    def f(y):
        return np.concatenate([kinematics(y[0:6], y[6:12]),
                               body_acceleration(y[0:6], y[6:12], tau, p)])

    y0 = x[0:12]
    k1 = f(y0)
    k2 = f(y0 + 0.5 * h * k1)
    k3 = f(y0 + 0.5 * h * k2)
    k4 = f(y0 + h * k3)
    out = np.empty(15)
    out[0:12] = y0 + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    dm, nm = p["delta_max"], p["n_max"]
    targets = (min(max(u[0], -dm), dm), min(max(u[1], -dm), dm),
               min(max(u[2], -nm), nm))
    for i, (tgt, T) in enumerate(zip(targets, (p["T_delta"], p["T_delta"], p["T_n"]))):
        out[12 + i] = tgt + (x[12 + i] - tgt) * math.exp(-h / T) if T > 0 else tgt
    return out


def _project(x, p):
    y = np.array(x, float)
    y[12], y[13], y[14] = _limit(y, p)
    return y


def step(x, u, h, p, method="source"):
    """One fixed step of length h. The actuator states are first clipped to
    their limits, as the source does before integrating them (R:273-281,
    R:391-395), so a state never drifts past a limit."""
    x = _project(x, p)
    if method == "source":
        f = derivative(x, u, p)
        y = x.copy()
        y[6:15] = x[6:15] + h * f[6:15]
        y[0:6] = x[0:6] + h * kinematics(x[0:6], y[6:12])
        return y
    if method == "euler":
        return x + h * derivative(x, u, p)
    if method == "held":
        return step_held(x, u, h, p)
    if method == "rk4":
        k1 = derivative(x, u, p)
        k2 = derivative(x + 0.5 * h * k1, u, p)
        k3 = derivative(x + 0.5 * h * k2, u, p)
        k4 = derivative(x + h * k3, u, p)
        return x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    raise ValueError("unknown method %r" % method)


# ---------------------------------------------------------------------------
# Equilibrium and cases
# ---------------------------------------------------------------------------
def steady_cruise(rpm, p, psi=0.0):
    """Straight, level cruise at constant rpm, fins at zero: u_r solves the
    surge balance, v = v_c, and the roll angle balances the propeller torque
    against the metacentric moment (K/10 = z_g W cos(theta) sin(phi))."""
    eta = np.array([0.0, 0.0, 0.0, 0.0, 0.0, psi])
    nu_c, _ = current_body(eta, np.zeros(6), p)

    def surge(u_r):
        nu = nu_c.copy()
        nu[0] += u_r
        x = np.concatenate([eta, nu, [0.0, 0.0, rpm]])
        return derivative(x, [0.0, 0.0, rpm], p)[6]

    lo, hi = 0.0, 10.0
    if surge(lo) <= 0.0:
        raise ValueError("no forward equilibrium at %g rpm" % rpm)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if surge(mid) > 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 4e-16 * hi:
            break
    nu = nu_c.copy()
    nu[0] += 0.5 * (lo + hi)
    U = math.sqrt(nu[0] ** 2 + nu[1] ** 2)
    _, Q = propeller(rpm, U, p)
    mz = p["W"] * p["r_g"][2] - p["B"] * p["r_b"][2]
    eta[3] = math.asin(p["K_prop_scale"] * Q / mz)
    return np.concatenate([eta, nu, [0.0, 0.0, rpm]])


CASES = ("rpm_step", "rudder_step", "stern_plane_step")
DEFAULTS = {
    # case: (duration s, default angle deg, default rpm)
    "rpm_step": (60.0, 0.0, 1525.0),
    "rudder_step": (60.0, 10.0, 1525.0),
    "stern_plane_step": (60.0, 5.0, 1525.0),
}


def case_setup(case, p, rpm=None, deg=None, t_step=5.0):
    """Initial state and input function of a case.
    rpm_step:         from rest, n_c = rpm (1525) from t = 0, fins 0.
    rudder_step:      steady cruise at rpm, delta_r_c = deg (+10) from t_step.
    stern_plane_step: steady cruise at rpm, delta_s_c = deg (+5) from t_step."""
    if case not in DEFAULTS:
        raise ValueError("case must be one of %s" % (CASES,))
    T, d0, n0 = DEFAULTS[case]
    rpm = n0 if rpm is None else float(rpm)
    deg = d0 if deg is None else float(deg)
    if case == "rpm_step":
        x0 = np.zeros(15)
        def inp(t):
            return np.array([0.0, 0.0, rpm])
        return T, x0, inp
    x0 = steady_cruise(rpm, p)
    idx = 0 if case == "rudder_step" else 1
    def inp(t):
        u = np.array([0.0, 0.0, rpm])
        if t >= t_step - 1e-9:      # from step index round(t_step / h) on
            u[idx] = deg * D2R
        return u
    return T, x0, inp


def simulate(case, h=0.02, p=None, method="source", duration=None, **kw):
    """Run a case at fixed step h; returns t (N+1), X (N+1, 15), U (N+1, 3)
    where U[k] is the command applied over [t_k, t_k + h]."""
    p = make_params() if p is None else p
    T, x0, inp = case_setup(case, p, **kw)
    if duration is not None:
        T = duration
    N = int(round(T / h))
    t = h * np.arange(N + 1)
    X = np.empty((N + 1, 15))
    U = np.empty((N + 1, 3))
    x = x0
    for k in range(N + 1):
        X[k] = x
        U[k] = inp(t[k])
        if k < N:
            x = step(x, U[k], h, p, method)
    return t, X, U


COLUMNS = ["t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q",
           "r", "delta_r", "delta_s", "n", "delta_r_c", "delta_s_c", "n_c"]


def write_csv(path, t, X, U, every=1):
    with open(path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(COLUMNS)
        for k in range(0, len(t), every):
            wr.writerow([repr(float(v)) for v in
                         np.concatenate([[t[k]], X[k], U[k]])])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", required=True, choices=CASES)
    ap.add_argument("--out", required=True, help="CSV file to write")
    ap.add_argument("--h", type=float, default=0.02, help="step, s (0.02 as main.py)")
    ap.add_argument("--dt-out", type=float, default=0.1, help="output interval, s")
    ap.add_argument("--method", default="source", choices=("source", "euler", "rk4", "held"))
    ap.add_argument("--rpm", type=float, default=None)
    ap.add_argument("--deg", type=float, default=None, help="fin step, deg")
    ap.add_argument("--t-step", type=float, default=5.0, help="fin step time, s")
    ap.add_argument("--duration", type=float, default=None, help="s")
    ap.add_argument("--current", type=float, default=0.0, help="current speed, m/s")
    ap.add_argument("--current-dir", type=float, default=0.0, help="current direction, deg")
    a = ap.parse_args(argv)
    every = int(round(a.dt_out / a.h))
    if every < 1 or abs(every * a.h - a.dt_out) > 1e-9 * a.dt_out:
        ap.error("--dt-out must be a whole multiple of --h")
    p = make_params(V_c=a.current, beta_c=a.current_dir * D2R)
    t, X, U = simulate(a.case, a.h, p, a.method, a.duration, rpm=a.rpm,
                       deg=a.deg, t_step=a.t_step)
    write_csv(a.out, t, X, U, every)
    print("%s: %d rows to %s; final u = %.6f m/s, psi = %.4f rad, z = %.4f m"
          % (a.case, len(range(0, len(t), every)), a.out, X[-1, 6], X[-1, 5], X[-1, 2]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
