//! The depth and heading laws of a torpedo autopilot and their reference
//! models, as settings read from a scenario file and as running state.
//!
//! Defaults are the REMUS 100 autopilot of PythonVehicleSimulator
//! (`remus100.py`, `depthHeadingAutopilot` and its constructor; Fossen
//! 2021 Ch. 15–16), cited as `R:<line>` of the copy vendored under
//! `bench/PythonVehicleSimulator/`; where the source has no such law (the
//! pitch sliding mode, the heading PID) the defaults are this crate's own
//! and say so.

use serde::{Deserialize, Serialize};

use hmauv_model::wrap_angle;

/// `[controller.depth]`: the outer loop from depth to a pitch command
/// (successive loop closure) and its reference filter, shared by both
/// pitch laws:
///
/// ```text
/// z_d ← e^(−ω T) z_d + (1 − e^(−ω T)) z_ref
/// θ_d = K_pz ((z − z_d) + ∫(z − z_d) dt / T_z)
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DepthLoop {
    /// ω, rad/s, of the depth reference's first-order filter (R:234: 0.02).
    #[serde(default = "d_depth_bw")]
    pub reference_bandwidth_rad_s: f64,
    /// K_pz, rad/m (R:235: 0.1).
    #[serde(default = "d_kpz")]
    pub proportional_gain_rad_m: f64,
    /// T_z, s, the integral time (R:236: 100).
    #[serde(default = "d_tz")]
    pub integral_time_s: f64,
    /// |θ_d| ≤ this, rad (default π/4: a dive steeper than 45° is not
    /// commanded; the source has no limit, and its filtered reference keeps
    /// θ_d far below it).
    #[serde(default = "d_theta_max")]
    pub pitch_max_rad: f64,
}

fn d_depth_bw() -> f64 {
    0.02
}
fn d_kpz() -> f64 {
    0.1
}
fn d_tz() -> f64 {
    100.0
}
fn d_theta_max() -> f64 {
    std::f64::consts::FRAC_PI_4
}

impl Default for DepthLoop {
    fn default() -> Self {
        Self {
            reference_bandwidth_rad_s: d_depth_bw(),
            proportional_gain_rad_m: d_kpz(),
            integral_time_s: d_tz(),
            pitch_max_rad: d_theta_max(),
        }
    }
}

/// `[controller.pitch]`: the stern-plane law that holds θ_d.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum PitchLaw {
    /// PID on the pitch error with heave-velocity feedback (R:465-466):
    /// δ_s = K_p ssa(θ − θ_d) + K_d q + K_i ∫ssa(θ − θ_d) dt + K_w w.
    Pid {
        /// K_p, rad/rad (R:237: 5).
        #[serde(default = "d_kp_theta")]
        kp: f64,
        /// K_d, rad·s/rad (R:238: 2).
        #[serde(default = "d_kd_theta")]
        kd_s: f64,
        /// K_i, rad/(rad·s) (R:239: 0.3).
        #[serde(default = "d_ki_theta")]
        ki_per_s: f64,
        /// K_w, rad·s/m (R:240: 5).
        #[serde(default = "d_kw")]
        heave_gain_s_m: f64,
    },
    /// Integral sliding mode on the pitch model the autopilot derives from
    /// its vehicle (this crate's law; the source has none): with
    /// e = θ − θ_d, σ = q + 2λe + λ²∫e dt and m₅₅ q̇ = −d₅₅ q −
    /// W·BG sin θ + M_δ δ,
    ///
    /// ```text
    /// δ_s = [m₅₅(−2λq − λ²e − K_d σ − K_σ sat(σ/φ)) + d₅₅ q + W·BG sin θ] / M_δ
    /// ```
    ///
    /// m₅₅ = (M_RB + M_A)₅₅, d₅₅ the linear pitch damping, W·BG =
    /// z_g W − z_b B, and M_δ = ∂M/∂δ of the stern planes at the measured
    /// surge speed (at least `min_speed_m_s`).
    SlidingMode {
        /// λ, rad/s (default 0.5).
        #[serde(default = "d_lambda_pitch")]
        lambda_rad_s: f64,
        /// K_d, 1/s (default 0.5).
        #[serde(default = "d_half")]
        kd_per_s: f64,
        /// K_σ, rad/s² (default 0.05).
        #[serde(default = "d_k_sigma")]
        switching_gain: f64,
        /// φ, rad/s: the boundary layer (default 0.1).
        #[serde(default = "d_phi")]
        boundary_layer: f64,
        /// The smallest speed M_δ is computed at, m/s (default 0.5).
        #[serde(default = "d_half")]
        min_speed_m_s: f64,
    },
}

