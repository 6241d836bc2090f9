//! The pass/fail bounds of the report, each defined once: the tables, the
//! text, the figures and the sensitivity crossings read them from here.

/// The paper's claim 3: rotational NRMSE (by range of η_d, after the 10 s
/// transient) below 5 %.
pub const CLAIM_THRESHOLD: f64 = 0.05;

/// "Zero" translational deviation (claim 2): RMS below 1 cm (1 % of the
/// spiral's initial 1 m radius).
pub const ZERO_DEVIATION_M: f64 = 0.01;

/// A step of claim 1 counts as tracked when max |e| after 10 s is below
/// this fraction of it: the paper's own error bound.
pub const STEP_TOL: f64 = CLAIM_THRESHOLD;

/// Settling band of the position errors, m: a run has settled once every
/// position error stays within it (and the attitude angle within
/// [`SETTLING_BAND_RAD`]) to the end. 0.1 m is a tenth of the spiral's 1 m
/// starting radius.
pub const SETTLING_BAND_M: f64 = 0.1;

/// Settling band of the attitude angle (desired vs actual, geodesic), rad:
/// the claim's 5 % of the largest possible attitude error π (9°).
pub const SETTLING_BAND_RAD: f64 = CLAIM_THRESHOLD * std::f64::consts::PI;

/// The nonlinear MPC's targets (what it was built to), from rest on the
/// spiral: whole-run rotational NRMSE(range) at most 2 %.
pub const NMPC_WHOLE_ROT_NRMSE: f64 = 0.02;

/// The NMPC's rotational NRMSE(range) after the transient: at most 0.5 %.
pub const NMPC_LATE_ROT_NRMSE: f64 = 0.005;

/// The NMPC's largest translational RMS after the transient: at most 1 cm.
pub const NMPC_LATE_TRANS_RMS_M: f64 = 0.01;

/// The NMPC's whole-run RMS error of each DOF: at least this fraction below
/// the tuned PID's on the same run.
pub const NMPC_RMS_REDUCTION: f64 = 0.9;

/// The NMPC with the observer under ±10 % coefficients + 5 mm CG/CB: the
/// claim-3 pass rate at least 95 %.
pub const NMPC_OBSERVER_PASS_RATE: f64 = 0.95;

/// A claim's primary metric, declared here before any run: the one number
/// the report's summary judges the claim by, and why it is that one (the
/// summary prints both).
#[derive(Debug, Clone, Copy)]
pub struct Primary {
    /// The claim's number (1–5), as the summary prints it.
    pub claim: u8,
    /// The metric, in words.
    pub metric: &'static str,
    /// Its bound, where it has one.
    pub bound: Option<Bound>,
    /// A one-line justification.
    pub why: &'static str,
}

/// A primary metric's bound: the claim holds below it.
#[derive(Debug, Clone, Copy)]
pub enum Bound {
    /// A fraction (printed as a percentage).
    Fraction(f64),
    /// A length, m.
    Metres(f64),
}

/// The five claims' primary metrics.
pub const PRIMARY: [Primary; 5] = [
    Primary {
        claim: 1,
        metric: "the rank of B, and the largest error of a stepped DOF after the transient relative to its step",
        bound: Some(Bound::Fraction(STEP_TOL)),
        why: "six DOF are controllable only if B has full rank, and controlled only if each DOF follows a step",
    },
    Primary {
        claim: 2,
        metric: "the largest per-axis translational RMS error",
        bound: Some(Bound::Metres(ZERO_DEVIATION_M)),
        why: "\"zero\" needs a scale, set small against the spiral's starting radius",
    },
    Primary {
        claim: 3,
        metric: "the largest rotational RMS error over the range of η_d",
        bound: Some(Bound::Fraction(CLAIM_THRESHOLD)),
        why: "the paper names no metric; the range is the usual NRMSE denominator",
    },
    Primary {
        claim: 4,
        metric: "which of φ, θ, ψ has the largest RMS angle error",
        bound: None,
        why: "Fig. 6, which the claim reads, plots the angles themselves",
    },
    Primary {
        claim: 5,
        metric: "θ's RMS error with and without the Eq. 18 term (after the transient)",
        bound: None,
        why: "the claim compares the two allocations, everything else equal",
    },
];
