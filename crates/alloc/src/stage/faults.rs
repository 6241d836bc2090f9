//! Thruster and servo faults: what a failed thruster or servo delivers in
//! place of its command, and what an autopilot that knows of the fault
//! gives its allocator instead of the nominal layout.
//!
//! A fault acts on the commands, before the actuator model (lag, rate
//! limit, saturation) moves the states toward them:
//!
//! | kind | the thruster delivers | the allocator's layout when known |
//! |---|---|---|
//! | [`FaultKind::Lost`] | thrust command 0 (it spins down with its lag) | thrust limits 0 and 0 |
//! | [`FaultKind::StuckThrust`] | thrust command f_s | limits 0 and 0; f_s's wrench taken off τ first |
//! | [`FaultKind::Degraded`] | k · clamp(f_cmd) | limits × k; commands ÷ k |
//! | [`FaultKind::ServoStuck`] | tilt command α_s (reached at the servo's rate) | servo rate ≈ 0 |
//! | [`FaultKind::ServoSlowed`] | (servo rate × k) | servo rate × k |
//!
//! A servo slowed is the one fault on the actuator itself rather than its
//! command: the plant's layout changes its servo rate
//! ([`Layout::with_dynamics`]). Lost and stuck thrusters keep their columns
//! of B (the geometry is unchanged); an allocator told of them does not use
//! them ([`Layout::working_actuation`]).

use hmauv_model::{PerComponent, PerThruster};

use super::actuators::{ActuatorState, Command};
use crate::allocate::components_of;
use crate::layout::Layout;

/// What goes wrong with one thruster (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultKind {
    /// The thruster pushes nothing: its thrust command becomes 0.
    Lost,
    /// The thruster holds a thrust, N, whatever it is commanded (within
    /// its thrust limits).
    StuckThrust {
        /// The thrust it holds, N.
        thrust_n: f64,
    },
    /// The thruster delivers a share k ∈ [0, 1] of its (clamped) command.
    Degraded {
        /// k.
        efficiency: f64,
    },
    /// The servo heads for one angle and stays there, whatever it is
    /// commanded (a tilting thruster only).
    ServoStuck {
        /// The angle, rad, within the servo's range; `None`: where it
        /// stands when the fault strikes.
        tilt_rad: Option<f64>,
    },
    /// The servo's rate limit is multiplied by k ∈ (0, 1] (a tilting
    /// thruster only).
    ServoSlowed {
        /// k.
        rate_scale: f64,
    },
}

/// One fault on thruster `thruster` (layout order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    /// The thruster's index in its layout.
    pub thruster: usize,
    /// What goes wrong.
    pub kind: FaultKind,
}

/// Why a fault cannot strike a layout.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FaultError {
    /// No thruster of that index.
    #[error("thruster {index} does not exist (the layout has {thrusters})")]
    NoThruster {
        /// The index given.
        index: usize,
        /// Thrusters in the layout.
        thrusters: usize,
    },
    /// A value out of its range.
    #[error("thruster {thruster}: {quantity} = {value} {requirement}")]
    Invalid {
        /// The thruster.
        thruster: usize,
        /// `thrust_n`, `efficiency`, `tilt_rad` or `rate_scale`.
        quantity: &'static str,
        /// The value given.
        value: f64,
        /// What it must be.
        requirement: String,
    },
    /// A servo fault on a fixed thruster.
    #[error("thruster {thruster} is fixed: it has no servo to fail")]
    NoServo {
        /// The thruster.
        thruster: usize,
    },
}

/// What a thruster delivers of its thrust command.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
enum Thrust {
    /// Its command.
    #[default]
    Commanded,
    /// This thrust, N.
    Fixed(f64),
    /// k times its clamped command.
    Scaled(f64),
}

/// The faults in effect on a layout's thrusters: per thruster what it
/// delivers of its commands, and its servo's rate scale.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultSet {
    thrust: PerThruster<Thrust>,
    /// The angle a stuck servo holds, rad.
    tilt: PerThruster<Option<f64>>,
    /// The servo's rate multiplier (1: nominal).
    rate_scale: PerThruster<f64>,
}

