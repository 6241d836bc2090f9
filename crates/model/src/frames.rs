//! Reference frames, frame-tagged vectors and the kinematic Jacobian J(η).
//!
//! Conventions (Fossen 2021, ch. 2):
//! * **NED** earth frame `{n}`: x north, y east, z down, treated as inertial.
//! * **Body** frame `{b}`: x forward, y starboard, z down, origin at the
//!   body-fixed reference point CO (the paper places it at the CG).
//! * Attitude: zyx Euler angles Θ = (φ, θ, ψ), R = R_z(ψ) R_y(θ) R_x(φ)
//!   rotates body-frame vectors into NED (`ned_from_body`).
//! * SI units throughout: m, s, rad, N, N·m, kg.
//!
//! ## The paper's names against ours
//!
//! The paper swaps the labels of the two kinematic blocks.
//!
//! | quantity | the paper | printed as | here |
//! |---|---|---|---|
//! | body linear velocity → NED position rate | J₂(η₂) | Eq. 4 | [`rotation_ned_from_body`] (Fossen's R(Θ), J₁) |
//! | body angular rate → Euler-angle rate | J₁(η₁) | Eq. 6 | [`euler_rate_from_body_rate`] (Fossen's T(Θ), J₂) |
//! | J(η) | `[J1, J2]ᵀ` (Eq. 15) | — | [`Jacobian`](crate::Jacobian), block-diagonal diag(R, T) |
//!
//! The paper also says Eq. 4 transforms "rotational velocities" and Eq. 6
//! "translational velocity"; it is the other way round, as the matrices
//! themselves show (Eq. 4 is a rotation matrix, Eq. 6 contains tan θ).

use core::marker::PhantomData;
use core::ops::{Add, Mul, Neg, Sub};

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Marker for the north-east-down earth frame `{n}`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ned;
/// Marker for the body-fixed frame `{b}` (x forward, y starboard, z down).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Body;

/// A 3-vector whose coordinates are expressed in frame `F`.
///
/// Vectors of different frames do not add: `Vec3<Body> + Vec3<Ned>` does not
/// compile. Cross the frames with a [`Rotation`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vec3<F> {
    /// Raw coordinates in frame `F`.
    pub xyz: Vector3<f64>,
    frame: PhantomData<F>,
}

impl<F> Vec3<F> {
    /// A vector from its three coordinates in frame `F`.
    #[inline]
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self::from_vector(Vector3::new(x, y, z))
    }
    /// Wraps raw coordinates, declaring them to be in frame `F`.
    #[inline]
    pub const fn from_vector(xyz: Vector3<f64>) -> Self {
        Self {
            xyz,
            frame: PhantomData,
        }
    }
    /// The zero vector.
    #[inline]
    pub fn zeros() -> Self {
        Self::from_vector(Vector3::zeros())
    }
    /// Cross product, both operands in the same frame.
    #[inline]
    pub fn cross(&self, other: &Self) -> Self {
        Self::from_vector(self.xyz.cross(&other.xyz))
    }
    /// Dot product, both operands in the same frame.
    #[inline]
    pub fn dot(&self, other: &Self) -> f64 {
        self.xyz.dot(&other.xyz)
    }
    /// Euclidean norm.
    #[inline]
    pub fn norm(&self) -> f64 {
        self.xyz.norm()
    }
}

impl<F> Add for Vec3<F> {
    type Output = Self;
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self::from_vector(self.xyz + rhs.xyz)
    }
}
impl<F> Sub for Vec3<F> {
    type Output = Self;
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self::from_vector(self.xyz - rhs.xyz)
    }
}
impl<F> Neg for Vec3<F> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self::from_vector(-self.xyz)
    }
}
impl<F> Mul<f64> for Vec3<F> {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: f64) -> Self {
        Self::from_vector(self.xyz * rhs)
    }
}

/// A proper rotation taking coordinates in frame `From` to frame `To`.
///
/// `Rotation<Ned, Body>` is `ned_from_body` = R(Θ) of Fossen 2021 Eq. 2.18
/// (the paper's Eq. 4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotation<To, From> {
    /// The orthonormal matrix, `v_to = matrix · v_from` (private: only the
    /// constructors may promise orthonormality).
    matrix: Matrix3<f64>,
    frames: PhantomData<(To, From)>,
}

