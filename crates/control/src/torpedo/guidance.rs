//! Path following of straight legs: the legs between waypoints, and
//! integral line-of-sight (ILOS) guidance along them.

use hmauv_model::wrap_angle;

/// Why a list of legs was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LegsError {
    /// Fewer than two waypoints.
    #[error("needs at least two waypoints, got {0}")]
    TooFew(usize),
    /// A coordinate is NaN or infinite.
    #[error("waypoint {index}: {value} is not finite")]
    NonFinite {
        /// The waypoint.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Two consecutive waypoints coincide in the horizontal plane: the leg
    /// has no direction.
    #[error("leg {index} (waypoints {index} to {}) has zero horizontal length", .index + 1)]
    ZeroLength {
        /// The leg (its first waypoint).
        index: usize,
    },
}

/// Straight legs between waypoints [x, y, z] (NED, m): leg k runs from
/// waypoint k to k + 1, its course π_k = atan2(Δy, Δx), its depth the
/// depth of its end.
#[derive(Debug, Clone, PartialEq)]
pub struct Legs {
    points: Vec<[f64; 3]>,
    /// (cos π_k, sin π_k, horizontal length) of each leg.
    frames: Vec<(f64, f64, f64)>,
}

/// Where a position is relative to one leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegPosition {
    /// The leg.
    pub leg: usize,
    /// Along-track distance x_e from the leg's start, m (the
    /// path-tangential frame of Fossen 2021 §12.4).
    pub along_m: f64,
    /// Cross-track error y_e, m, positive to starboard of the leg.
    pub cross_m: f64,
}

impl Legs {
    /// The legs through `points`, each of non-zero horizontal length.
    pub fn new(points: Vec<[f64; 3]>) -> Result<Self, LegsError> {
        if points.len() < 2 {
            return Err(LegsError::TooFew(points.len()));
        }
        for (index, p) in points.iter().enumerate() {
            if let Some(&value) = p.iter().find(|x| !x.is_finite()) {
                return Err(LegsError::NonFinite { index, value });
            }
        }
        let mut frames = Vec::with_capacity(points.len() - 1);
        for (index, w) in points.windows(2).enumerate() {
            let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
            let len = dx.hypot(dy);
            if !(len > 0.0 && len.is_finite()) {
                return Err(LegsError::ZeroLength { index });
            }
            frames.push((dx / len, dy / len, len));
        }
        Ok(Self { points, frames })
    }

    /// How many legs.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Never true (a validated list has a leg).
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// The waypoints.
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }

    /// π_k, rad.
    pub fn course_rad(&self, leg: usize) -> f64 {
        let (c, s, _) = self.frames[leg];
        s.atan2(c)
    }

    /// The horizontal length of leg `leg`, m.
    pub fn length_m(&self, leg: usize) -> f64 {
        self.frames[leg].2
    }

    /// The depth leg `leg` is flown at (its end's z), m.
    pub fn depth_m(&self, leg: usize) -> f64 {
        self.points[leg + 1][2]
    }

    /// (x, y) relative to leg `leg` in its path-tangential frame (Fossen
    /// 2021 §12.4):
    ///
    /// ```text
    /// x_e =  (x − x_k) cos π_k + (y − y_k) sin π_k
    /// y_e = −(x − x_k) sin π_k + (y − y_k) cos π_k
    /// ```
    pub fn position_on(&self, leg: usize, x: f64, y: f64) -> LegPosition {
        let (c, s, _) = self.frames[leg];
        let (dx, dy) = (x - self.points[leg][0], y - self.points[leg][1]);
        LegPosition {
            leg,
            along_m: dx * c + dy * s,
            cross_m: -dx * s + dy * c,
        }
    }

    /// The leg nearest to (x, y) (the distance to the segment, the first
    /// of equals) and the position on it: what the metrics judge a
    /// vehicle against, independent of any autopilot's leg switching.
    pub fn nearest(&self, x: f64, y: f64) -> LegPosition {
        let mut best = (f64::INFINITY, self.position_on(0, x, y));
        for leg in 0..self.len() {
            let p = self.position_on(leg, x, y);
            let beyond = if p.along_m < 0.0 {
                -p.along_m
            } else {
                (p.along_m - self.length_m(leg)).max(0.0)
            };
            let d2 = beyond * beyond + p.cross_m * p.cross_m;
            if d2 < best.0 {
                best = (d2, p);
            }
        }
        best.1
    }

    /// The distance along the path of a point at `p`: the lengths of the
    /// legs before `p.leg` plus `p.along_m` (clamped to the leg).
    pub fn progress_m(&self, p: &LegPosition) -> f64 {
        let before: f64 = (0..p.leg).map(|k| self.length_m(k)).sum();
        before + p.along_m.clamp(0.0, self.length_m(p.leg))
    }
}

/// ILOS settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IlosSettings {
    /// Δ > 0, the lookahead distance, m.
    pub lookahead_m: f64,
    /// κ ≥ 0, the integral gain (0: plain LOS).
    pub integral_gain: f64,
    /// R > 0: the next leg starts within R of the leg's end, or past it.
    pub acceptance_radius_m: f64,
}

/// Integral line-of-sight guidance (Fossen 2021 §12.4.2; Børhaug, Pavlov
/// & Pettersen 2008): on leg k with course π_k and cross-track error y_e,
///
/// ```text
/// ψ_d = π_k − atan(K_p (y_e + κ y_int)),   K_p = 1/Δ
/// ẏ_int = Δ y_e / (Δ² + (y_e + κ y_int)²)
/// ```
///
/// y_int by forward Euler over the control period; it compensates a
/// constant current's drift (the crab angle), which plain LOS leaves as a
/// steady cross-track error. The next leg starts when the vehicle is within
/// R of the leg's end or past it along the track; y_int restarts at 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Ilos {
    legs: Legs,
    settings: IlosSettings,
    leg: usize,
    y_int: f64,
}

impl Ilos {
    /// ILOS along `legs` (the settings checked by the caller's file).
    pub fn new(legs: Legs, settings: IlosSettings) -> Self {
        Self {
            legs,
            settings,
            leg: 0,
            y_int: 0.0,
        }
    }

    /// Restarts on the first leg.
    pub fn reset(&mut self) {
        self.leg = 0;
        self.y_int = 0.0;
    }

    /// The legs.
    pub fn legs(&self) -> &Legs {
        &self.legs
    }

    /// The leg being flown.
    pub fn leg(&self) -> usize {
        self.leg
    }

    /// The desired heading ψ_d (rad, in (−π, π]) and depth (m) for a
    /// vehicle at (x, y), advancing the integral by `dt_s`.
    pub fn update(&mut self, x: f64, y: f64, dt_s: f64) -> (f64, f64) {
        let last = self.legs.len() - 1;
        while self.leg < last {
            let p = self.legs.position_on(self.leg, x, y);
            let end = self.legs.points()[self.leg + 1];
            let r = (end[0] - x).hypot(end[1] - y);
            if r <= self.settings.acceptance_radius_m || p.along_m >= self.legs.length_m(self.leg) {
                self.leg += 1;
                self.y_int = 0.0;
            } else {
                break;
            }
        }
        let p = self.legs.position_on(self.leg, x, y);
        let delta = self.settings.lookahead_m;
        let kappa = self.settings.integral_gain;
        let e = p.cross_m + kappa * self.y_int;
        let psi_d = wrap_angle(self.legs.course_rad(self.leg) - (e / delta).atan());
        self.y_int += dt_s * delta * p.cross_m / (delta * delta + e * e);
        (psi_d, self.legs.depth_m(self.leg))
    }
}
