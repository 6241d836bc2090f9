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