impl<To, From> Rotation<To, From> {
    /// The orthonormal matrix, `v_to = matrix · v_from`.
    #[inline(always)]
    pub fn matrix(&self) -> &Matrix3<f64> {
        &self.matrix
    }

    /// Wraps a matrix the caller guarantees to be orthonormal with det = +1.
    #[inline]
    pub const fn from_matrix_unchecked(matrix: Matrix3<f64>) -> Self {
        Self {
            matrix,
            frames: PhantomData,
        }
    }
    /// The inverse rotation (the transpose).
    #[inline]
    pub fn inverse(&self) -> Rotation<From, To> {
        Rotation::from_matrix_unchecked(self.matrix.transpose())
    }
}

impl<To, From> Mul<Vec3<From>> for Rotation<To, From> {
    type Output = Vec3<To>;
    #[inline]
    fn mul(self, rhs: Vec3<From>) -> Vec3<To> {
        Vec3::from_vector(self.matrix * rhs.xyz)
    }
}

/// zyx Euler angles Θ = (φ, θ, ψ): roll, pitch, yaw in radians.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EulerZyx {
    /// Roll φ about body x, rad.
    pub roll_rad: f64,
    /// Pitch θ about the intermediate y axis, rad.
    pub pitch_rad: f64,
    /// Yaw ψ about NED z, rad.
    pub yaw_rad: f64,
}

impl EulerZyx {
    /// From (φ, θ, ψ) in radians.
    #[inline]
    pub const fn new(roll_rad: f64, pitch_rad: f64, yaw_rad: f64) -> Self {
        Self {
            roll_rad,
            pitch_rad,
            yaw_rad,
        }
    }
}

/// Generalised velocity ν = [u v w p q r]ᵀ in the body frame (paper Eq. 2),
/// m/s and rad/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyVelocity(pub Vector6<f64>);

impl BodyVelocity {
    /// ν = 0.
    #[inline]
    pub fn zeros() -> Self {
        Self(Vector6::zeros())
    }
    /// ν₁ = [u v w]ᵀ, m/s, body frame.
    #[inline]
    pub fn linear_m_s(&self) -> Vec3<Body> {
        Vec3::from_vector(self.0.fixed_rows::<3>(0).into_owned())
    }
    /// ν₂ = ω = [p q r]ᵀ, rad/s, body frame.
    #[inline]
    pub fn angular_rad_s(&self) -> Vec3<Body> {
        Vec3::from_vector(self.0.fixed_rows::<3>(3).into_owned())
    }
    /// Stacks ν₁ and ν₂.
    #[inline]
    pub fn from_parts(linear_m_s: Vec3<Body>, angular_rad_s: Vec3<Body>) -> Self {
        Self(stack(&linear_m_s.xyz, &angular_rad_s.xyz))
    }
}

/// Generalised force τ = [X Y Z K M N]ᵀ in the body frame, N and N·m,
/// about the body origin CO.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyWrench(pub Vector6<f64>);

impl BodyWrench {
    /// τ = 0.
    #[inline]
    pub fn zeros() -> Self {
        Self(Vector6::zeros())
    }
    /// [X Y Z]ᵀ, N, body frame.
    #[inline]
    pub fn force_n(&self) -> Vec3<Body> {
        Vec3::from_vector(self.0.fixed_rows::<3>(0).into_owned())
    }
    /// [K M N]ᵀ, N·m, body frame, about CO.
    #[inline]
    pub fn moment_nm(&self) -> Vec3<Body> {
        Vec3::from_vector(self.0.fixed_rows::<3>(3).into_owned())
    }
    /// Stacks force and moment.
    #[inline]
    pub fn from_parts(force_n: Vec3<Body>, moment_nm: Vec3<Body>) -> Self {
        Self(stack(&force_n.xyz, &moment_nm.xyz))
    }
}

/// Generalised position η = [x y z φ θ ψ]ᵀ: NED position (m) and zyx Euler
/// angles (rad) (paper Eq. 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NedPose(pub Vector6<f64>);

