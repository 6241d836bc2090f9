//! Open-loop measurements of the errata: energy drift of the printed C_RB
//! (Eq. 10) and of explicit Euler (Eq. 21), the swapped J₁/J₂ labels
//! (Eq. 4/6), allocation residuals (Eq. 17–20) and B's rank (claim 1).

use std::path::Path;

use hmauv_alloc::{
    AllocError, Allocator, AsPublished, Constrained, Exact, Layout, PaperCorrected, ResidualStats,
    residual_stats,
};
use hmauv_model::{
    BodyVelocity, BodyWrench, CoriolisModel, EulerState, EulerZyx, FixedStep, Jacobian, NedPose,
    ParamError, QuatDynamics, Vehicle, VehicleParams,
};
use hmauv_model::{DynamicsError, QuatState};
use hmauv_model::{euler_rate_from_body_rate, rotation_ned_from_body};
use hmauv_random::WrenchBox;
use hmauv_scenarios::{Trajectory, TrajectorySpec};
use nalgebra::{Vector3, Vector6};

use crate::runs::VEHICLE;

/// Why an open-loop check could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckError {
    /// The vehicle file could not be read or the vehicle built.
    #[error(transparent)]
    Vehicle(#[from] ParamError),
    /// The open-loop integration failed.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// An allocator could not be built or refused a wrench.
    #[error(transparent)]
    Alloc(#[from] AllocError),
}

/// Initial body velocity of the energy test: [u v w p q r] in m/s, rad/s
/// (every DOF moving, so every block of C(ν) is exercised).
pub const ENERGY_NU0: [f64; 6] = [0.5, 0.2, 0.1, 0.3, 0.2, 0.4];
/// Duration of the energy test, s.
pub const ENERGY_DURATION_S: f64 = 10.0;
/// Step of the energy test, s.
pub const ENERGY_STEP_S: f64 = 0.001;

/// Relative kinetic-energy change (T(10 s) − T(0))/T(0) of the undamped,
/// unforced vehicle (damping set to zero, τ = 0; T = ½νᵀMν is then a
/// constant of the exact motion because C(ν) is skew-symmetric, Fossen 2021
/// §6.5), for each model and integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyDrift {
    /// Skew-symmetric C_RB, RK4.
    pub correct_rk4: f64,
    /// Printed Eq. 10 C_RB, RK4.
    pub eq10_rk4: f64,
    /// Skew-symmetric C_RB, explicit Euler (the scheme of Eq. 21).
    pub correct_euler: f64,
    /// Printed Eq. 10 C_RB, explicit Euler.
    pub eq10_euler: f64,
}

fn undamped(root: &Path) -> Result<VehicleParams, CheckError> {
    let path = root.join(VEHICLE);
    let mut p = VehicleParams::load(&path)?;
    p.damping.linear = [0.0; 6];
    p.damping.quadratic = [0.0; 6];
    Ok(p)
}

fn drift(
    params: &VehicleParams,
    model: CoriolisModel,
    scheme: FixedStep,
) -> Result<f64, CheckError> {
    let vehicle =
        Vehicle::new(params.clone(), &format!("{VEHICLE} (damping zeroed)"))?.with_coriolis(model);
    let nu0 = BodyVelocity(Vector6::from_column_slice(&ENERGY_NU0));
    let x0 = QuatState::from_euler(&EulerState {
        eta: NedPose(Vector6::zeros()),
        nu: nu0,
    })
    .to_vector();
    let sys = QuatDynamics {
        vehicle: &vehicle,
        tau: BodyWrench::zeros(),
        current: None,
    };
    let n = (ENERGY_DURATION_S / ENERGY_STEP_S).round() as u64;
    let x = scheme.integrate(&sys, 0.0, ENERGY_STEP_S, n, &x0)?;
    let nu1 = QuatState::from_vector(&x).nu;
    let t0 = vehicle.kinetic_energy_j(&nu0);
    Ok((vehicle.kinetic_energy_j(&nu1) - t0) / t0)
}

/// The energy test (see [`EnergyDrift`]).
pub fn energy_drift(root: &Path) -> Result<EnergyDrift, CheckError> {
    let p = undamped(root)?;
    Ok(EnergyDrift {
        correct_rk4: drift(&p, CoriolisModel::SkewSymmetric, FixedStep::Rk4)?,
        eq10_rk4: drift(&p, CoriolisModel::AsPublishedEq10, FixedStep::Rk4)?,
        correct_euler: drift(&p, CoriolisModel::SkewSymmetric, FixedStep::Euler)?,
        eq10_euler: drift(&p, CoriolisModel::AsPublishedEq10, FixedStep::Euler)?,
    })
}