impl Fault {
    /// Checks the fault against `layout` (module docs): the thruster
    /// exists, a stuck thrust is within its limits, an efficiency in
    /// [0, 1], a servo fault on a tilting thruster, a stuck angle finite
    /// and within the servo's range, a rate scale in (0, 1].
    pub fn check(&self, layout: &Layout) -> Result<(), FaultError> {
        let i = self.thruster;
        let Some(t) = layout.thrusters().get(i) else {
            return Err(FaultError::NoThruster {
                index: i,
                thrusters: layout.len(),
            });
        };
        let invalid = |quantity, value, requirement: String| FaultError::Invalid {
            thruster: i,
            quantity,
            value,
            requirement,
        };
        match self.kind {
            FaultKind::Lost => {}
            FaultKind::StuckThrust { thrust_n } => {
                if !(thrust_n >= t.thrust_min_n() && thrust_n <= t.thrust_max_n()) {
                    return Err(invalid(
                        "thrust_n",
                        thrust_n,
                        format!(
                            "is outside the thruster's limits [{}, {}] N",
                            t.thrust_min_n(),
                            t.thrust_max_n()
                        ),
                    ));
                }
            }
            FaultKind::Degraded { efficiency } => {
                if !(0.0..=1.0).contains(&efficiency) {
                    return Err(invalid(
                        "efficiency",
                        efficiency,
                        "must be in [0, 1]".into(),
                    ));
                }
            }
            FaultKind::ServoStuck { tilt_rad } => {
                let Some(servo) = t.servo() else {
                    return Err(FaultError::NoServo { thruster: i });
                };
                if let Some(a) = tilt_rad {
                    let inside = match servo.tilt_range_rad {
                        None => a.is_finite(),
                        Some([lo, hi]) => a >= lo && a <= hi,
                    };
                    if !inside {
                        return Err(invalid(
                            "tilt_rad",
                            a,
                            match servo.tilt_range_rad {
                                Some([lo, hi]) => {
                                    format!("is outside the servo's range [{lo}, {hi}] rad")
                                }
                                None => "must be finite".into(),
                            },
                        ));
                    }
                }
            }
            FaultKind::ServoSlowed { rate_scale } => {
                if t.servo().is_none() {
                    return Err(FaultError::NoServo { thruster: i });
                }
                if !(rate_scale > 0.0 && rate_scale <= 1.0) {
                    return Err(invalid(
                        "rate_scale",
                        rate_scale,
                        "must be in (0, 1]".into(),
                    ));
                }
            }
        }
        Ok(())
    }
}

impl FaultSet {
    /// No fault, for `n` thrusters.
    pub fn none(n: usize) -> Self {
        Self {
            thrust: PerThruster::filled(n).expect("layout size"),
            tilt: PerThruster::filled(n).expect("layout size"),
            rate_scale: PerThruster::from_fn(n, |_| 1.0).expect("layout size"),
        }
    }

    /// Adds `fault` ([`Fault::check`]ed against `layout`); a stuck servo
    /// without an angle holds `state`'s. A later fault of a thruster
    /// replaces an earlier one of the same part (thrust or servo).
    pub fn strike(
        &mut self,
        fault: &Fault,
        layout: &Layout,
        state: &ActuatorState,
    ) -> Result<(), FaultError> {
        fault.check(layout)?;
        let i = fault.thruster;
        match fault.kind {
            FaultKind::Lost => self.thrust[i] = Thrust::Fixed(0.0),
            FaultKind::StuckThrust { thrust_n } => self.thrust[i] = Thrust::Fixed(thrust_n),
            FaultKind::Degraded { efficiency } => self.thrust[i] = Thrust::Scaled(efficiency),
            FaultKind::ServoStuck { tilt_rad } => {
                self.tilt[i] = Some(tilt_rad.unwrap_or(state.tilt_rad[i]));
            }
            FaultKind::ServoSlowed { rate_scale } => self.rate_scale[i] = rate_scale,
        }
        Ok(())
    }

