//! The geometry of the constrained allocator, thruster by thruster: the
//! tilts a servo reaches in one control period, the convex sector of force
//! vectors the allocator optimises over, and the commands that realise a
//! point of it within every limit ([`super::constrained`] has the
//! derivation).

use core::f64::consts::{FRAC_PI_2, PI};

use hmauv_model::wrap_angle;

use super::BindingLimits;
use crate::layout::TiltLimits;

/// Relative tolerance used when *reporting* a limit as binding.
pub(crate) const BIND_TOL: f64 = 1e-6;

/// Tilt angles reachable in one period, as an absolute interval
/// (or the whole circle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TiltReach {
    /// Current tilt (wrapped, or clamped into the range).
    pub(crate) from_rad: f64,
    /// Lower end of the reachable tilts, rad.
    pub(crate) lo_rad: f64,
    /// Upper end, rad.
    pub(crate) hi_rad: f64,
    /// Every tilt reachable (continuous servo and Δ ≥ π).
    pub(crate) full: bool,
}

impl TiltReach {
    /// I for `spec` from tilt `from_rad` over `dt_s` (module docs).
    pub(crate) fn new(spec: &TiltLimits, from_rad: f64, dt_s: f64) -> Self {
        let delta = spec.tilt_rate_max_rad_s * dt_s;
        match spec.tilt_range_rad {
            None => {
                let a0 = wrap_angle(from_rad);
                Self {
                    from_rad: a0,
                    lo_rad: a0 - delta.min(PI),
                    hi_rad: a0 + delta.min(PI),
                    full: delta >= PI,
                }
            }
            Some([lo, hi]) => {
                let a0 = from_rad.clamp(lo, hi);
                Self {
                    from_rad: a0,
                    lo_rad: (a0 - delta).max(lo),
                    hi_rad: (a0 + delta).min(hi),
                    full: false,
                }
            }
        }
    }

    #[inline]
    pub(crate) fn mid(&self) -> f64 {
        0.5 * (self.lo_rad + self.hi_rad)
    }
    #[inline]
    pub(crate) fn half(&self) -> f64 {
        0.5 * (self.hi_rad - self.lo_rad)
    }

    /// The tilt in I whose force direction (forward: α, reverse: α + π) is
    /// `dir_rad`, or `None` if outside.
    #[inline]
    pub(crate) fn tilt_for(&self, dir_rad: f64, forward: bool) -> Option<f64> {
        let target = if forward { dir_rad } else { dir_rad + PI };
        if self.full {
            return Some(wrap_angle(target));
        }
        let d = wrap_angle(target - self.mid());
        (d.abs() <= self.half()).then(|| self.mid() + d)
    }
}

/// A convex piece of the attainable set: ‖v‖ ≤ radius and direction
/// within `half` of `mid` (or any direction if `full`), `half` ≤ π/2.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sector {
    pub(crate) forward: bool,
    pub(crate) radius: f64,
    pub(crate) full: bool,
    pub(crate) mid: f64,
    pub(crate) half: f64,
}

impl Sector {
    /// The convexified sector for sign `forward`, centred toward `dir`.
    pub(crate) fn new(spec: &TiltLimits, reach: &TiltReach, forward: bool, dir: f64) -> Self {
        let radius = spec.reach_n(forward);
        let shift = if forward { 0.0 } else { PI };
        if reach.full {
            return Self {
                forward,
                radius,
                full: true,
                mid: 0.0,
                half: PI,
            };
        }
        let (mut mid, mut half) = (reach.mid() + shift, reach.half());
        if half > FRAC_PI_2 {
            let slack = half - FRAC_PI_2;
            mid += wrap_angle(dir - mid).clamp(-slack, slack);
            half = FRAC_PI_2;
        }
        Self {
            forward,
            radius,
            full: false,
            mid,
            half,
        }
    }

    /// Euclidean projection of v onto the sector (closed form).
    pub(crate) fn project(&self, v: [f64; 2]) -> [f64; 2] {
        let n = v[0].hypot(v[1]);
        let inside_angle =
            self.full || { n == 0.0 || wrap_angle(v[1].atan2(v[0]) - self.mid).abs() <= self.half };
        if inside_angle {
            let s = if n > self.radius {
                self.radius / n
            } else {
                1.0
            };
            return [v[0] * s, v[1] * s];
        }
        // Outside the wedge: nearest point is on one of the two edge segments.
        let mut best = [0.0, 0.0];
        let mut best_d = f64::INFINITY;
        for edge in [self.mid - self.half, self.mid + self.half] {
            let (s, c) = edge.sin_cos();
            let t = (v[0] * c + v[1] * s).clamp(0.0, self.radius);
            let p = [t * c, t * s];
            let d = (v[0] - p[0]).hypot(v[1] - p[1]);
            if d < best_d {
                best_d = d;
                best = p;
            }
        }
        best
    }

