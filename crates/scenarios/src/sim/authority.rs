//! What the thrusters can deliver, and whether a reference asks for more:
//! the largest wrench along each body axis (the PID's authority
//! anti-windup) and the check of a run's reference against the thrust
//! limits (a warning in `hmauv run`'s output and `summary.json`).

use hmauv_alloc::{Layout, Mount, Thruster};
use hmauv_control::reference_body_motion;
use hmauv_model::{EulerTrig, rotation_from_trig, sig6};
use nalgebra::{DMatrix, DVector, Matrix6, Vector6};
use serde::Serialize;

use crate::sim::plant::Plant;
use crate::sim::schedule::Schedule;
use crate::trajectory::{Entry, Trajectory, TrajectorySpec};

/// The reference a run follows, as the authority check samples it: every
/// control instant from 0 to the run's duration, the entry blend included,
/// and inside the short knot segments of its waypoints and tables
/// ([`SHORT_SEGMENT_PERIODS`]).
#[derive(Debug, Clone, Copy)]
pub struct ReferenceRun<'a> {
    /// η_d(t).
    pub trajectory: &'a TrajectorySpec,
    /// `simulation.entry_s`: the blend from rest onto it, s.
    pub entry_s: Option<f64>,
    /// The run's clock.
    pub schedule: Schedule,
}

/// What a thruster can push with along a direction it is asked for,
/// N: a tilting thruster on a continuous servo turns its force to any
/// direction in its plane, so the larger of its forward and reverse limit;
/// a servo with a limited range, or a fixed thruster (which must push both
/// ways along ±e_i), is given the smaller of the two.
fn reach_n(t: &Thruster) -> f64 {
    let continuous = matches!(
        t.mount(),
        Mount::Tilting {
            tilt_range_rad: None,
            ..
        }
    );
    if continuous {
        t.reach_n(true).max(t.reach_n(false))
    } else {
        t.reach_n(true).min(t.reach_n(false))
    }
}

/// The thrust of thruster `j` of `layout` in the components `u`.
fn share_n(layout: &Layout, j: usize, u: &[f64]) -> f64 {
    let o = layout.offset(j);
    match layout.thrusters()[j].mount() {
        Mount::Fixed { .. } => u[o].abs(),
        Mount::Tilting { .. } => u[o].hypot(u[o + 1]),
    }
}

/// The allocation `exact` makes of a wrench: u = B⁻¹τ when B is square and
/// invertible (LU with partial pivoting, the fixed-size kernels), else the
/// minimum-norm u = B⁺τ (B⁺ = Bᵀ(BBᵀ)⁻¹ by SVD; Fossen 2021 §11.2.2;
/// singular values below [`hmauv_alloc::RANK_TOL`] times the largest are
/// treated as zero, the directions B cannot produce).
enum AllocationMatrix {
    Square(Box<Matrix6<f64>>),
    General(DMatrix<f64>),
}

impl AllocationMatrix {
    fn of(layout: &Layout) -> Self {
        // A failed thruster (both limits zero) is left out, as `exact`
        // leaves it out: its columns of B are zero.
        let square = layout
            .b6()
            .filter(|_| layout.actuation().is_full() && !layout.has_failed())
            .and_then(|b| b.lu().try_inverse());
        if let Some(inv) = square {
            return Self::Square(Box::new(inv));
        }
        let b = layout.working_b();
        let largest = layout.working_actuation().singular_values()[0];
        Self::General(
            b.clone()
                .pseudo_inverse(hmauv_alloc::RANK_TOL * largest)
                .unwrap_or_else(|_| DMatrix::zeros(b.ncols(), 6)),
        )
    }

    /// u for the unit wrench e_i.
    fn column(&self, i: usize) -> Vec<f64> {
        match self {
            Self::Square(m) => m.column(i).iter().copied().collect(),
            Self::General(m) => m.column(i).iter().copied().collect(),
        }
    }

    /// u for τ.
    fn apply(&self, tau: &Vector6<f64>) -> Vec<f64> {
        match self {
            Self::Square(m) => (**m * tau).iter().copied().collect(),
            Self::General(m) => (m * DVector::from_column_slice(tau.as_slice()))
                .iter()
                .copied()
                .collect(),
        }
    }
}

/// The largest wrench the thrusters can deliver along each body axis alone
/// (X Y Z in N, K M N in N·m), the other five components zero, as the
/// allocation `exact` makes of it (B⁻¹ when B is square and invertible, else B⁺):
///
/// ```text
/// a_i = min_j  r_j / ‖(B⁻¹ e_i)_j‖     (B⁺ in place of B⁻¹ when B is not square)
/// ```
///
/// Thruster j's share of a·e_i is its part of u = a B⁻¹e_i, whose length is
/// its thrust; r_j is its reach (`reach_n`). When B is square and
/// invertible that allocation is the only one. With redundant thrusters
/// other allocations of a·e_i exist, so this is the authority of the
/// minimum-norm allocation, a lower bound of what the thrusters could do.
/// A failed thruster (both thrust limits zero) is left out, as the
/// allocators leave it out. On a rank-deficient B (which `exact` and
/// `constrained` refuse anyway, but fly after a reported fault),
/// B⁺e_i allocates only the part of e_i that B can produce, so a_i is that
/// part's authority, and +∞ for an axis B cannot produce at all (no
/// thruster is asked for anything).
pub fn axis_authority(layout: &Layout) -> [f64; 6] {
    let inverse = AllocationMatrix::of(layout);
    std::array::from_fn(|i| {
        let col = inverse.column(i);
        layout
            .thrusters()
            .iter()
            .enumerate()
            .filter(|&(j, _)| !layout.is_failed(j))
            .map(|(j, t)| reach_n(t) / share_n(layout, j, &col))
            .fold(f64::INFINITY, f64::min)
    })
}