impl NedPose {
    /// From a NED position and Euler angles.
    #[inline]
    pub fn new(position_ned_m: Vec3<Ned>, attitude: EulerZyx) -> Self {
        Self(stack(
            &position_ned_m.xyz,
            &Vector3::new(attitude.roll_rad, attitude.pitch_rad, attitude.yaw_rad),
        ))
    }
    /// η₁ = [x y z]ᵀ, m, NED.
    #[inline]
    pub fn position_ned_m(&self) -> Vec3<Ned> {
        Vec3::from_vector(self.0.fixed_rows::<3>(0).into_owned())
    }
    /// η₂ = Θ = (φ, θ, ψ).
    #[inline]
    pub fn attitude(&self) -> EulerZyx {
        EulerZyx::new(self.0[3], self.0[4], self.0[5])
    }
}

/// η̇ = [ẋ ẏ ż φ̇ θ̇ ψ̇]ᵀ: NED position rate (m/s) and Euler-angle rates (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NedPoseRate(pub Vector6<f64>);

/// η̈ = [ẍ ÿ z̈ φ̈ θ̈ ψ̈]ᵀ: NED acceleration (m/s²) and Euler-angle
/// accelerations (rad/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NedPoseAccel(pub Vector6<f64>);

/// A generalised force expressed in the earth frame along η's coordinates
/// (what the earth-frame PID of paper Eq. 16 produces before J(η)ᵀ maps it to
/// the body frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NedGeneralizedForce(pub Vector6<f64>);

/// y = M x for a 6×6 matrix, accumulated column by column
/// (y = Σ_j M[:, j] x_j in j order, the order nalgebra's own product uses,
/// so results are bit-identical to `m * x`), written out so it inlines into
/// the derivative evaluation.
#[inline(always)]
pub fn matvec6(m: &Matrix6<f64>, x: &Vector6<f64>) -> Vector6<f64> {
    let a = m.as_slice();
    let mut y = [0.0; 6];
    for (i, yi) in y.iter_mut().enumerate() {
        *yi = a[i] * x[0];
    }
    for j in 1..6 {
        let xj = x[j];
        let col = &a[6 * j..6 * j + 6];
        for (yi, c) in y.iter_mut().zip(col) {
            *yi += c * xj;
        }
    }
    Vector6::from(y)
}

#[inline]
pub(crate) fn stack(top: &Vector3<f64>, bottom: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(top[0], top[1], top[2], bottom[0], bottom[1], bottom[2])
}

/// The skew-symmetric cross-product matrix S(λ), with S(λ)a = λ × a
/// (Fossen 2021, Eq. 2.10).
#[inline]
pub fn skew(l: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -l[2], l[1], l[2], 0.0, -l[0], -l[1], l[0], 0.0)
}

/// Sines and cosines of the three Euler angles, computed once (private:
/// each pair belongs to one angle; the constructors keep them so).
#[derive(Debug, Clone, Copy)]
pub struct EulerTrig {
    /// sin φ
    sphi: f64,
    /// cos φ
    cphi: f64,
    /// sin θ
    sth: f64,
    /// cos θ
    cth: f64,
    /// sin ψ
    spsi: f64,
    /// cos ψ
    cpsi: f64,
}

impl EulerTrig {
    /// (sin φ, cos φ).
    #[inline(always)]
    pub fn roll(&self) -> (f64, f64) {
        (self.sphi, self.cphi)
    }

    /// (sin θ, cos θ).
    #[inline(always)]
    pub fn pitch(&self) -> (f64, f64) {
        (self.sth, self.cth)
    }

    /// (sin ψ, cos ψ).
    #[inline(always)]
    pub fn yaw(&self) -> (f64, f64) {
        (self.spsi, self.cpsi)
    }

    /// Evaluates the six trigonometric values.
    #[inline]
    pub fn new(att: &EulerZyx) -> Self {
        Self::from_pairs(
            att.roll_rad.sin_cos(),
            att.pitch_rad.sin_cos(),
            att.yaw_rad.sin_cos(),
        )
    }

    /// From (sin, cos) of φ, θ and ψ.
    #[inline(always)]
    fn from_pairs(phi: (f64, f64), theta: (f64, f64), psi: (f64, f64)) -> Self {
        Self {
            sphi: phi.0,
            cphi: phi.1,
            sth: theta.0,
            cth: theta.1,
            spsi: psi.0,
            cpsi: psi.1,
        }
    }