    fn distance(&self, v: [f64; 2]) -> f64 {
        let p = self.project(v);
        (v[0] - p[0]).hypot(v[1] - p[1])
    }
}

/// Step 1 for one thruster: (thrust, tilt) that realise (f_a, f_b) exactly
/// within the limits, the sign that moves the servo less where both do;
/// `None` if neither does. Zero force: zero thrust at the present tilt.
pub(crate) fn exact_one(
    spec: &TiltLimits,
    reach: &TiltReach,
    fa: f64,
    fb: f64,
) -> Option<(f64, f64)> {
    let n = fa.hypot(fb);
    if n == 0.0 {
        return Some((0.0, reach.from_rad));
    }
    let dir = fb.atan2(fa);
    let mut best: Option<(f64, f64, f64)> = None; // (motion, thrust, tilt)
    for forward in [true, false] {
        if n > spec.reach_n(forward) {
            continue;
        }
        if let Some(a) = reach.tilt_for(dir, forward) {
            let motion = servo_motion(spec, reach.from_rad, a);
            if best.is_none_or(|b| motion < b.0) {
                best = Some((motion, if forward { n } else { -n }, a));
            }
        }
    }
    let (_, f, a) = best?;
    let tilt = if spec.is_continuous() {
        wrap_angle(a)
    } else {
        a
    };
    Some((f, tilt))
}

/// Steps 2–3 for one thruster: the sign whose (convexified) sector lies
/// closest to (f_a, f_b), ties broken by less servo motion.
pub(crate) fn choose_sector(spec: &TiltLimits, reach: &TiltReach, fa: f64, fb: f64) -> Sector {
    let v = [fa, fb];
    let dir = if fa == 0.0 && fb == 0.0 {
        reach.from_rad
    } else {
        fb.atan2(fa)
    };
    let fwd = Sector::new(spec, reach, true, dir);
    let rev = Sector::new(spec, reach, false, dir);
    if rev.radius <= 0.0 {
        return fwd;
    }
    let (df, dr) = (fwd.distance(v), rev.distance(v));
    let tie = (df - dr).abs() <= 1e-12 * (1.0 + fa.hypot(fb));
    if tie {
        let from = reach.from_rad;
        let mf = wrap_angle(dir - from).abs();
        let mr = wrap_angle(dir + PI - from).abs();
        if mr < mf { rev } else { fwd }
    } else if dr < df {
        rev
    } else {
        fwd
    }
}

/// Step 5 for one thruster: (f, α) from a point (f_a, f_b) of its sector,
/// clamped into the limits, and which limits bind.
pub(crate) fn command_one(
    spec: &TiltLimits,
    s: &Sector,
    r: &TiltReach,
    fa: f64,
    fb: f64,
    dt_s: f64,
) -> (f64, f64, BindingLimits) {
    let n = fa.hypot(fb).min(s.radius);
    if n <= 1e-12 * s.radius {
        return (0.0, r.from_rad, BindingLimits::default());
    }
    // Force direction clamped into the (convexified) sector, then the
    // tilt for the chosen sign, clamped into the true interval I.
    let shift = if s.forward { 0.0 } else { PI };
    let a = if s.full {
        wrap_angle(fb.atan2(fa) + shift)
    } else {
        let d = wrap_angle(fb.atan2(fa) - s.mid).clamp(-s.half, s.half);
        let a = s.mid + d - shift;
        // Express relative to I's midpoint, then clamp into I.
        let m = r.mid();
        (m + wrap_angle(a - m)).clamp(r.lo_rad, r.hi_rad)
    };
    let a = if spec.is_continuous() {
        wrap_angle(a)
    } else {
        a
    };
    let f = if s.forward { n } else { -n };
    let thrust = f.clamp(spec.thrust_min_n, spec.thrust_max_n);
    let delta = spec.tilt_rate_max_rad_s * dt_s;
    let moved = servo_motion(spec, r.from_rad, a);
    let binding = BindingLimits {
        thrust: n >= s.radius * (1.0 - BIND_TOL),
        tilt_rate: !r.full && moved >= delta * (1.0 - BIND_TOL),
        tilt_range: spec.tilt_range_rad.is_some_and(|[lo, hi]| {
            let tol = BIND_TOL * (hi - lo);
            a <= lo + tol || a >= hi - tol
        }),
    };
    (thrust, a, binding)
}

