//! The sliding-mode controller designed to a disturbance bound: its bound
//! against hand computations, and the sliding condition K_sw > |Δ| in
//! closed loop — a disturbance inside the bound drives the surface into
//! the boundary layer in the time the scalar reaching law predicts, one
//! outside it does not.

// The restoring bound is one product, computed the same way on both sides:
// compared exactly.
#![allow(clippy::float_cmp)]

use hmauv_control::{
    Controller, DisturbanceBound, Measurement, Reference, SlidingMode, SlidingModeGains,
};
use hmauv_model::{
    BodyVelocity, BodyWrench, EulerDynamics, EulerState, FixedStep, NedPose, NedPoseAccel,
    NedPoseRate, Vehicle,
};
use hmauv_model::{SpheroidSpec, from_spheroid};
use nalgebra::Vector6;

const ROLL: usize = 3;
const H_S: f64 = 0.001;
const T_C: f64 = 0.01;

fn vehicle() -> Vehicle {
    Vehicle::new(from_spheroid(&SpheroidSpec::hm_auv()).unwrap(), "<hm_auv>").unwrap()
}

fn at_rest() -> Reference {
    Reference {
        eta_d: NedPose(Vector6::zeros()),
        eta_d_dot: NedPoseRate(Vector6::zeros()),
        eta_d_ddot: NedPoseAccel(Vector6::zeros()),
    }
}

/// Flies the nominal vehicle plus the constant body wrench `d` (M ν̇ + n =
/// τ + d) at rest about a reference at rest, from a roll rate `p0_rad_s`,
/// under `gains`: RK4 at 1 kHz, the controller at 100 Hz (zero-order hold).
/// Returns the time of the first control instant at which the roll
/// surface is inside its boundary layer, if it gets there within
/// `t_max_s`.
fn reaching_time(
    gains: SlidingModeGains,
    d: BodyWrench,
    p0_rad_s: f64,
    t_max_s: f64,
) -> Option<f64> {
    let v = vehicle();
    let phi = gains.boundary_layer[ROLL];
    let mut c = SlidingMode::new(gains, v.clone()).unwrap();
    let mut nu0 = Vector6::zeros();
    nu0[ROLL] = p0_rad_s;
    let mut x = EulerState {
        eta: NedPose(Vector6::zeros()),
        nu: BodyVelocity(nu0),
    }
    .to_vector();
    let substeps = (T_C / H_S).round() as u64;
    let periods = (t_max_s / T_C).round() as u64;
    for k in 0..periods {
        let t = k as f64 * T_C;
        let s = EulerState::from_vector(&x);
        let tau = c
            .update(t, T_C, &at_rest(), &Measurement::from_euler(s.eta, s.nu))
            .unwrap();
        if c.last_surface()[ROLL].abs() <= phi {
            return Some(t);
        }
        let sys = EulerDynamics {
            vehicle: &v,
            tau: BodyWrench(tau.0 + d.0),
            current: None,
        };
        for j in 0..substeps {
            let ti = t + j as f64 * H_S;
            x = FixedStep::Rk4.step(&sys, ti, H_S, &x).unwrap();
        }
    }
    None
}

/// A roll-only bound of `bound_n_m` with the design's margin 1.25.
fn roll_gains(bound_n_m: f64) -> SlidingModeGains {
    let mut bound = [0.0; 6];
    bound[ROLL] = bound_n_m;
    SlidingModeGains::design_to_bound(&vehicle(), 2.0, 0.2, &bound, 1.25, 0.1, T_C)
}

#[test]
fn val_surface_reaches_the_layer_in_the_predicted_time() {
    // Outside the layer, with the model exact but for d, the roll surface
    // obeys m ṡ = −K_s s − K_sw sign(s) − d (m = m_44; the design has
    // K_s = λ m). Against the worst d = −D (s > 0) it reaches Φ at
    //   t* = (1/λ) ln((s₀ + c)/(Φ + c)),   c = (K_sw − D)/(λ m),
    // and s₀ = −p₀ (the reference is at rest and the attitude error zero).
    let bound = 2.0;
    let g = roll_gains(bound);
    let m = vehicle().mass_matrix()[(ROLL, ROLL)];
    let (k_sw, phi) = (g.k_switch[ROLL], g.boundary_layer[ROLL]);
    let s0 = 5.0;
    let mut d = BodyWrench::zeros();
    d.0[ROLL] = -bound;
    let c = (k_sw - bound) / (2.0 * m);
    let predicted = 0.5 * ((s0 + c) / (phi + c)).ln();
    let measured = reaching_time(g, d, -s0, 5.0).expect("reaches the layer");
    // The controller sees s only at its 10 ms instants, and holds τ over
    // the period while ṡ changes: the first instant inside the layer lies
    // within two periods after t* (and not before it, less one period of
    // the hold's lag).
    assert!(
        measured >= predicted - T_C && measured <= predicted + 2.0 * T_C,
        "reached at {measured} s, predicted {predicted} s"
    );
}