    /// The sines and cosines of the zyx Euler angles of a rotation matrix,
    /// read off its entries without a trigonometric call (Fossen 2021
    /// Eq. 2.18 with θ ∈ [−π/2, π/2], so cos θ ≥ 0):
    ///
    /// ```text
    /// sθ = −R₃₁,  cθ = √(R₃₂² + R₃₃²),
    /// sφ = R₃₂/cθ,  cφ = R₃₃/cθ,  sψ = R₂₁/cθ,  cψ = R₁₁/cθ.
    /// ```
    ///
    /// Agrees with [`EulerTrig::new`] of the angles [`AttitudeQuat::to_euler`]
    /// reads off R to a few ulps. At cθ = 0 exactly (θ = ±90°, where φ and ψ
    /// are not separable) it takes φ = 0: sψ = −R₁₂, cψ = R₂₂.
    ///
    /// [`AttitudeQuat::to_euler`]: crate::AttitudeQuat::to_euler
    #[inline]
    pub fn from_rotation(r: &Rotation<Ned, Body>) -> Self {
        let m = &r.matrix();
        let sth = -m[(2, 0)];
        let cth = (m[(2, 1)] * m[(2, 1)] + m[(2, 2)] * m[(2, 2)]).sqrt();
        if cth > 0.0 {
            Self {
                sphi: m[(2, 1)] / cth,
                cphi: m[(2, 2)] / cth,
                sth,
                cth,
                spsi: m[(1, 0)] / cth,
                cpsi: m[(0, 0)] / cth,
            }
        } else {
            Self {
                sphi: 0.0,
                cphi: 1.0,
                sth,
                cth,
                spsi: -m[(0, 1)],
                cpsi: m[(1, 1)],
            }
        }
    }

    /// The trigonometry of the angles shifted by small increments
    /// δ = (δφ, δθ, δψ), from these values by the addition theorems
    ///
    /// ```text
    /// sin(a + δ) = sin a cos δ + cos a sin δ,
    /// cos(a + δ) = cos a cos δ − sin a sin δ,
    /// sin δ = δ − δ³/3! + δ⁵/5! − δ⁷/7!,   cos δ = 1 − δ²/2! + δ⁴/4! − δ⁶/6! + δ⁸/8!,
    /// ```
    ///
    /// with no call to `sin`/`cos`. The truncated series are exact to
    /// |δ|⁹/9! ≤ 1.6e-22 (sin) and |δ|¹⁰/10! ≤ 3e-25 (cos) for
    /// |δ| ≤ [`SHIFT_MAX_RAD`] = 2⁻⁶, far below one ulp of the values, so
    /// the result agrees with [`EulerTrig::new`] of the shifted angles to a
    /// few ulps (rounding of the products). Returns `None` when some |δ|
    /// exceeds the bound (or is not finite); evaluate directly then.
    ///
    /// Used by the Euler-angle RK4 step, whose stage angles differ from the
    /// step's start by h/2·η̇ or h·η̇ (about 1e-3 rad at h = 1 ms).
    #[inline(always)]
    pub fn shifted(&self, delta_rad: [f64; 3]) -> Option<Self> {
        if !delta_rad.iter().all(|d| d.abs() <= SHIFT_MAX_RAD) {
            return None;
        }
        // Horner form with the reciprocal factorials as constants (their
        // rounding touches only the correction terms, ≤ 1e-16·δ³).
        const S3: f64 = -1.0 / 6.0;
        const S5: f64 = 1.0 / 120.0;
        const S7: f64 = -1.0 / 5040.0;
        const C2: f64 = -0.5;
        const C4: f64 = 1.0 / 24.0;
        const C6: f64 = -1.0 / 720.0;
        const C8: f64 = 1.0 / 40320.0;
        let sc = |d: f64| {
            let d2 = d * d;
            let s = d + d * d2 * (S3 + d2 * (S5 + d2 * S7));
            let c = 1.0 + d2 * (C2 + d2 * (C4 + d2 * (C6 + d2 * C8)));
            (s, c)
        };
        let shift = |sa: f64, ca: f64, d: f64| {
            let (sd, cd) = sc(d);
            (sa * cd + ca * sd, ca * cd - sa * sd)
        };
        Some(Self::from_pairs(
            shift(self.sphi, self.cphi, delta_rad[0]),
            shift(self.sth, self.cth, delta_rad[1]),
            shift(self.spsi, self.cpsi, delta_rad[2]),
        ))
    }
}

