//! A validated vehicle with its matrices precomputed, and the equations of
//! motion M ν̇ + C(ν)ν + D(ν)ν + g(η) = τ (paper Eq. 7, 14, 21).

use nalgebra::{Matrix6, Vector3, Vector6};

use crate::coriolis::{
    c_a_as_published_eq10, c_rb_as_published_eq10, coriolis_matrix, coriolis_times_momentum,
};
use crate::damping::DampingCoefficients;
use crate::frames::{Body, BodyVelocity, BodyWrench, Ned, Rotation, Vec3, stack};
use crate::hull::HullSpec;
use crate::params::{ParamError, VehicleParams};
use crate::restoring::Hydrostatic;
use crate::structured::Matrix6Product;

/// Which C_RB(ν) the dynamics use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CoriolisModel {
    /// Skew-symmetric (Fossen 2021 Theorem 3.2): the correct model.
    #[default]
    SkewSymmetric,
    /// C_RB exactly as printed in paper Eq. 10 (not skew-symmetric), with the
    /// correct C_A; for measuring the defect only.
    AsPublishedEq10,
}

/// How the equations of motion are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Evaluation {
    /// The optimised hot path: C(ν)ν without forming C, element-wise
    /// products for diagonal matrices, out-of-line rare cases, and in the
    /// Euler-angle RK4 step sin/cos once per step (the stages shift them by
    /// the addition theorems, [`crate::frames::EulerTrig::shifted`]). A
    /// vehicle with a `[hull]` never takes it.
    #[default]
    Fast,
    /// The textbook evaluation, term by term: C_RB(ν), C_A(ν_r) and D(ν_r)
    /// formed as matrices, dense nalgebra products, sin/cos of the Euler
    /// angles evaluated in every RK4 stage. Slower; the yardstick the tests
    /// hold [`Evaluation::Fast`] to (1e-12 relative).
    Reference,
}

/// An ocean current as the dynamics see it at one instant (Fossen 2021
/// §10.3): irrotational, given in NED, with its NED rate of change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentSample {
    /// V_c, m/s, NED.
    pub velocity_ned_m_s: Vec3<Ned>,
    /// dV_c/dt in NED, m/s².
    pub acceleration_ned_m_s2: Vec3<Ned>,
}

/// A vehicle ready to simulate: parameters plus M_RB, M_A, M and M⁻¹
/// (computed once, through a Cholesky factorisation). The products with
/// them use element-wise arithmetic when a matrix is diagonal (see
/// [`Matrix6Product`]; bit-identical to the dense product).
#[derive(Debug, Clone)]
pub struct Vehicle {
    params: VehicleParams,
    m_rb: Matrix6Product,
    m_a: Matrix6Product,
    m: Matrix6Product,
    m_inv: Matrix6Product,
    damping: DampingCoefficients,
    hydrostatic: Hydrostatic,
    /// g(η) ≡ 0 (W = B, r_g = r_b): the term is skipped.
    g_vanishes: bool,
    coriolis: CoriolisModel,
    evaluation: Evaluation,
    /// The streamlined hull's extra forces (`[hull]`); `None`: the
    /// hovering vehicle's equations, unchanged.
    hull: Option<HullSpec>,
}