/// The generalized-force limits (η order: N for x y z, N·m for φ θ ψ) of
/// the authority anti-windup from the body-axis authority `a`
/// ([`axis_authority`]): an earth-frame force can point along any body
/// axis, so x, y and z get the smallest of the three force authorities; the
/// Euler-angle moments map to body moments through T(Θ)ᵀ, the identity
/// when level, so φ θ ψ get the body K M N authorities.
pub fn authority_wrench_limit(a: &[f64; 6]) -> [f64; 6] {
    let force = a[0].min(a[1]).min(a[2]);
    [force, force, force, a[3], a[4], a[5]]
}

/// Knot segments (of `waypoints` and `csv` trajectories, in chains too)
/// shorter than this many control periods are also sampled between the
/// control instants, at the instants where each DOF's |η̈_d| peaks
/// (`Knots::short_segment_samples`: at most 15 a segment, so at most 15
/// times the rows of a table; none for the analytic kinds). A segment at
/// least this long holds at least 10 control instants, 0.1 h apart at most:
/// on a leg between knots at rest (η̈ ∝ 60(s − 3s² + 2s³)/h², peak 5.77 at
/// s = ½ − √3/6, |η̈''| = 208 there) the nearest instant, within 0.05 of the
/// peak, reads it ≥ 95 % (208·0.05²/2 = 0.26 of 5.77). A shorter segment
/// — a leg of 12 m at 10⁹ m/s lasts 12 ns — can fall between two
/// instants and never be seen by them.
pub const SHORT_SEGMENT_PERIODS: f64 = 10.0;

/// A reference that asks the thrusters for more than they have, in still
/// water: at some control instants (or between them, inside knot segments
/// shorter than [`SHORT_SEGMENT_PERIODS`]) the wrench that makes the nominal
/// vehicle follow it exactly, τ_d = M ν̇_d + C(ν_d)ν_d + D(ν_d)ν_d + g(η_d)
/// (the plant's model at the reference's own motion), needs more thrust
/// from some thruster than it can give (|(B⁻¹τ_d)_j| above its reach; B⁺
/// when B is not square, [`axis_authority`]).
/// Tracking is then limited by the thrusters, not by the controller.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AuthorityWarning {
    /// Control instants at which τ_d is beyond reach.
    pub periods_over: u64,
    /// Control instants checked (the run's, its end included).
    pub periods: u64,
    /// Control periods with τ_d beyond reach at some sample strictly
    /// between their two control instants (inside a knot segment shorter
    /// than [`SHORT_SEGMENT_PERIODS`]), each counted once; apart from
    /// `periods_over`, which counts the instants alone.
    pub between_periods_over: u64,
    /// Samples checked between control instants (0 without short knot
    /// segments; a knot shared by two short segments counts twice).
    pub between_samples: u64,
    /// The first time τ_d is beyond reach, s (a control instant, or a
    /// sample between two).
    pub first_t_s: f64,
    /// The time of the largest shortfall, s.
    pub worst_t_s: f64,
    /// The thruster short of thrust there (its name in the vehicle file).
    pub thruster: String,
    /// The thrust it would need, N.
    pub needed_n: f64,
    /// The thrust it has, N.
    pub reach_n: f64,
}

impl std::fmt::Display for AuthorityWarning {
    // Times to six figures (`sig6`): t = k·h is never printed raw.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let between = if self.between_periods_over == 0 {
            String::new()
        } else {
            format!(
                " at their instants and in {} between them (inside knot segments shorter than \
                 {SHORT_SEGMENT_PERIODS} control periods)",
                self.between_periods_over
            )
        };
        write!(
            f,
            "the reference needs more thrust than the thrusters have in {} of {} control \
             periods{between} (from t = {} s; worst at t = {} s: thruster {} needs {:.4} N of {} N)",
            self.periods_over,
            self.periods,
            sig6(&self.first_t_s),
            sig6(&self.worst_t_s),
            self.thruster,
            self.needed_n,
            self.reach_n
        )
    }
}