/// The largest angle increment [`EulerTrig::shifted`] accepts, rad (2⁻⁶).
pub const SHIFT_MAX_RAD: f64 = 0.015625;

/// The largest angle [`sin_cos_series`] evaluates, rad (2⁻²).
pub const SERIES_MAX_RAD: f64 = 0.25;

/// (sin δ, cos δ) for |δ| ≤ [`SERIES_MAX_RAD`] by the Taylor series to
/// δ¹¹ and δ¹² (Horner form), with no call to `sin`/`cos`:
///
/// ```text
/// sin δ = Σ_{k=0}^{5} (−1)^k δ^{2k+1}/(2k+1)!,   cos δ = Σ_{k=0}^{6} (−1)^k δ^{2k}/(2k)!,
/// ```
///
/// truncated after |δ|¹³/13! ≤ 2.4e-18 and |δ|¹⁴/14! ≤ 4.3e-20, below
/// one ulp of the values, so the result is within a few ulps of `sin_cos`
/// (rounding of the Horner products). `None` beyond the bound or for a
/// non-finite δ.
#[inline(always)]
pub fn sin_cos_series(d: f64) -> Option<(f64, f64)> {
    if d.is_nan() || d.abs() > SERIES_MAX_RAD {
        return None;
    }
    const S: [f64; 5] = [
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
    ];
    const C: [f64; 6] = [
        -0.5,
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
    ];
    let d2 = d * d;
    let s_tail = S.iter().rev().fold(0.0, |acc, k| k + d2 * acc);
    let c_tail = C.iter().rev().fold(0.0, |acc, k| k + d2 * acc);
    Some((d + d * d2 * s_tail, 1.0 + d2 * c_tail))
}

impl EulerTrig {
    /// The trigonometry of the angles turned by δ = (δφ, δθ, δψ) of any
    /// size, by the addition theorems of [`EulerTrig::shifted`], with
    /// (sin δ, cos δ) from [`sin_cos_series`] where |δ| ≤
    /// [`SERIES_MAX_RAD`] and from `sin_cos` otherwise. Within a few ulps
    /// of [`EulerTrig::new`] of the turned angles; repeated, the error
    /// grows by a few ulps per turn (the NMPC's prediction turns about 20
    /// times from one fresh evaluation).
    #[inline]
    pub fn turned(&self, delta_rad: [f64; 3]) -> Self {
        let turn = |sa: f64, ca: f64, d: f64| {
            let (sd, cd) = sin_cos_series(d).unwrap_or_else(|| d.sin_cos());
            (sa * cd + ca * sd, ca * cd - sa * sd)
        };
        Self::from_pairs(
            turn(self.sphi, self.cphi, delta_rad[0]),
            turn(self.sth, self.cth, delta_rad[1]),
            turn(self.spsi, self.cpsi, delta_rad[2]),
        )
    }
}

/// R(Θ) = R_z(ψ) R_y(θ) R_x(φ), body → NED (Fossen 2021 Eq. 2.18; the
/// paper's Eq. 3–4, which it labels J₂).
#[inline]
pub fn rotation_ned_from_body(att: &EulerZyx) -> Rotation<Ned, Body> {
    rotation_from_trig(&EulerTrig::new(att))
}

/// R(Θ) from precomputed sines and cosines; see [`rotation_ned_from_body`].
#[inline]
pub fn rotation_from_trig(t: &EulerTrig) -> Rotation<Ned, Body> {
    let EulerTrig {
        sphi,
        cphi,
        sth,
        cth,
        spsi,
        cpsi,
    } = *t;
    Rotation::from_matrix_unchecked(Matrix3::new(
        cpsi * cth,
        -spsi * cphi + cpsi * sth * sphi,
        spsi * sphi + cpsi * cphi * sth,
        spsi * cth,
        cpsi * cphi + sphi * sth * spsi,
        -cpsi * sphi + sth * spsi * cphi,
        -sth,
        cth * sphi,
        cth * cphi,
    ))
}

/// How close to θ = ±90° the Euler-angle kinematics may go: T(Θ) is refused
/// when |cos θ| < sin([`PITCH_SINGULARITY_MARGIN_RAD`]), i.e. within 1 mrad
/// (0.057°) of the singularity, where |tan θ| would exceed 1000.
pub const PITCH_SINGULARITY_MARGIN_RAD: f64 = 1.0e-3;