impl Vehicle {
    /// Validates the parameters (see [`VehicleParams::validate`]) and
    /// precomputes the matrices. `file` names the source in errors.
    pub fn new(params: VehicleParams, file: &str) -> Result<Self, ParamError> {
        params.validate(file)?;
        let m_rb = params.m_rb();
        let m_a = params.m_a();
        let m = m_rb + m_a;
        let chol = m.cholesky().ok_or_else(|| {
            crate::input::Field::new(file, "added_mass.derivatives")
                .invalid("M = M_RB + M_A is not positive-definite")
        })?;
        let m_inv = chol.inverse();
        let [xg, yg, zg] = params.rigid_body.cg_m;
        let [xb, yb, zb] = params.cb_m();
        let hydrostatic = Hydrostatic {
            weight_n: params.weight_n(),
            buoyancy_n: params.buoyancy_n(),
            cg_m: Vec3::new(xg, yg, zg),
            cb_m: Vec3::new(xb, yb, zb),
        };
        let damping = DampingCoefficients::from_derivatives(
            &params.damping.linear,
            &params.damping.quadratic,
        );
        Ok(Self {
            m_rb: Matrix6Product::new(m_rb),
            m_a: Matrix6Product::new(m_a),
            m: Matrix6Product::new(m),
            m_inv: Matrix6Product::new(m_inv),
            damping,
            g_vanishes: hydrostatic.vanishes(),
            hydrostatic,
            coriolis: CoriolisModel::SkewSymmetric,
            // A hull's terms are evaluated term by term (the reference
            // path); the fast path stays the hovering vehicles' alone.
            evaluation: if params.hull.is_some() {
                Evaluation::Reference
            } else {
                Evaluation::Fast
            },
            hull: params.hull,
            params,
        })
    }

    /// Loads and validates a vehicle file.
    pub fn load(path: &std::path::Path) -> Result<Self, ParamError> {
        Self::load_from(&crate::Files::disk(), path)
    }

    /// [`Vehicle::load`] through `files` (a vehicle held in memory is read
    /// from there).
    pub fn load_from(files: &crate::Files, path: &std::path::Path) -> Result<Self, ParamError> {
        let params = VehicleParams::load_from(files, path)?;
        Self::new(params, &path.display().to_string())
    }

    /// The same vehicle with another C_RB model.
    pub fn with_coriolis(mut self, model: CoriolisModel) -> Self {
        self.coriolis = model;
        self
    }

    /// The same vehicle evaluated another way (see [`Evaluation`]). A
    /// vehicle with a `[hull]` has one evaluation, term by term
    /// ([`Evaluation::Reference`]), whatever is asked.
    pub fn with_evaluation(mut self, evaluation: Evaluation) -> Self {
        self.evaluation = if self.hull.is_some() {
            Evaluation::Reference
        } else {
            evaluation
        };
        self
    }

    /// How the dynamics are evaluated.
    pub fn evaluation(&self) -> Evaluation {
        self.evaluation
    }