fn d_kp_theta() -> f64 {
    5.0
}
fn d_kd_theta() -> f64 {
    2.0
}
fn d_ki_theta() -> f64 {
    0.3
}
fn d_kw() -> f64 {
    5.0
}
fn d_lambda_pitch() -> f64 {
    0.5
}
fn d_half() -> f64 {
    0.5
}
fn d_k_sigma() -> f64 {
    0.05
}
fn d_phi() -> f64 {
    0.1
}

/// `[controller.heading_reference]`: the third-order reference model of the
/// heading (R:214-220; PythonVehicleSimulator `refModel3`): with ψ_ref the
/// guidance's heading,
///
/// ```text
/// ⃛ψ_d = ω³(ψ_ref − ψ_d) − (2ζ + 1) ω² ψ̇_d − (2ζ + 1) ω ψ̈_d,  |ψ̇_d| ≤ r_max
/// ```
///
/// by forward Euler over the control period, as the source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HeadingReference {
    /// ω, rad/s (R:218: 0.1).
    #[serde(default = "d_heading_bw")]
    pub bandwidth_rad_s: f64,
    /// ζ (R:219: 1).
    #[serde(default = "d_one")]
    pub damping_ratio: f64,
    /// r_max, rad/s (R:220: 5°/s).
    #[serde(default = "d_r_max")]
    pub rate_max_rad_s: f64,
}

fn d_heading_bw() -> f64 {
    0.1
}
fn d_one() -> f64 {
    1.0
}
fn d_r_max() -> f64 {
    5.0_f64.to_radians()
}

impl Default for HeadingReference {
    fn default() -> Self {
        Self {
            bandwidth_rad_s: d_heading_bw(),
            damping_ratio: d_one(),
            rate_max_rad_s: d_r_max(),
        }
    }
}

/// `[controller.heading]`: the rudder law on the Nomoto model
/// T ṙ + r = K δ_r (Fossen 2021 §7.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum HeadingLaw {
    /// PID with the Nomoto model's feedforward (this crate's law, gains by
    /// pole placement on the Nomoto model, Fossen 2021 §15.3): with
    /// m = T/K, d = 1/K,
    ///
    /// ```text
    /// δ_r = (T ψ̈_d + ψ̇_d)/K − K_p ssa(ψ − ψ_d) − K_d (r − ψ̇_d) − K_i ∫ssa(ψ − ψ_d) dt
    /// K_p = m ω_n²,  K_d = 2ζ ω_n m − d,  K_i = ω_n K_p / 10
    /// ```
    Pid {
        /// K, 1/s (R:211: 5/20).
        #[serde(default = "d_nomoto_k")]
        nomoto_gain_per_s: f64,
        /// T, s (R:212: T_yaw = 1).
        #[serde(default = "d_one")]
        nomoto_time_constant_s: f64,
        /// ω_n, rad/s (default 1: the smallest round value with K_d > 0
        /// for the REMUS 100's K and T needs ω_n > 1/(2ζT)).
        #[serde(default = "d_one")]
        natural_frequency_rad_s: f64,
        /// ζ (default 1).
        #[serde(default = "d_one")]
        damping_ratio: f64,
    },
    /// The source's integral sliding mode (R:222-229, `integralSMC`,
    /// Fossen 2021 Eq. 16.479 as the source cites it): with e = ψ − ψ_d,
    /// σ = (r − ψ̇_d) + 2λ ssa(e) + λ² ∫ssa(e) dt,
    ///
    /// ```text
    /// δ_r = (T ṙ_r + r_r − K_d σ − K_σ sat(σ/φ)) / K
    /// r_r = ψ̇_d − 2λ ssa(e) − λ²∫ssa(e) dt,  ṙ_r = ψ̈_d − 2λ (r − ψ̇_d) − λ² ssa(e)
    /// ```
    SlidingMode {
        /// K, 1/s (R:211: 5/20).
        #[serde(default = "d_nomoto_k")]
        nomoto_gain_per_s: f64,
        /// T, s (R:212: 1).
        #[serde(default = "d_one")]
        nomoto_time_constant_s: f64,
        /// λ, rad/s (R:226: 0.1).
        #[serde(default = "d_phi")]
        lambda_rad_s: f64,
        /// K_d, 1/s (R:228: 0.5).
        #[serde(default = "d_half")]
        kd_per_s: f64,
        /// K_σ, rad/s² (R:229: 0.05).
        #[serde(default = "d_k_sigma")]
        switching_gain: f64,
        /// φ, rad/s (R:227: 0.1).
        #[serde(default = "d_phi")]
        boundary_layer: f64,
    },
}

