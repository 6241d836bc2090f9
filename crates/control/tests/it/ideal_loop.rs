//! Closed-loop tests against the model's own dynamics with ideal actuators
//! (the commanded wrench is applied directly, held over each control
//! period): RK4 at 1 kHz, control at 100 Hz unless stated.

// Per-DOF loops index several parallel arrays.
#![allow(clippy::needless_range_loop)]

use core::f64::consts::PI;

use hmauv_control::{
    AntiWindup, ControlError, Controller, DerivativeForm, Measurement, Pid, PidConfig,
    PidFeedforward, PidGains, PidLaw, PoleDesign, Reference, SlidingMode, SlidingModeGains,
};
use hmauv_model::wrap_angle;
use hmauv_model::{
    AttitudeQuat, BodyVelocity, EulerDynamics, EulerState, FixedStep, Jacobian, NedPose,
    NedPoseAccel, NedPoseRate, QuatDynamics, QuatState, Vehicle,
};
use hmauv_model::{SpheroidSpec, from_spheroid};
use nalgebra::Vector6;

fn vehicle() -> Vehicle {
    Vehicle::new(
        from_spheroid(&SpheroidSpec::hm_auv()).unwrap(),
        "<spheroid>",
    )
    .unwrap()
}

/// The same hull with M_RB and M_A scaled by `factor` (mass, inertia and
/// added-mass derivatives; buoyancy stays neutral, damping unchanged).
fn vehicle_mass_scaled(factor: f64) -> Vehicle {
    let mut p = from_spheroid(&SpheroidSpec::hm_auv()).unwrap();
    p.rigid_body.mass_kg *= factor;
    let i = &mut p.rigid_body.inertia_kg_m2;
    i.ixx *= factor;
    i.iyy *= factor;
    i.izz *= factor;
    for row in p.added_mass.derivatives.iter_mut() {
        for d in row.iter_mut() {
            *d *= factor;
        }
    }
    Vehicle::new(p, "<scaled>").unwrap()
}

/// Paper Eq. 22, the logarithmic spiral, with its analytic derivatives
/// (f = e^{kt} cos ωt: f' = e^{kt}(k cos − ω sin), f'' = e^{kt}((k²−ω²) cos − 2kω sin)).
fn spiral(omega: f64) -> impl Fn(f64) -> Reference {
    move |t: f64| {
        let k = -0.01;
        let a = (k * t).exp();
        let (s, c) = (omega * t).sin_cos();
        let w = omega;
        let eta = Vector6::new(a * c, a * s, 0.25 * t, PI * s, PI / 3.0 * c, 0.25 * t);
        let eta_dot = Vector6::new(
            a * (k * c - w * s),
            a * (k * s + w * c),
            0.25,
            PI * w * c,
            -PI / 3.0 * w * s,
            0.25,
        );
        let eta_ddot = Vector6::new(
            a * ((k * k - w * w) * c - 2.0 * k * w * s),
            a * ((k * k - w * w) * s + 2.0 * k * w * c),
            0.0,
            -PI * w * w * s,
            -PI / 3.0 * w * w * c,
            0.0,
        );
        Reference {
            eta_d: NedPose(eta),
            eta_d_dot: NedPoseRate(eta_dot),
            eta_d_ddot: NedPoseAccel(eta_ddot),
        }
    }
}

#[derive(Debug)]
struct Stats {
    /// max |e_i| over the window, angles wrapped.
    max_abs: [f64; 6],
    /// RMS of e_i over the window.
    rms: [f64; 6],
    /// max rotation angle between desired and actual attitude, rad.
    max_att_angle: f64,
}

fn att_angle(reference: &Reference, q: &AttitudeQuat) -> f64 {
    let qd = AttitudeQuat::from_euler(&reference.eta_d.attitude());
    let qe = q.quaternion().conjugate() * qd.quaternion();
    let v = (qe.i * qe.i + qe.j * qe.j + qe.k * qe.k).sqrt();
    2.0 * v.atan2(qe.w.abs())
}