/// The tilt for a thruster the optimum leaves at zero thrust: turned toward
/// the direction of its part (f_a, f_b) of u* (forward, or reverse where
/// that reaches it with less servo motion), as far as the servo gets in one
/// period; the present tilt when u* asks nothing of it.
///
/// At zero thrust the tilt changes no force, so this leaves the period's
/// wrench as it is. Holding the tilt instead can stall the allocator: when
/// neither of the narrow sectors the servo reaches holds a force that
/// brings B u closer to τ, the optimum is zero thrust, the tilt stays, and
/// the next period poses the same problem while τ grows.
pub(crate) fn idle_tilt(spec: &TiltLimits, reach: &TiltReach, fa: f64, fb: f64) -> f64 {
    let from = reach.from_rad;
    if fa == 0.0 && fb == 0.0 {
        return from;
    }
    let dir = fb.atan2(fa);
    // The wanted tilt for each sign, as the nearest turn to the present one.
    let toward = |target: f64| from + wrap_angle(target - from);
    let forward = toward(dir);
    let target = if spec.reach_n(false) > 0.0 {
        let reverse = toward(dir + PI);
        if (reverse - from).abs() < (forward - from).abs() {
            reverse
        } else {
            forward
        }
    } else {
        forward
    };
    let a = if reach.full {
        target
    } else {
        target.clamp(reach.lo_rad, reach.hi_rad)
    };
    if spec.is_continuous() {
        wrap_angle(a)
    } else {
        a
    }
}

/// Servo travel from `from` to `to`: shortest way round for a continuous
/// servo, straight otherwise.
#[inline]
pub(crate) fn servo_motion(spec: &TiltLimits, from: f64, to: f64) -> f64 {
    if spec.is_continuous() {
        wrap_angle(to - from).abs()
    } else {
        (to - from).abs()
    }
}

/// The per-thruster geometry on its own, where the allocator's tests
/// through the public API cannot place a force on an edge or a tie.
#[cfg(test)]
mod tests {
    use super::*;

    fn limits(thrust_min_n: f64, tilt_rate_max_rad_s: f64) -> TiltLimits {
        TiltLimits {
            thrust_max_n: 10.0,
            thrust_min_n,
            tilt_range_rad: None,
            tilt_rate_max_rad_s,
        }
    }

    /// The nearest point of the sector by search over a polar grid
    /// (400 radii × 2,000 angles): an independent reference for the
    /// closed form. Its spacing, 0.025 m radially and under 0.002 rad ×
    /// 10 N across, bounds how far above the true distance it can lie.
    fn grid_distance(s: &Sector, v: [f64; 2]) -> f64 {
        let mut best = f64::INFINITY;
        for i in 0..=400 {
            let r = s.radius * f64::from(i) / 400.0;
            for j in 0..=2000 {
                let a = s.mid - s.half + 2.0 * s.half * f64::from(j) / 2000.0;
                let (sin, cos) = a.sin_cos();
                best = best.min((v[0] - r * cos).hypot(v[1] - r * sin));
            }
        }
        best
    }

    /// Points outside a wedge narrower than the half-plane, beyond either
    /// edge, beyond the arc and behind the apex. Catches a wrong edge
    /// projection (t = v·e): its point is on the edge but not the nearest.
    #[test]
    fn val_sector_projection_is_the_nearest_point() {
        let s = Sector {
            forward: true,
            radius: 10.0,
            full: false,
            mid: 0.4,
            half: 0.3,
        };
        for v in [
            [1.0, 5.0],
            [4.0, -3.0],
            [14.0, 9.0],
            [-2.0, -1.0],
            [3.0, 9.0],
        ] {
            let p = s.project(v);
            let d = (v[0] - p[0]).hypot(v[1] - p[1]);
            let angle = wrap_angle(p[1].atan2(p[0]) - s.mid).abs();
            assert!(
                p[0].hypot(p[1]) <= s.radius * (1.0 + 1e-12),
                "{v:?} → {p:?}"
            );
            let apex = p == [0.0, 0.0];
            assert!(
                apex || angle <= s.half + 1e-12,
                "{v:?} → {p:?} outside the wedge"
            );
            let reference = grid_distance(&s, v);
            // The grid cannot beat the true nearest point; its spacing
            // (see grid_distance) keeps it within 0.02 of it.
            assert!(d <= reference + 1e-12, "{v:?}: {d} > grid {reference}");
            assert!(reference - d <= 0.02, "{v:?}: {d} vs grid {reference}");
        }
    }

    /// A force of exactly the thrust limit is realised by the full forward
    /// thrust (the limit is attainable), not refused. Catches `n ≥ limit`
    /// skipping the forward sign.
    #[test]
    fn val_exact_one_accepts_a_force_at_the_limit() {
        // Reverse thrust too weak for the force, so only forward can do it.
        let spec = limits(-5.0, 1.0);
        let reach = TiltReach::new(&spec, 0.0, 0.1);
        let (f, a) = exact_one(&spec, &reach, 10.0, 0.0).expect("10 N along x is attainable");
        assert_eq!((f, a), (10.0, 0.0));
    }