fn d_nomoto_k() -> f64 {
    5.0 / 20.0
}

/// sat(x) = x for |x| ≤ 1, sign(x) beyond.
fn sat(x: f64) -> f64 {
    x.clamp(-1.0, 1.0)
}

/// The depth loop and pitch law in progress.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DepthState {
    /// z_d (NaN until the first update starts it at the measured depth).
    z_d: f64,
    z_int: f64,
    theta_int: f64,
}

/// The pitch model the sliding mode inverts (from the autopilot's vehicle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PitchModel {
    /// m₅₅, kg·m².
    pub inertia: f64,
    /// d₅₅, N·m·s.
    pub damping: f64,
    /// z_g W − z_b B, N·m.
    pub restoring: f64,
    /// ∂M/∂δ per (m/s)² of speed: M_δ(u) = this · u².
    pub control_per_speed2: f64,
}

/// What the depth law reads of the vehicle each period.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PitchInput {
    pub z_ref_m: f64,
    pub z_m: f64,
    pub theta_rad: f64,
    pub u_m_s: f64,
    pub w_m_s: f64,
    pub q_rad_s: f64,
}

impl DepthState {
    pub(crate) fn new() -> Self {
        Self {
            z_d: f64::NAN,
            z_int: 0.0,
            theta_int: 0.0,
        }
    }

    /// The stern-plane command for the period of `dt_s` (the laws' docs);
    /// the integrals by forward Euler after the command, as the source.
    pub(crate) fn update(
        &mut self,
        outer: &DepthLoop,
        law: &PitchLaw,
        model: &PitchModel,
        x: &PitchInput,
        dt_s: f64,
    ) -> f64 {
        if self.z_d.is_nan() {
            self.z_d = x.z_m;
        }
        let a = (-dt_s * outer.reference_bandwidth_rad_s).exp();
        self.z_d = a * self.z_d + (1.0 - a) * x.z_ref_m;
        let e_z = x.z_m - self.z_d;
        let theta_d = (outer.proportional_gain_rad_m * (e_z + self.z_int / outer.integral_time_s))
            .clamp(-outer.pitch_max_rad, outer.pitch_max_rad);
        let e = wrap_angle(x.theta_rad - theta_d);
        let delta = match *law {
            PitchLaw::Pid {
                kp,
                kd_s,
                ki_per_s,
                heave_gain_s_m,
            } => kp * e + kd_s * x.q_rad_s + ki_per_s * self.theta_int + heave_gain_s_m * x.w_m_s,
            PitchLaw::SlidingMode {
                lambda_rad_s: l,
                kd_per_s,
                switching_gain,
                boundary_layer,
                min_speed_m_s,
            } => {
                let q = x.q_rad_s;
                let sigma = q + 2.0 * l * e + l * l * self.theta_int;
                let qdot = -2.0 * l * q
                    - l * l * e
                    - kd_per_s * sigma
                    - switching_gain * sat(sigma / boundary_layer);
                let u = x.u_m_s.max(min_speed_m_s);
                let m_delta = model.control_per_speed2 * u * u;
                (model.inertia * qdot + model.damping * q + model.restoring * x.theta_rad.sin())
                    / m_delta
            }
        };
        self.z_int += dt_s * e_z;
        self.theta_int += dt_s * e;
        delta
    }
}