/// How long and how finely [`run`] flies.
#[derive(Clone, Copy)]
struct Timing {
    /// Simulated time, s.
    end_s: f64,
    /// Control period, s.
    period_s: f64,
    /// RK4 steps per control period.
    substeps: u32,
    /// Errors are sampled at every control instant with t ≥ this, s.
    from_s: f64,
    /// Integrate the quaternion state (else the Euler-angle state).
    quaternion: bool,
}

/// Runs the loop; errors are sampled at every control instant with t ≥
/// `timing.from_s` (before the update).
fn run(
    plant: &Vehicle,
    ctrl: &mut dyn Controller,
    traj: &dyn Fn(f64) -> Reference,
    init: EulerState,
    timing: &Timing,
) -> Result<Stats, ControlError> {
    let Timing {
        end_s: t_end,
        period_s: dt_ctrl,
        substeps: sub,
        from_s: t_from,
        quaternion: quat,
    } = *timing;
    let h = dt_ctrl / f64::from(sub);
    let n = (t_end / dt_ctrl).round() as u64;
    let mut xe = init.to_vector();
    let mut xq = QuatState::from_euler(&init).to_vector();
    let mut max_abs = [0.0_f64; 6];
    let mut sum_sq = [0.0_f64; 6];
    let mut count = 0_u64;
    let mut max_att_angle = 0.0_f64;
    for k in 0..=n {
        let t = k as f64 * dt_ctrl;
        let (meas, q) = if quat {
            let s = QuatState::from_vector(&xq);
            (
                Measurement::from_quaternion(s.position_ned_m, s.attitude, s.nu),
                s.attitude,
            )
        } else {
            let s = EulerState::from_vector(&xe);
            (
                Measurement::from_euler(s.eta, s.nu),
                AttitudeQuat::from_euler(&s.eta.attitude()),
            )
        };
        let r = traj(t);
        if t >= t_from - 1e-9 {
            let mut e = r.eta_d.0 - meas.eta().0;
            for i in 3..6 {
                e[i] = wrap_angle(e[i]);
            }
            for i in 0..6 {
                max_abs[i] = max_abs[i].max(e[i].abs());
                sum_sq[i] += e[i] * e[i];
            }
            count += 1;
            max_att_angle = max_att_angle.max(att_angle(&r, &q));
        }
        if k == n {
            break;
        }
        let tau = ctrl.update(t, dt_ctrl, &r, &meas)?;
        for j in 0..sub {
            let tj = t + f64::from(j) * h;
            if quat {
                let sys = QuatDynamics {
                    vehicle: plant,
                    tau,
                    current: None,
                };
                xq = FixedStep::Rk4.step(&sys, tj, h, &xq).unwrap();
            } else {
                let sys = EulerDynamics {
                    vehicle: plant,
                    tau,
                    current: None,
                };
                xe = FixedStep::Rk4.step(&sys, tj, h, &xe).unwrap();
            }
        }
    }
    let rms = core::array::from_fn(|i| (sum_sq[i] / count as f64).sqrt());
    Ok(Stats {
        max_abs,
        rms,
        max_att_angle,
    })
}

/// Starts exactly on the reference: η(0) = η_d(0), ν(0) = J⁻¹η̇_d(0).
fn on_reference(r: &Reference) -> EulerState {
    let j = Jacobian::new(&r.eta_d.attitude()).unwrap();
    EulerState {
        eta: r.eta_d,
        nu: j.body_velocity(&r.eta_d_dot),
    }
}

fn pid_gains(v: &Vehicle) -> PidGains {
    PidGains::pole_placement(v, &PoleDesign::uniform(2.0, 1.0, 5.0)).unwrap()
}

fn pid(v: &Vehicle) -> Pid {
    Pid::new(PidConfig {
        gains: pid_gains(v),
        derivative: DerivativeForm::Tracking,
        law: PidLaw::Corrected,
        anti_windup: AntiWindup::None,
    })
    .unwrap()
}