/// The zyx Euler-angle kinematics are singular at θ = ±90° (gimbal lock).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "Euler-angle kinematics singular: pitch {} rad is within {} rad of ±90°",
    crate::sig6(.pitch_rad),
    crate::sig6(.margin_rad)
)]
pub struct EulerSingularity {
    /// The offending pitch angle, rad.
    pub pitch_rad: f64,
    /// The margin in force, rad.
    pub margin_rad: f64,
}

#[inline]
fn check_pitch(t: &EulerTrig, pitch_rad: f64) -> Result<(), EulerSingularity> {
    // `is_some_and(Ge)` is false for NaN too, so a NaN pitch is refused.
    let ok = t
        .cth
        .abs()
        .partial_cmp(&PITCH_SINGULARITY_MARGIN_RAD.sin())
        .is_some_and(|o| o.is_ge());
    if !ok {
        return Err(EulerSingularity {
            pitch_rad,
            margin_rad: PITCH_SINGULARITY_MARGIN_RAD,
        });
    }
    Ok(())
}

/// T(Θ): body angular rate ω → Euler-angle rate Θ̇ (Fossen 2021 Eq. 2.41; the
/// paper's Eq. 6, which it labels J₁):
///
/// ```text
///        ⎡1  sφ tθ   cφ tθ ⎤
/// T(Θ) = ⎢0  cφ      −sφ   ⎥
///        ⎣0  sφ/cθ   cφ/cθ ⎦
/// ```
///
/// Returns [`EulerSingularity`] within [`PITCH_SINGULARITY_MARGIN_RAD`] of
/// θ = ±90°, never inf or NaN.
#[inline]
pub fn euler_rate_from_body_rate(att: &EulerZyx) -> Result<Matrix3<f64>, EulerSingularity> {
    t_from_trig(&EulerTrig::new(att), att.pitch_rad)
}

/// T(Θ) from precomputed trigonometry; see [`euler_rate_from_body_rate`].
#[inline]
pub fn t_from_trig(t: &EulerTrig, pitch_rad: f64) -> Result<Matrix3<f64>, EulerSingularity> {
    check_pitch(t, pitch_rad)?;
    let tth = t.sth / t.cth;
    Ok(Matrix3::new(
        1.0,
        t.sphi * tth,
        t.cphi * tth,
        0.0,
        t.cphi,
        -t.sphi,
        0.0,
        t.sphi / t.cth,
        t.cphi / t.cth,
    ))
}

/// T(Θ)⁻¹: Euler-angle rate → body angular rate (Fossen 2021 Eq. 2.42):
///
/// ```text
///          ⎡1   0    −sθ  ⎤
/// T(Θ)⁻¹ = ⎢0   cφ   cθ sφ⎥
///          ⎣0  −sφ   cθ cφ⎦
/// ```
///
/// Defined everywhere (it is singular, not infinite, at θ = ±90°).
#[inline]
pub fn body_rate_from_euler_rate(att: &EulerZyx) -> Matrix3<f64> {
    t_inv_from_trig(&EulerTrig::new(att))
}

/// T(Θ)⁻¹ from precomputed trigonometry; see [`body_rate_from_euler_rate`].
#[inline]
pub fn t_inv_from_trig(t: &EulerTrig) -> Matrix3<f64> {
    Matrix3::new(
        1.0,
        0.0,
        -t.sth,
        0.0,
        t.cphi,
        t.cth * t.sphi,
        0.0,
        -t.sphi,
        t.cth * t.cphi,
    )
}

/// Wraps an angle to (−π, π]: a − 2π·round(a/2π), with −π moved to +π.
/// Angles already in (−π, π] return unchanged without the division and
/// rounding (the common case; bit-identical to the general formula there).
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    if a > -core::f64::consts::PI && a <= core::f64::consts::PI {
        return a;
    }
    let two_pi = core::f64::consts::TAU;
    let mut w = a - two_pi * (a / two_pi).round();
    // `round` leaves w in [−π, π]; move −π to +π.
    if w <= -core::f64::consts::PI {
        w += two_pi;
    }
    w
}