/// The heading reference and law in progress.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct HeadingState {
    /// ψ_d, ψ̇_d, ψ̈_d (ψ_d NaN until the first update starts it at the
    /// measured heading).
    psi_d: f64,
    r_d: f64,
    a_d: f64,
    e_int: f64,
}

impl HeadingState {
    pub(crate) fn new() -> Self {
        Self {
            psi_d: f64::NAN,
            r_d: 0.0,
            a_d: 0.0,
            e_int: 0.0,
        }
    }

    /// The rudder command for the period of `dt_s` toward `psi_ref_rad`
    /// (the laws' docs). ψ_ref is taken the short way round from ψ_d, so a
    /// heading given in (−π, π] never sends the reference the long way.
    pub(crate) fn update(
        &mut self,
        reference: &HeadingReference,
        law: &HeadingLaw,
        psi_ref_rad: f64,
        psi_rad: f64,
        r_rad_s: f64,
        dt_s: f64,
    ) -> f64 {
        if self.psi_d.is_nan() {
            self.psi_d = psi_rad;
        }
        let e = wrap_angle(psi_rad - self.psi_d);
        let e_r = r_rad_s - self.r_d;
        let delta = match *law {
            HeadingLaw::Pid {
                nomoto_gain_per_s: k,
                nomoto_time_constant_s: t,
                natural_frequency_rad_s: w,
                damping_ratio: z,
            } => {
                let (m, d) = (t / k, 1.0 / k);
                let kp = m * w * w;
                let kd = 2.0 * z * w * m - d;
                let ki = w * kp / 10.0;
                (t * self.a_d + self.r_d) / k - kp * e - kd * e_r - ki * self.e_int
            }
            HeadingLaw::SlidingMode {
                nomoto_gain_per_s: k,
                nomoto_time_constant_s: t,
                lambda_rad_s: l,
                kd_per_s,
                switching_gain,
                boundary_layer,
            } => {
                let v_r_dot = self.a_d - 2.0 * l * e_r - l * l * e;
                let v_r = self.r_d - 2.0 * l * e - l * l * self.e_int;
                let sigma = e_r + 2.0 * l * e + l * l * self.e_int;
                (t * v_r_dot + v_r
                    - kd_per_s * sigma
                    - switching_gain * sat(sigma / boundary_layer))
                    / k
            }
        };
        self.e_int += dt_s * e;
        // The third-order reference model (forward Euler, as the source).
        let target = self.psi_d + wrap_angle(psi_ref_rad - self.psi_d);
        let (w, z) = (reference.bandwidth_rad_s, reference.damping_ratio);
        let jerk = w * w * w * (target - self.psi_d)
            - (2.0 * z + 1.0) * w * w * self.r_d
            - (2.0 * z + 1.0) * w * self.a_d;
        self.psi_d += dt_s * self.r_d;
        self.r_d += dt_s * self.a_d;
        self.a_d += dt_s * jerk;
        self.r_d = self
            .r_d
            .clamp(-reference.rate_max_rad_s, reference.rate_max_rad_s);
        delta
    }

    /// ψ_d now, rad (NaN before the first update).
    pub(crate) fn psi_d(&self) -> f64 {
        self.psi_d
    }
}