#[test]
fn val_pid_feedforward_tracks_spiral_with_perfect_model() {
    let v = vehicle();
    for (omega, label) in [(PI / 10.0, "pi/10"), (PI / 16.0, "pi/16")] {
        let traj = spiral(omega);
        let init = on_reference(&traj(0.0));
        for (dt_ctrl, sub) in [(0.01, 10), (0.001, 1)] {
            let mut ff = PidFeedforward::new(pid(&v), v.clone());
            let s = run(
                &v,
                &mut ff,
                &traj,
                init,
                &Timing {
                    end_s: 80.0,
                    period_s: dt_ctrl,
                    substeps: sub,
                    from_s: 0.0,
                    quaternion: false,
                },
            )
            .unwrap();
            eprintln!("PID+FF spiral ω={label} control {dt_ctrl} s: {s:?}");
            // Bound: with a perfect model the only error source is the
            // zero-order hold of τ over a control period (and RK4, O(h⁴)):
            // the error scales with the control period. Measured worst DOF
            // (ω = π/10): 100 Hz 4.7e-4 m (x), 5.4e-4 rad (φ); 1 kHz
            // 4.7e-5 m, 5.4e-5 rad (exactly 10× smaller, confirming that the
            // feedforward cancels the model and only the hold is left);
            // ω = π/16 is 2–4× smaller. Asserted at 1e-3 (m, rad) × dt/10 ms:
            // a margin of ~2×.
            let bound = 1e-3 * dt_ctrl / 0.01;
            for i in 0..6 {
                assert!(s.max_abs[i] < bound, "{label} {dt_ctrl}: DOF {i}: {s:?}");
            }
        }
    }
}

#[test]
fn val_pid_alone_lags_on_spiral() {
    // For comparison: the same PID without feedforward, same gains.
    let v = vehicle();
    let traj = spiral(PI / 10.0);
    let init = on_reference(&traj(0.0));
    let mut p = pid(&v);
    let s = run(
        &v,
        &mut p,
        &traj,
        init,
        &Timing {
            end_s: 80.0,
            period_s: 0.01,
            substeps: 10,
            from_s: 0.0,
            quaternion: false,
        },
    )
    .unwrap();
    eprintln!("PID alone spiral ω=π/10: {s:?}");
    let mut ff = PidFeedforward::new(pid(&v), v.clone());
    let f = run(
        &v,
        &mut ff,
        &traj,
        init,
        &Timing {
            end_s: 80.0,
            period_s: 0.01,
            substeps: 10,
            from_s: 0.0,
            quaternion: false,
        },
    )
    .unwrap();
    // Feedforward removes the trajectory-driven error: at least 10× smaller
    // in every DOF.
    for i in 0..6 {
        assert!(
            f.max_abs[i] * 10.0 < s.max_abs[i],
            "DOF {i}: {f:?} vs {s:?}"
        );
    }
}

#[test]
fn val_pid_feedforward_converges_from_offset() {
    let v = vehicle();
    let traj = spiral(PI / 10.0);
    let mut init = on_reference(&traj(0.0));
    init.eta.0 += Vector6::new(0.5, -0.5, 0.3, 0.3, -0.2, 0.4);
    let mut ff = PidFeedforward::new(pid(&v), v.clone());
    // Design poles at −2, −2, −0.4: after 30 s the initial offset has
    // decayed by e^{−0.4·30} ≈ 6e-6 (× polynomial factors).
    let s = run(
        &v,
        &mut ff,
        &traj,
        init,
        &Timing {
            end_s: 80.0,
            period_s: 0.01,
            substeps: 10,
            from_s: 30.0,
            quaternion: false,
        },
    )
    .unwrap();
    eprintln!("PID+FF from offset, t ≥ 30 s: {s:?}");
    for i in 0..6 {
        assert!(s.max_abs[i] < 2e-3, "DOF {i}: {s:?}");
    }
}

fn smc_gains(v: &Vehicle) -> SlidingModeGains {
    SlidingModeGains::design(v, 1.0, 0.5, 0.1)
}

