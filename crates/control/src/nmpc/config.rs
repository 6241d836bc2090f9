//! The NMPC's settings ([`NmpcConfig`]), their checks, and why an NMPC
//! could not be built ([`NmpcError`]).

/// The NMPC's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NmpcConfig {
    /// Horizon, s (a whole number of stages).
    pub horizon_s: f64,
    /// Stage length T_s, s (inputs piecewise constant over a stage).
    pub stage_s: f64,
    /// Integration steps per stage.
    pub substeps: usize,
    /// Tracking weights q_η per DOF (x y z φ θ ψ).
    pub eta_weight: [f64; 6],
    /// Tracking weights q_ν per DOF (u v w p q r).
    pub nu_weight: [f64; 6],
    /// r_f on the change of the scaled thrust command between stages.
    pub thrust_rate_weight: f64,
    /// r_ω on the scaled tilt rate.
    pub tilt_rate_weight: f64,
    /// Multiplier of the last stage's tracking weights.
    pub terminal_factor: f64,
    /// PANOC's iteration limit per solve.
    pub max_iterations: usize,
    /// PANOC's tolerance on the fixed-point residual.
    pub tolerance: f64,
    /// L-BFGS memory.
    pub lbfgs_memory: usize,
}

impl Default for NmpcConfig {
    fn default() -> Self {
        Self {
            horizon_s: 1.0,
            stage_s: 0.1,
            substeps: 2,
            eta_weight: [4000.0, 4000.0, 4000.0, 400.0, 400.0, 400.0],
            nu_weight: [10.0, 10.0, 10.0, 10.0, 10.0, 10.0],
            thrust_rate_weight: 0.01,
            tilt_rate_weight: 0.01,
            terminal_factor: 1.0,
            max_iterations: 60,
            tolerance: 1e-5,
            lbfgs_memory: 20,
        }
    }
}

/// Why an NMPC could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NmpcError {
    /// A setting is out of range.
    #[error("nmpc: {field} {message}")]
    Config {
        /// Which setting.
        field: &'static str,
        /// Which bound it broke, with the value.
        message: String,
    },
    /// The vehicle or thrusters are of a kind the prediction does not cover.
    #[error("nmpc: {0}")]
    Unsupported(&'static str),
    /// The thruster description does not hold together (count, B's shape).
    #[error("nmpc: thrusters: {0}")]
    Thrusters(String),
    /// One thruster is of a kind the prediction does not cover (`field`
    /// names it where it was described, e.g. a vehicle file's table).
    #[error("nmpc: {field}: {message}")]
    Thruster {
        /// The thruster's field.
        field: String,
        /// Why.
        message: &'static str,
    },
}

fn config_error(field: &'static str, message: String) -> NmpcError {
    NmpcError::Config { field, message }
}

impl NmpcConfig {
    /// Checks every setting and returns the stages in the horizon
    /// (horizon_s / stage_s, a whole number ≥ 1).
    pub fn stages(&self) -> Result<usize, NmpcError> {
        let c = self;
        let pos = |field: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(config_error(
                    field,
                    format!("must be finite and > 0, got {v}"),
                ))
            }
        };
        let non_neg = |field: &'static str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(config_error(
                    field,
                    format!("must be finite and >= 0, got {v}"),
                ))
            }
        };
        pos("horizon_s", c.horizon_s)?;
        pos("stage_s", c.stage_s)?;
        pos("tolerance", c.tolerance)?;
        let stages_f = c.horizon_s / c.stage_s;
        let stages = stages_f.round();
        if (stages_f - stages).abs() > 1e-9 * stages_f || stages < 1.0 {
            return Err(config_error(
                "horizon_s",
                format!(
                    "must be a whole multiple of stage_s = {} s, got {} s",
                    c.stage_s, c.horizon_s
                ),
            ));
        }
        if c.substeps == 0 {
            return Err(config_error("substeps", "must be >= 1, got 0".into()));
        }
        if c.max_iterations == 0 {
            return Err(config_error("max_iterations", "must be >= 1, got 0".into()));
        }
        if c.lbfgs_memory == 0 {
            return Err(config_error("lbfgs_memory", "must be >= 1, got 0".into()));
        }
        for v in c.eta_weight {
            non_neg("eta_weight", v)?;
        }
        for v in c.nu_weight {
            non_neg("nu_weight", v)?;
        }
        non_neg("thrust_rate_weight", c.thrust_rate_weight)?;
        non_neg("tilt_rate_weight", c.tilt_rate_weight)?;
        non_neg("terminal_factor", c.terminal_factor)?;
        Ok(stages as usize)
    }
}