/// Eq. 4/6 labels: J₁ (the paper's name for Eq. 6, T(Θ)) applied to the
/// linear velocity instead of R(Θ). Mean and max over the spiral's desired
/// motion (t = 0, 0.1, …, 80 s) of ‖T(Θ_d) v_d − R(Θ_d) v_d‖ / ‖R(Θ_d) v_d‖,
/// v_d the desired body linear velocity. Samples where T(Θ_d) is singular
/// are counted separately.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelSwap {
    /// Mean relative error of the position rate.
    pub mean: f64,
    /// Max relative error.
    pub max: f64,
    /// Samples used.
    pub samples: usize,
    /// Samples with θ_d at the singularity (none expected: |θ_d| ≤ π/3).
    pub singular: usize,
}

/// See [`LabelSwap`].
pub fn label_swap(spiral: &TrajectorySpec) -> LabelSwap {
    let (mut sum, mut max, mut n, mut singular) = (0.0, 0.0_f64, 0, 0);
    for k in 0..=800 {
        let r = spiral.reference(k as f64 * 0.1);
        let att: EulerZyx = r.eta_d.attitude();
        let Ok(j) = Jacobian::new(&att) else {
            singular += 1;
            continue;
        };
        let nu = j.body_velocity(&r.eta_d_dot);
        let v = Vector3::new(nu.0[0], nu.0[1], nu.0[2]);
        let Ok(t) = euler_rate_from_body_rate(&att) else {
            singular += 1;
            continue;
        };
        let right = rotation_ned_from_body(&att).matrix() * v;
        let e = (t * v - right).norm() / right.norm();
        sum += e;
        max = max.max(e);
        n += 1;
    }
    LabelSwap {
        mean: sum / n.max(1) as f64,
        max,
        samples: n,
        singular,
    }
}

/// Seed of the allocation statistics.
pub const ALLOC_SEED: u64 = 5;
/// Wrenches drawn.
pub const ALLOC_SAMPLES: usize = 20_000;

/// The box of wrenches the allocation statistics draw from, sized to the
/// vehicle: forces up to one thruster's largest thrust, moments up to that
/// thrust on the side thrusters' roll arm (half their lateral separation).
pub fn alloc_box(layout: &Layout) -> WrenchBox {
    let t = layout.thrusters();
    let thrust = t
        .iter()
        .map(|s| s.thrust_max_n().max(-s.thrust_min_n()))
        .fold(0.0, f64::max);
    let arm = 0.5 * (t[0].position_m()[1] - t[1].position_m()[1]).abs();
    WrenchBox([
        thrust,
        thrust,
        thrust,
        thrust * arm,
        thrust * arm,
        thrust * arm,
    ])
}

/// Residual statistics of every allocator over [`alloc_box`].
pub fn alloc_stats(layout: &Layout) -> Result<Vec<(&'static str, ResidualStats)>, CheckError> {
    let wrenches = alloc_box(layout);
    let mut out = Vec::new();
    let mut list: Vec<(&'static str, Box<dyn Allocator>)> = vec![
        ("as_published", Box::new(AsPublished::new(layout)?)),
        (
            "as_published_without_eq18",
            Box::new(AsPublished::new(layout)?.with_eq18(false)),
        ),
        ("paper_corrected", Box::new(PaperCorrected::new(layout)?)),
        (
            "paper_corrected_without_eq18",
            Box::new(PaperCorrected::new(layout)?.with_eq18(false)),
        ),
        ("exact", Box::new(Exact::new(layout.clone())?)),
        (
            "constrained",
            Box::new(Constrained::new(layout.clone(), 0.01)?),
        ),
    ];
    for (name, a) in list.iter_mut() {
        let s = residual_stats(a.as_mut(), wrenches.samples(ALLOC_SEED, ALLOC_SAMPLES))?;
        out.push((*name, s));
    }
    Ok(out)
}

/// B's numerical rank (singular values above 1e-12·σ_max), cond₂(B) and
/// det B.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controllability {
    /// Rank of the 6×6 B.
    pub rank: usize,
    /// σ_max/σ_min.
    pub cond: f64,
    /// det B.
    pub det: f64,
    /// Smallest singular value.
    pub sigma_min: f64,
}

/// See [`Controllability`].
pub fn controllability(layout: &Layout) -> Controllability {
    let b = layout.b6().expect("the paper's layout has a 6×6 B");
    let sv = b.singular_values();
    let smax = sv.max();
    let smin = sv.min();
    Controllability {
        rank: sv.iter().filter(|s| **s > 1e-12 * smax).count(),
        cond: if smin > 0.0 {
            smax / smin
        } else {
            f64::INFINITY
        },
        det: b.lu().determinant(),
        sigma_min: smin,
    }
}