/// τ_d of [`AuthorityWarning`] along `run`'s reference (every control
/// instant, the entry blend included, and the samples inside short knot
/// segments, [`SHORT_SEGMENT_PERIODS`]), against `plant`'s thrusters;
/// `None` when every instant is within reach or the plant has no thrusters.
/// [`crate::Setup::reference_authority`] checks a set-up's.
pub fn reference_authority(plant: &Plant, run: &ReferenceRun<'_>) -> Option<AuthorityWarning> {
    let layout = plant.layout()?;
    let inverse = AllocationMatrix::of(layout);
    let reach: Vec<f64> = layout.thrusters().iter().map(reach_n).collect();
    let names: Vec<&str> = layout.thrusters().iter().map(Thruster::name).collect();
    scan_reference(plant, run, &reach, &names, |tau, needed| {
        let u = inverse.apply(tau);
        for (j, n) in needed.iter_mut().enumerate() {
            *n = share_n(layout, j, &u);
        }
    })
}

/// The reference's wrench M ν̇_d + n(ν_d, η_d) at every control instant
/// and between them inside short knot segments ([`SHORT_SEGMENT_PERIODS`]),
/// each thruster's share of it (`shares`: τ in, thrust per thruster out)
/// against its reach.
fn scan_reference(
    plant: &Plant,
    run: &ReferenceRun<'_>,
    reach: &[f64],
    names: &[&str],
    mut shares: impl FnMut(&Vector6<f64>, &mut [f64]),
) -> Option<AuthorityWarning> {
    let vehicle = plant.vehicle();
    let reference = Entry::new(run.trajectory, run.entry_s);
    let schedule = run.schedule;
    let periods = schedule.periods + 1;
    let mut needed_n = vec![0.0; reach.len()];
    let mut warning: Option<AuthorityWarning> = None;
    // Whether τ_d at t is beyond some thruster's reach, updating the
    // warning's first and worst.
    let mut over_at = |t_s: f64| {
        let r = reference.reference(t_s);
        let (nu, nu_dot) = reference_body_motion(&r);
        let rotation = rotation_from_trig(&EulerTrig::new(&r.eta_d.attitude()));
        let tau = vehicle.mass_matrix() * nu_dot + vehicle.forcing(&nu, &rotation);
        shares(&tau, &mut needed_n);
        let mut over = false;
        for (j, &limit) in reach.iter().enumerate() {
            let needed = needed_n[j];
            if needed <= limit {
                continue;
            }
            over = true;
            let w = warning.get_or_insert_with(|| AuthorityWarning {
                periods_over: 0,
                periods,
                between_periods_over: 0,
                between_samples: 0,
                first_t_s: t_s,
                worst_t_s: t_s,
                thruster: names[j].to_owned(),
                needed_n: needed,
                reach_n: limit,
            });
            w.first_t_s = w.first_t_s.min(t_s);
            if needed / limit > w.needed_n / w.reach_n {
                (w.worst_t_s, w.needed_n, w.reach_n) = (t_s, needed, limit);
                names[j].clone_into(&mut w.thruster);
            }
        }
        over
    };
    let mut periods_over = 0;
    for k in 0..periods {
        if over_at(schedule.time_s(k)) {
            periods_over += 1;
        }
    }
    // Between the instants: each sample is checked as it is made (none is
    // stored), and the periods holding an over-reach are marked once.
    let mut over_between = vec![false; schedule.periods as usize];
    let mut between_samples = 0;
    for_each_between_sample(run, &mut |k, t_s| {
        between_samples += 1;
        if over_at(t_s) {
            over_between[k as usize] = true;
        }
    });
    if let Some(w) = &mut warning {
        w.periods_over = periods_over;
        w.between_periods_over = over_between.iter().filter(|&&b| b).count() as u64;
        w.between_samples = between_samples;
    }
    warning
}

/// Gives `each` the samples strictly between control instants inside the
/// knot segments shorter than [`SHORT_SEGMENT_PERIODS`] control periods of
/// `run`'s trajectory (its chains' segments on their slots, in run time),
/// each with the control period k that holds it (t_k < t < t_{k+1}); none
/// for an analytic trajectory. In segment order; a knot shared by two short
/// segments is given twice.
fn for_each_between_sample(run: &ReferenceRun<'_>, each: &mut dyn FnMut(u64, f64)) {
    let schedule = run.schedule;
    if schedule.periods == 0 {
        return;
    }
    let end_s = schedule.time_s(schedule.periods);
    for u in run.trajectory.knot_uses(end_s) {
        let short_s = SHORT_SEGMENT_PERIODS * schedule.period_s;
        u.knots
            .short_segment_samples(0.0, u.span_s, short_s, &mut |x| {
                let x = x + u.offset_s;
                if !(0.0..end_s).contains(&x) {
                    return;
                }
                // The period that holds x: from the quotient, corrected by a
                // step where it rounds across an instant.
                let mut k = ((x / schedule.period_s) as u64).min(schedule.periods - 1);
                while k > 0 && schedule.time_s(k) > x {
                    k -= 1;
                }
                while k + 1 < schedule.periods && schedule.time_s(k + 1) <= x {
                    k += 1;
                }
                // t_k ≤ x here; equal is an instant, checked already.
                if schedule.time_s(k) < x {
                    each(k, x);
                }
            });
    }
}