    /// At a tie in servo motion, forward thrust is kept (the order the
    /// docs state). Catches `≤` in place of `<`, which picks reverse.
    #[test]
    fn val_exact_one_keeps_forward_at_a_tie() {
        // A continuous servo that reaches every tilt; from 0, a force
        // along +y is π/2 away by either sign.
        let spec = limits(-10.0, 40.0);
        let reach = TiltReach::new(&spec, 0.0, 0.1);
        assert!(reach.full);
        let fwd = servo_motion(&spec, 0.0, reach.tilt_for(FRAC_PI_2, true).unwrap());
        let rev = servo_motion(&spec, 0.0, reach.tilt_for(FRAC_PI_2, false).unwrap());
        assert_eq!(
            fwd.to_bits(),
            rev.to_bits(),
            "the case must be a tie to the bit"
        );
        let (f, a) = exact_one(&spec, &reach, 0.0, 1.0).unwrap();
        assert_eq!((f, a), (1.0, FRAC_PI_2));
    }

    /// A reach wider than the half-plane is convexified toward the force:
    /// a force the servo reaches in one period (here along +x, with one
    /// component zero) lies in the chosen sector. Catches orienting by the
    /// present tilt whenever a component (or only one) is zero.
    #[test]
    fn val_choose_sector_orients_toward_the_force() {
        // No reverse thrust; tilt 1.8 rad with 2 rad of reach either way,
        // so 0 is reachable but more than π/2 from the present tilt.
        let spec = limits(0.0, 20.0);
        let reach = TiltReach::new(&spec, 1.8, 0.1);
        assert!(!reach.full && reach.half() > FRAC_PI_2);
        assert!(reach.tilt_for(0.0, true).is_some());
        let s = choose_sector(&spec, &reach, 5.0, 0.0);
        assert!(s.forward);
        // Inside the sector, the projection leaves the force as it is.
        assert_eq!(
            s.project([5.0, 0.0]).map(f64::to_bits),
            [5.0, 0.0].map(f64::to_bits)
        );
    }
}

#[cfg(test)]
mod idle_tests {
    use super::*;

    fn limits(thrust_min_n: f64, tilt_range_rad: Option<[f64; 2]>) -> TiltLimits {
        TiltLimits {
            thrust_max_n: 10.0,
            thrust_min_n,
            tilt_range_rad,
            tilt_rate_max_rad_s: 1.0,
        }
    }

    /// A servo at zero thrust turns toward its part of u*: the full step
    /// Δ = 0.1 rad (1 rad/s over 0.1 s) when the target is farther, the
    /// target itself when nearer, the reverse direction when that is the
    /// shorter turn and reverse thrust exists, never when it does not, and
    /// not at all for a zero part. Catches the tilt held (the stall), the
    /// step unclamped, and either sign rule turned round.
    #[test]
    fn val_idle_tilt_turns_toward_the_wanted_direction() {
        let dt = 0.1;
        let both = limits(-10.0, None);
        let forward_only = limits(0.0, None);
        let at = |spec: &TiltLimits, from: f64, f: [f64; 2]| {
            idle_tilt(spec, &TiltReach::new(spec, from, dt), f[0], f[1])
        };
        // Wanted direction +1.0 rad (forward) or 1.0 − π (reverse) from 0.
        let (s, c) = 1.0_f64.sin_cos();
        assert!(
            (at(&both, 0.0, [c, s]) - 0.1).abs() < 1e-15,
            "full step toward +1"
        );
        assert!(
            (at(&both, 0.95, [c, s]) - 1.0).abs() < 1e-15,
            "the target when within reach"
        );
        // From 3.0 the reverse tilt 1 + π ≡ −2.14 is 0.86 away, the forward
        // one 2.0: reverse, through +π.
        let rev = at(&both, 3.0, [c, s]);
        assert!(
            (rev - 3.1).abs() < 1e-12,
            "reverse is the shorter turn: {rev}"
        );
        let fwd = at(&forward_only, 3.0, [c, s]);
        assert!((fwd - 2.9).abs() < 1e-12, "no reverse thrust: {fwd}");
        assert_eq!(at(&both, 0.7, [0.0, 0.0]).to_bits(), 0.7_f64.to_bits());
    }

    /// A servo with a range stops at the range's end.
    #[test]
    fn val_idle_tilt_stays_in_the_range() {
        let spec = limits(0.0, Some([-0.5, 0.5]));
        let reach = TiltReach::new(&spec, 0.45, 0.1);
        let a = idle_tilt(&spec, &reach, 0.0, 1.0); // wanted: +π/2
        assert_eq!(a.to_bits(), 0.5_f64.to_bits());
    }
}