    /// The parameters it was built from.
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }
    /// M_RB (paper Eq. 13).
    pub fn m_rb(&self) -> &Matrix6<f64> {
        self.m_rb.matrix()
    }
    /// M_A (paper Eq. 13).
    pub fn m_a(&self) -> &Matrix6<f64> {
        self.m_a.matrix()
    }
    /// M = M_RB + M_A.
    pub fn mass_matrix(&self) -> &Matrix6<f64> {
        self.m.matrix()
    }
    /// M⁻¹ (from the Cholesky factor).
    pub fn mass_matrix_inverse(&self) -> &Matrix6<f64> {
        self.m_inv.matrix()
    }
    /// Damping magnitudes.
    pub fn damping(&self) -> &DampingCoefficients {
        &self.damping
    }
    /// Weight, buoyancy, CG and CB.
    pub fn hydrostatic(&self) -> &Hydrostatic {
        &self.hydrostatic
    }
    /// The C_RB model in force.
    pub fn coriolis_model(&self) -> CoriolisModel {
        self.coriolis
    }

    /// Kinetic energy T = ½ νᵀ M ν, J, with M = M_RB + M_A (fluid kinetic
    /// energy included); conserved by the undamped, unforced dynamics.
    pub fn kinetic_energy_j(&self, nu: &BodyVelocity) -> f64 {
        0.5 * nu.0.dot(&(self.m.matrix() * nu.0))
    }

    /// C(ν)ν + D(ν)ν in still water (paper Eq. 14): C of the vehicle's
    /// [`CoriolisModel`] — for the skew-symmetric form from one product
    /// p = Mν without forming C (Fossen 2021 Thm 3.2, C is linear in M) —
    /// and D(ν)ν element-wise.
    #[inline(always)]
    fn coriolis_damping(&self, nu: &Vector6<f64>) -> Vector6<f64> {
        let c = match self.coriolis {
            CoriolisModel::SkewSymmetric => coriolis_times_momentum(&self.m.mul(nu), nu),
            CoriolisModel::AsPublishedEq10 => self.coriolis_as_published(nu),
        };
        c + self.damping.times(nu)
    }

    /// (C_RB + C_A)(ν)ν as printed in Eq. 10; out of line, off the hot path.
    #[inline(never)]
    fn coriolis_as_published(&self, nu: &Vector6<f64>) -> Vector6<f64> {
        (c_rb_as_published_eq10(&self.params, nu) + c_a_as_published_eq10(&self.params, nu)) * nu
    }

    /// g(η) (paper Eq. 7, Fossen 2021 Eq. 4.6) from R(Θ)'s third row
    /// (the NED down axis in body coordinates); `None` when W = B and
    /// r_g = r_b, where it vanishes identically.
    #[inline(always)]
    fn restoring(&self, ned_from_body: &Rotation<Ned, Body>) -> Option<Vector6<f64>> {
        (!self.g_vanishes).then(|| {
            let down = Vec3::<Body>::from_vector(ned_from_body.matrix().row(2).transpose());
            self.hydrostatic.g(&down)
        })
    }

    /// The still-water forcing n(ν, η) = C(ν)ν + D(ν)ν + g(η) (paper Eq. 14
    /// with g of Eq. 7), so that M ν̇ = τ − n: the very terms
    /// [`Vehicle::acceleration`] subtracts without a current. Model-based
    /// controllers (computed torque, sliding mode) call this instead of
    /// re-deriving the model.
    #[inline]
    pub fn forcing(&self, nu: &BodyVelocity, ned_from_body: &Rotation<Ned, Body>) -> Vector6<f64> {
        if let Some(hull) = &self.hull {
            return -self.hull_rhs(hull, &nu.0, ned_from_body, &BodyWrench::zeros(), None);
        }
        let mut n = self.coriolis_damping(&nu.0);
        if let Some(g) = self.restoring(ned_from_body) {
            n += g;
        }
        n
    }

    /// τ − C_RB(ν)ν − C_A(ν_r)ν_r − D(ν_r)ν_r + M_A ν̇_c in a current (Fossen
    /// 2021 §10.3); kept out of line so the still-water path of
    /// [`Vehicle::acceleration`] stays small.
    #[inline(never)]
    fn forcing_in_current(
        &self,
        nu: &Vector6<f64>,
        ned_from_body: &Rotation<Ned, Body>,
        tau: &BodyWrench,
        cur: &CurrentSample,
    ) -> Vector6<f64> {
        let mut rhs = tau.0;
        let body_from_ned = ned_from_body.inverse();
        let vc_body = (body_from_ned * cur.velocity_ned_m_s).xyz;
        let omega = Vector3::new(nu[3], nu[4], nu[5]);
        let vc_dot = -omega.cross(&vc_body) + (body_from_ned * cur.acceleration_ned_m_s2).xyz;
        let nu_c = stack(&vc_body, &Vector3::zeros());
        let nu_r = nu - nu_c;
        let c_rb_nu = match self.coriolis {
            CoriolisModel::SkewSymmetric => coriolis_times_momentum(&self.m_rb.mul(nu), nu),
            CoriolisModel::AsPublishedEq10 => c_rb_as_published_eq10(&self.params, nu) * nu,
        };
        rhs -= c_rb_nu
            + coriolis_times_momentum(&self.m_a.mul(&nu_r), &nu_r)
            + self.damping.times(&nu_r);
        rhs += self.m_a.mul(&stack(&vc_dot, &Vector3::zeros()));
        rhs
    }

    /// ν̇ = M⁻¹(τ − C(ν)ν − D(ν)ν − g(η)) (paper Eq. 14 and 21, with g as in
    /// Eq. 7), given R(Θ) for the restoring forces.
    ///
    /// With a current (Fossen 2021 §10.3), ν_r = ν − ν_c, ν_c = [Rᵀ V_c; 0]:
    ///
    /// ```text
    /// M ν̇ = τ − C_RB(ν)ν − C_A(ν_r)ν_r − D(ν_r)ν_r − g(η) + M_A ν̇_c,
    /// ν̇_c = [−ω × Rᵀ V_c + Rᵀ V̇_c ; 0]
    /// ```
    ///
    /// so the fluid's motion enters only through added mass and damping.
    ///
    /// Cost: without a current and with the skew-symmetric C, C(ν)ν comes
    /// from one product p = Mν (C is linear in M, so C_RB + C_A = C of
    /// M_RB + M_A) without forming C, D(ν)ν element-wise, and ν̇ from the
    /// precomputed M⁻¹; the other cases run out of line. Allocation-free.
    #[inline(always)]
    pub fn acceleration(
        &self,
        nu: &BodyVelocity,
        ned_from_body: &Rotation<Ned, Body>,
        tau: &BodyWrench,
        current: Option<&CurrentSample>,
    ) -> Vector6<f64> {
        let mut rhs = match (current, self.evaluation) {
            (_, Evaluation::Reference) => {
                return self.acceleration_reference(nu, ned_from_body, tau, current);
            }
            (None, Evaluation::Fast) => tau.0 - self.coriolis_damping(&nu.0),
            (Some(cur), Evaluation::Fast) => {
                self.forcing_in_current(&nu.0, ned_from_body, tau, cur)
            }
        };
        if let Some(g) = self.restoring(ned_from_body) {
            rhs -= g;
        }
        self.m_inv.mul(&rhs)
    }

    /// The `[hull]` terms ([`HullSpec`]), if the file has them.
    pub fn hull(&self) -> Option<&HullSpec> {
        self.hull.as_ref()
    }

    /// ν̇ of a vehicle with a `[hull]` (its evaluation is
    /// [`Evaluation::Reference`]): the equation of
    /// [`Vehicle::acceleration`] with the hull's terms,
    ///
    /// ```text
    /// M ν̇ = τ + τ_hull(ν_r) − C_RB(ν)ν − C_A′(ν_r)ν_r − D′(ν_r)ν_r − g(η) + M_A ν̇_c
    /// ```
    ///
    /// τ_hull the body lift and the cross-flow drag, C_A′ the added-mass
    /// Coriolis terms the hull keeps, D′ the linear damping times
    /// e^(−k U_r) plus the quadratic (module [`crate::hull`]). The hovering
    /// vehicles never come here.
    fn acceleration_with_hull(
        &self,
        hull: &HullSpec,
        nu: &BodyVelocity,
        ned_from_body: &Rotation<Ned, Body>,
        tau: &BodyWrench,
        current: Option<&CurrentSample>,
    ) -> Vector6<f64> {
        self.m_inv
            .mul(&self.hull_rhs(hull, &nu.0, ned_from_body, tau, current))
    }

    /// The right-hand side M ν̇ of [`Vehicle::acceleration_with_hull`].
    fn hull_rhs(
        &self,
        hull: &HullSpec,
        nu: &Vector6<f64>,
        ned_from_body: &Rotation<Ned, Body>,
        tau: &BodyWrench,
        current: Option<&CurrentSample>,
    ) -> Vector6<f64> {
        let (nu_c, nu_c_dot) = current_in_body(nu, ned_from_body, current);
        let nu_r = nu - nu_c;
        let c_rb_nu = match self.coriolis {
            CoriolisModel::SkewSymmetric => coriolis_times_momentum(&self.m_rb.mul(nu), nu),
            CoriolisModel::AsPublishedEq10 => c_rb_as_published_eq10(&self.params, nu) * nu,
        };
        let c_a = hull.added_mass_coriolis(coriolis_matrix(self.m_a.matrix(), &nu_r));
        let decay = hull.linear_decay(&nu_r);
        let d = &self.damping;
        let damping = Vector6::from_fn(|i, _| {
            (d.linear[i] * decay[i] + d.quadratic[i] * nu_r[i].abs()) * nu_r[i]
        });
        let down = Vec3::<Body>::from_vector(ned_from_body.matrix().row(2).transpose());
        let g = self.hydrostatic.g(&down);
        tau.0 + hull.forces(&nu_r) - c_rb_nu - c_a * nu_r - damping - g + self.m_a.mul(&nu_c_dot)
    }

    /// ν̇ evaluated the textbook way ([`Evaluation::Reference`]), the same
    /// equation as [`Vehicle::acceleration`]:
    ///
    /// ```text
    /// ν̇ = M⁻¹ (τ − C_RB(ν)ν − C_A(ν_r)ν_r − D(ν_r)ν_r − g(η) + M_A ν̇_c)
    /// ```
    ///
    /// with C_RB and C_A formed by [`crate::coriolis::coriolis_matrix`] (or
    /// as printed in Eq. 10 under [`CoriolisModel::AsPublishedEq10`]), D(ν_r)
    /// by [`DampingCoefficients::matrix`], and nalgebra's dense products.
    #[inline(never)]
    pub fn acceleration_reference(
        &self,
        nu: &BodyVelocity,
        ned_from_body: &Rotation<Ned, Body>,
        tau: &BodyWrench,
        current: Option<&CurrentSample>,
    ) -> Vector6<f64> {
        // A `[hull]` vehicle always comes here (its evaluation is the
        // reference one): its own terms.
        if let Some(hull) = &self.hull {
            return self.acceleration_with_hull(hull, nu, ned_from_body, tau, current);
        }
        let nu = &nu.0;
        let (nu_c, nu_c_dot) = current_in_body(nu, ned_from_body, current);
        let nu_r = nu - nu_c;
        let (c_rb, c_a) = match self.coriolis {
            CoriolisModel::SkewSymmetric => (
                coriolis_matrix(self.m_rb.matrix(), nu),
                coriolis_matrix(self.m_a.matrix(), &nu_r),
            ),
            CoriolisModel::AsPublishedEq10 => (
                c_rb_as_published_eq10(&self.params, nu),
                c_a_as_published_eq10(&self.params, &nu_r),
            ),
        };
        let d = self.damping.matrix(&nu_r);
        let down = Vec3::<Body>::from_vector(ned_from_body.matrix().row(2).transpose());
        let g = self.hydrostatic.g(&down);
        let rhs = tau.0 - c_rb * nu - c_a * nu_r - d * nu_r - g + self.m_a.matrix() * nu_c_dot;
        self.m_inv.matrix() * rhs
    }
}

/// ν_c = [Rᵀ V_c; 0] and ν̇_c = [−ω × Rᵀ V_c + Rᵀ V̇_c; 0] (Fossen 2021
/// §10.3), zero without a current.
pub fn current_in_body(
    nu: &Vector6<f64>,
    ned_from_body: &Rotation<Ned, Body>,
    current: Option<&CurrentSample>,
) -> (Vector6<f64>, Vector6<f64>) {
    match current {
        None => (Vector6::zeros(), Vector6::zeros()),
        Some(cur) => {
            let body_from_ned = ned_from_body.inverse();
            let vc_body = (body_from_ned * cur.velocity_ned_m_s).xyz;
            let omega = Vector3::new(nu[3], nu[4], nu[5]);
            let vc_dot = -omega.cross(&vc_body) + (body_from_ned * cur.acceleration_ned_m_s2).xyz;
            (
                stack(&vc_body, &Vector3::zeros()),
                stack(&vc_dot, &Vector3::zeros()),
            )
        }
    }
}