#[test]
fn val_sliding_mode_converges_from_offset() {
    let v = vehicle();
    let traj = spiral(PI / 10.0);
    let mut init = on_reference(&traj(0.0));
    init.eta.0 += Vector6::new(0.5, -0.5, 0.3, 0.3, -0.2, 0.4);
    let mut smc = SlidingMode::new(smc_gains(&v), v.clone()).unwrap();
    let early = run(
        &v,
        &mut smc,
        &traj,
        init,
        &Timing {
            end_s: 2.0,
            period_s: 0.01,
            substeps: 10,
            from_s: 0.0,
            quaternion: true,
        },
    )
    .unwrap();
    smc.reset();
    let s = run(
        &v,
        &mut smc,
        &traj,
        init,
        &Timing {
            end_s: 80.0,
            period_s: 0.01,
            substeps: 10,
            from_s: 30.0,
            quaternion: true,
        },
    )
    .unwrap();
    eprintln!("SMC from offset, perfect model, t ≥ 30 s: {s:?}");
    // The offset (0.5 m, 0.4 rad) is gone: s → 0 at rate ≥ λ = 1 and e
    // then decays at λ; after 30 s the ZOH residual remains. Measured
    // worst: 2.5e-4 m (x), 5.7e-4 rad (ψ); asserted at 1e-3 (~2×).
    assert!(early.max_abs[0] > 0.4);
    for i in 0..6 {
        assert!(s.max_abs[i] < 1e-3, "DOF {i}: {s:?}");
    }
}

#[test]
fn val_sliding_mode_robust_to_mass_mismatch() {
    // The controller's M is 20 % too large, then 20 % too small; the plant
    // is the nominal vehicle.
    let plant = vehicle();
    let traj = spiral(PI / 10.0);
    let mut init = on_reference(&traj(0.0));
    init.eta.0 += Vector6::new(0.5, -0.5, 0.3, 0.3, -0.2, 0.4);
    for factor in [1.2, 0.8] {
        let model = vehicle_mass_scaled(factor);
        let mut smc = SlidingMode::new(smc_gains(&model), model).unwrap();
        let s = run(
            &plant,
            &mut smc,
            &traj,
            init,
            &Timing {
                end_s: 80.0,
                period_s: 0.01,
                substeps: 10,
                from_s: 30.0,
                quaternion: true,
            },
        )
        .unwrap();
        eprintln!("SMC, controller M × {factor}, t ≥ 30 s: {s:?}");
        // Inside the boundary layer the model error Δ ≈ 0.2 M ν̇_r is
        // rejected by the linear gain K_s + K_sw/Φ = (λ + a/Φ) m = 6 m:
        // |s| ≲ 0.2 |ν̇_r| / 6 ≈ 0.01, |e| ≲ |s|/λ ≈ 0.01. Measured worst
        // (×0.8): 5.6e-3 m (y), 2.9e-2 rad (φ), attitude angle 2.1e-2 rad;
        // ×1.2: 3.7e-3 m, 1.8e-2 rad. Asserted at 1e-2 m and 6e-2 rad (~2×).
        for i in 0..3 {
            assert!(s.max_abs[i] < 1e-2, "factor {factor}, DOF {i}: {s:?}");
        }
        for i in 3..6 {
            assert!(s.max_abs[i] < 6e-2, "factor {factor}, DOF {i}: {s:?}");
        }
        assert!(s.max_att_angle < 6e-2, "{s:?}");
    }
}

/// A vertical loop: the vehicle pitches through a full turn (θ_d = ωt
/// passes ±90°) while flying a circle in the x–z plane.
fn pitch_loop(t: f64) -> Reference {
    let w = 2.0 * PI / 20.0;
    let rad = 2.0;
    let (s, c) = (w * t).sin_cos();
    Reference {
        // nose-up pitch θ > 0 climbs, i.e. z decreases (NED down).
        eta_d: NedPose(Vector6::new(
            rad * s,
            0.0,
            -rad * (1.0 - c),
            0.0,
            w * t,
            0.0,
        )),
        eta_d_dot: NedPoseRate(Vector6::new(rad * w * c, 0.0, -rad * w * s, 0.0, w, 0.0)),
        eta_d_ddot: NedPoseAccel(Vector6::new(
            -rad * w * w * s,
            0.0,
            -rad * w * w * c,
            0.0,
            0.0,
            0.0,
        )),
    }
}

