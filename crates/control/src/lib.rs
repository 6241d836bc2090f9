//! # hmauv-control
//!
//! Controllers for the HM-AUV: the paper's earth-frame PID (Eq. 15–16, with
//! its as-published variant), PID plus model-based feedforward (computed
//! torque), a quaternion sliding-mode controller, the pole-placement gain
//! design rule and a Nelder–Mead optimiser for automatic tuning.
//!
//! Every controller implements [`Controller`]: it is called once per control
//! period with the [`Reference`] (η_d, η̇_d, η̈_d from a trajectory) and the
//! [`Measurement`] (perfect state feedback) and returns the commanded body
//! wrench τ. Controllers are `Clone` and allocation-free in
//! [`Controller::update`]; [`Controller::reset`] restores the freshly built
//! state, so a rerun after `reset` is bit-identical.
//!
//! * `pid`: [`Pid`], [`PidConfig`], [`DerivativeForm`], [`PidLaw`];
//!   `anti_windup`: [`AntiWindup`].
//! * `gains`: [`PidGains`] (TOML load/save), [`PoleDesign`] and the
//!   pole-placement rule.
//! * `feedforward`: [`PidFeedforward`] and the kinematic terms J̇(η,ν)ν.
//! * `sliding`: [`SlidingMode`], [`SlidingModeGains`].
//! * `nelder_mead`: [`NelderMead`] and [`tune_pid`].
//! * `nmpc`: [`Nmpc`], the nonlinear model-predictive controller that
//!   plans thruster commands (not a wrench) over a horizon, with
//!   [`ReferencePreview`] for the reference ahead.
//! * `torpedo`: [`TorpedoAutopilot`], the depth (through pitch) and heading
//!   autopilots of a finned vehicle, PID or sliding mode, at a commanded
//!   propeller speed, and [`Ilos`], integral line-of-sight guidance along
//!   [`Legs`]; it commands fin angles and rpm, not a wrench.

mod anti_windup;
mod feedforward;
mod gains;
mod interface;
mod model_terms;
mod nelder_mead;
mod nmpc;
mod observer;
mod pid;
mod sliding;
mod torpedo;

pub use anti_windup::AntiWindup;
pub use feedforward::PidFeedforward;
pub use gains::{DesignError, GainsError, GainsFile, PidGains, PoleDesign};
pub use interface::{ControlError, Controller, Measurement, Reference};
pub use model_terms::reference_body_motion;
pub use nelder_mead::{Bound, NelderMead, NelderMeadError, OptimResult, TuneResult, tune_pid};
pub use nmpc::prediction::BYTES_PER_PREDICTION_STEP;
pub use nmpc::{
    Nmpc, NmpcConfig, NmpcError, ReferencePreview, SolveLog, ThrusterKind, ThrusterLimits,
    ThrusterModel,
};
pub use observer::{DisturbanceObserver, ObserverError};
pub use pid::{DerivativeForm, Pid, PidConfig, PidLaw, PoseErrorIntegral};
pub use sliding::{DisturbanceBound, SlidingMode, SlidingModeGains};
pub use torpedo::{
    DepthLoop, GuidanceSpec, HeadingLaw, HeadingReference, Ilos, IlosSettings, LegPosition, Legs,
    LegsError, PitchLaw, TorpedoAutopilot, TorpedoError, TorpedoSpec,
};