    /// The commands the thrusters act on when commanded `cmd` on
    /// `layout` (module docs), written into `out`.
    pub fn deliver(&self, layout: &Layout, cmd: &Command, out: &mut Command) {
        out.thrust_n.assign(&cmd.thrust_n);
        out.tilt_rad.assign(&cmd.tilt_rad);
        for (i, t) in layout.thrusters().iter().enumerate() {
            out.thrust_n[i] = match self.thrust[i] {
                Thrust::Commanded => cmd.thrust_n[i],
                Thrust::Fixed(f) => f,
                Thrust::Scaled(k) => k * cmd.thrust_n[i].clamp(t.thrust_min_n(), t.thrust_max_n()),
            };
            if let Some(a) = self.tilt[i] {
                out.tilt_rad[i] = a;
            }
        }
    }

    /// `plant` with every slowed servo's rate limit multiplied by its
    /// scale (the geometry, hence B, unchanged).
    pub fn plant_layout(&self, plant: &Layout) -> Layout {
        let mut l = plant.clone();
        for (i, t) in plant.thrusters().iter().enumerate() {
            if let (Some(servo), k) = (t.servo(), self.rate_scale[i])
                && k.to_bits() != 1.0_f64.to_bits()
            {
                l = l
                    .with_dynamics(i, t.thrust_time_constant_s(), servo.tilt_rate_max_rad_s * k)
                    .expect("a checked scale keeps the rate positive");
            }
        }
        l
    }

    /// The layout an allocator that knows these faults allocates on
    /// (module docs): a lost or stuck thruster's thrust limits 0 and 0, a
    /// degraded one's times k, a stuck servo's rate the smallest positive
    /// (its tilt cannot move within a period), a slowed one's times k. B
    /// is unchanged.
    pub fn allocator_layout(&self, nominal: &Layout) -> Layout {
        let mut l = self.plant_layout(nominal);
        for (i, t) in nominal.thrusters().iter().enumerate() {
            let (max, min) = match self.thrust[i] {
                Thrust::Commanded => continue,
                Thrust::Fixed(_) => (0.0, 0.0),
                Thrust::Scaled(k) => (t.thrust_max_n() * k, t.thrust_min_n() * k),
            };
            l = l
                .with_thrust_limits(i, max, min)
                .expect("a checked fault keeps max ≥ 0 ≥ min");
        }
        for (i, t) in nominal.thrusters().iter().enumerate() {
            if self.tilt[i].is_some() {
                l = l
                    .with_dynamics(i, t.thrust_time_constant_s(), f64::MIN_POSITIVE)
                    .expect("a positive rate");
            }
        }
        l
    }

    /// The force components of the thrusters stuck at a thrust, at the
    /// servos' angles `tilt_rad` (0 for every other thruster): what the
    /// allocator must not ask of the others.
    pub fn stuck_components(&self, layout: &Layout, tilt_rad: &[f64]) -> PerComponent {
        let thrust = PerThruster::from_fn(layout.len(), |i| match self.thrust[i] {
            Thrust::Fixed(f) => f,
            _ => 0.0,
        })
        .expect("layout size");
        components_of(layout, &thrust, tilt_rad)
    }

    /// Whether any thruster is stuck at a non-zero thrust.
    pub fn has_stuck_thrust(&self) -> bool {
        self.thrust
            .iter()
            .any(|t| matches!(t, Thrust::Fixed(f) if *f != 0.0))
    }

    /// Takes thruster `i`'s faults from `other` (an autopilot told of
    /// what struck it).
    pub fn adopt(&mut self, other: &FaultSet, i: usize) {
        self.thrust[i] = other.thrust[i];
        self.tilt[i] = other.tilt[i];
        self.rate_scale[i] = other.rate_scale[i];
    }

    /// The efficiency a known degraded thruster's command is divided by
    /// (1 otherwise).
    pub fn efficiency(&self, i: usize) -> f64 {
        match self.thrust[i] {
            Thrust::Scaled(k) => k,
            _ => 1.0,
        }
    }
}