#[test]
fn val_sliding_mode_follows_loop_through_vertical() {
    let v = vehicle();
    let w = 2.0 * PI / 20.0;
    let on_ref = EulerState {
        eta: pitch_loop(0.0).eta_d,
        nu: BodyVelocity(Vector6::new(2.0 * w, 0.0, 0.0, 0.0, w, 0.0)),
    };
    let mut smc = SlidingMode::new(smc_gains(&v), v.clone()).unwrap();
    // On the reference: the loop is a steady motion (constant u and q in
    // the body frame), so the held wrench is exact and only rounding is left.
    let s = run(
        &v,
        &mut smc,
        &pitch_loop,
        on_ref,
        &Timing {
            end_s: 40.0,
            period_s: 0.01,
            substeps: 10,
            from_s: 0.0,
            quaternion: true,
        },
    )
    .unwrap();
    eprintln!("SMC pitch loop from the reference: {s:?}");
    assert!(s.max_att_angle < 1e-9, "{s:?}");
    // From an offset (0.3 m, 0.2–0.3 rad in all three axes): converged
    // through the vertical passes at t = 15, 25, 35 s (θ_d = π/2 + kπ).
    let mut init = on_ref;
    init.eta.0 += Vector6::new(0.3, -0.3, 0.3, 0.3, -0.2, 0.25);
    smc.reset();
    let s = run(
        &v,
        &mut smc,
        &pitch_loop,
        init,
        &Timing {
            end_s: 40.0,
            period_s: 0.01,
            substeps: 10,
            from_s: 15.0,
            quaternion: true,
        },
    )
    .unwrap();
    eprintln!("SMC pitch loop from an offset, t ≥ 15 s: {s:?}");
    // Measured ~1e-6; the offset decays at λ = 1/s (e^{-15} ≈ 3e-7).
    assert!(s.max_att_angle < 1e-4, "{s:?}");
    for i in 0..3 {
        assert!(s.max_abs[i] < 1e-4, "DOF {i}: {s:?}");
    }
    // The Euler-angle PID+FF cannot follow it: it either stops at the
    // singularity or loses the attitude when the measured Euler angles flip
    // (φ, θ, ψ) → (π + φ, π − θ, π + ψ) past θ = 90°.
    let mut ff = PidFeedforward::new(pid(&v), v.clone());
    match run(
        &v,
        &mut ff,
        &pitch_loop,
        on_ref,
        &Timing {
            end_s: 40.0,
            period_s: 0.01,
            substeps: 10,
            from_s: 0.0,
            quaternion: true,
        },
    ) {
        Err(ControlError::Singularity { t_s, .. }) => {
            eprintln!("PID+FF on the loop: singular at t = {t_s} s");
        }
        Err(other) => panic!("{other}"),
        Ok(s) => {
            eprintln!("PID+FF on the loop: {s:?}");
            assert!(s.max_att_angle > 0.5, "{s:?}");
        }
    }
}

#[test]
fn regress_controllers_bit_identical_after_reset() {
    let v = vehicle();
    let traj = spiral(PI / 10.0);
    let mut init = on_reference(&traj(0.0));
    init.eta.0 += Vector6::new(0.1, 0.0, 0.0, 0.0, 0.1, 0.0);
    let mut ctrls: Vec<Box<dyn Controller>> = vec![
        Box::new(pid(&v)),
        Box::new(PidFeedforward::new(pid(&v), v.clone())),
        Box::new(SlidingMode::new(smc_gains(&v), v.clone()).unwrap()),
    ];
    for c in ctrls.iter_mut() {
        let a = run(
            &v,
            c.as_mut(),
            &traj,
            init,
            &Timing {
                end_s: 5.0,
                period_s: 0.01,
                substeps: 10,
                from_s: 0.0,
                quaternion: false,
            },
        )
        .unwrap();
        c.reset();
        let b = run(
            &v,
            c.as_mut(),
            &traj,
            init,
            &Timing {
                end_s: 5.0,
                period_s: 0.01,
                substeps: 10,
                from_s: 0.0,
                quaternion: false,
            },
        )
        .unwrap();
        let bits = |s: &Stats| -> Vec<u64> {
            s.max_abs
                .iter()
                .chain(&s.rms)
                .map(|x| x.to_bits())
                .collect()
        };
        assert_eq!(bits(&a), bits(&b), "{}", c.name());
    }
}