#[test]
fn val_sliding_condition_decides_whether_the_layer_is_reached() {
    // Without the linear term (K_s = 0) only the switching gain drives s:
    // m ṡ = −K_sw + D for s > 0, so with D < K_sw it reaches Φ at
    // t* = m (s₀ − Φ)/(K_sw − D), and with D > K_sw never.
    let bound = 2.0;
    let mut g = roll_gains(bound);
    g.k_s = [0.0; 6];
    let m = vehicle().mass_matrix()[(ROLL, ROLL)];
    let (k_sw, phi) = (g.k_switch[ROLL], g.boundary_layer[ROLL]);
    let s0 = 5.0;
    let mut inside = BodyWrench::zeros();
    inside.0[ROLL] = -bound;
    let predicted = m * (s0 - phi) / (k_sw - bound);
    let measured = reaching_time(g, inside, -s0, 5.0).expect("reaches the layer");
    assert!(
        measured >= predicted - T_C && measured <= predicted + 2.0 * T_C,
        "reached at {measured} s, predicted {predicted} s"
    );
    // A disturbance 20 % beyond the switching gain pushes s away for good.
    let mut outside = BodyWrench::zeros();
    outside.0[ROLL] = -1.2 * k_sw;
    assert_eq!(reaching_time(g, outside, -s0, 5.0), None);
}

#[test]
fn val_bound_matches_hand_computation() {
    let v = vehicle();
    let hs = v.hydrostatic();
    // At rest: only the restoring part, √2 δ (W + B) on each moment.
    let offsets = DisturbanceBound {
        cg_cb_offset_m: 0.005,
        coefficient_rel: 0.1,
    };
    let b = offsets.wrench_bound(&v, &[at_rest()]);
    let moment = 2f64.sqrt() * 0.005 * (hs.weight_n + hs.buoyancy_n);
    assert_eq!(b, [0.0, 0.0, 0.0, moment, moment, moment]);
    // Level surge at U: ν = (U, 0, …), ν̇ = 0. C_A(ν)ν's bound vanishes
    // (every product has a zero factor), so X gets r (d_lin U + d_quad U²)
    // and nothing else moves.
    let u = 0.7;
    let mut r = at_rest();
    r.eta_d_dot.0[0] = u;
    let coefficients = DisturbanceBound {
        cg_cb_offset_m: 0.0,
        coefficient_rel: 0.1,
    };
    let b = coefficients.wrench_bound(&v, &[r]);
    let dmp = v.damping();
    let x = 0.1 * (dmp.linear[0] * u + dmp.quadratic[0] * u * u);
    assert!((b[0] - x).abs() <= 1e-15 * x, "{} vs {x}", b[0]);
    assert_eq!(&b[1..], &[0.0; 5]);
    // Yaw rate r with the earth-fixed velocity (U, 0, 0): in the body,
    // ν = (U, 0, 0, 0, 0, r) and, as the body turns under a fixed velocity,
    // ν̇ = (0, −rU, 0, …). Y then collects the added-mass inertia
    // |A₂₂| r U and C_A's ν₂ × p₁ term r |A₁₁| U, each times r = 0.1.
    let rate = 0.4;
    let mut r2 = at_rest();
    r2.eta_d_dot.0[0] = u;
    r2.eta_d_dot.0[5] = rate;
    let b = coefficients.wrench_bound(&v, &[r2]);
    let (a11, a22) = (v.m_a()[(0, 0)].abs(), v.m_a()[(1, 1)].abs());
    let y = 0.1 * rate * u * (a11 + a22);
    assert!((b[1] - y).abs() <= 1e-12 * y, "{} vs {y}", b[1]);
    // The CG offset's inertial coupling (Fossen 2021 Eq. 3.44, 3.57), the
    // offsets alone. The same turn: ω = (0, 0, r), ω̇ = 0 and
    // v̇ + ω × v = (0, −rU, 0) + (0, rU, 0) = 0, so the forces get the
    // centripetal m δ r² on X and Y (|ω| ×̄ (|ω| ×̄ 1) = (r², r², 0)) and
    // the moments nothing beyond the restoring part.
    let offsets_only = DisturbanceBound {
        cg_cb_offset_m: 0.005,
        coefficient_rel: 0.0,
    };
    let m = v.params().rigid_body.mass_kg;
    let c = m * 0.005 * rate * rate;
    let b = offsets_only.wrench_bound(&v, &[r2]);
    for (i, want) in [c, c, 0.0, moment, moment, moment].into_iter().enumerate() {
        assert!(
            (b[i] - want).abs() <= 1e-12 * moment,
            "{i}: {} vs {want}",
            b[i]
        );
    }
    // A pure surge acceleration a from rest: v̇ + ω × v = (a, 0, 0), so
    // M and N get m δ a beyond the restoring part (|(a, 0, 0)| ×̄ 1 =
    // (0, a, a)), K and the forces nothing.
    let a = 0.3;
    let mut r3 = at_rest();
    r3.eta_d_ddot.0[0] = a;
    let b = offsets_only.wrench_bound(&v, &[r3]);
    let lever = m * 0.005 * a;
    let want = [0.0, 0.0, 0.0, moment, moment + lever, moment + lever];
    for i in 0..6 {
        assert!(
            (b[i] - want[i]).abs() <= 1e-12 * moment,
            "{i}: {} vs {}",
            b[i],
            want[i]
        );
    }
}
