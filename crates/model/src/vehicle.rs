//! A validated vehicle with its matrices precomputed, and the equations of
//! motion M ν̇ + C(ν)ν + D(ν)ν + g(η) = τ (paper Eq. 7, 14, 21).

use nalgebra::{Matrix6, Vector3, Vector6};

use crate::coriolis::{c_a_as_published_eq10, c_rb_as_published_eq10, coriolis_times};
use crate::damping::DampingCoefficients;
use crate::frames::{Body, BodyVelocity, BodyWrench, Ned, Rotation, Vec3, matvec6, stack};
use crate::mass::{m_a, m_rb};
use crate::params::{ParamError, VehicleParams};
use crate::restoring::Hydrostatic;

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
/// (computed once, through a Cholesky factorisation).
#[derive(Debug, Clone)]
pub struct Vehicle {
    params: VehicleParams,
    m_rb: Matrix6<f64>,
    m_a: Matrix6<f64>,
    m: Matrix6<f64>,
    m_inv: Matrix6<f64>,
    damping: DampingCoefficients,
    hydrostatic: Hydrostatic,
    /// g(η) ≡ 0 (W = B, r_g = r_b): the term is skipped.
    g_vanishes: bool,
    coriolis: CoriolisModel,
}

impl Vehicle {
    /// Validates the parameters (see [`VehicleParams::validate`]) and
    /// precomputes the matrices. `file` names the source in errors.
    pub fn new(params: VehicleParams, file: &str) -> Result<Self, ParamError> {
        params.validate(file)?;
        let m_rb = m_rb(&params);
        let m_a = m_a(&params);
        let m = m_rb + m_a;
        let chol = m.cholesky().ok_or_else(|| ParamError::Invalid {
            file: file.to_owned(),
            field: "added_mass.derivatives".to_owned(),
            message: "M = M_RB + M_A is not positive-definite".to_owned(),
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
            params,
            m_rb,
            m_a,
            m,
            m_inv,
            damping,
            g_vanishes: hydrostatic.vanishes(),
            hydrostatic,
            coriolis: CoriolisModel::SkewSymmetric,
        })
    }

    /// Loads and validates a vehicle file.
    pub fn load(path: &std::path::Path) -> Result<Self, ParamError> {
        let params = VehicleParams::load(path)?;
        Self::new(params, &path.display().to_string())
    }

    /// The same vehicle with another C_RB model.
    pub fn with_coriolis(mut self, model: CoriolisModel) -> Self {
        self.coriolis = model;
        self
    }

    /// The parameters it was built from.
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }
    /// M_RB (paper Eq. 13).
    pub fn m_rb(&self) -> &Matrix6<f64> {
        &self.m_rb
    }
    /// M_A (paper Eq. 13).
    pub fn m_a(&self) -> &Matrix6<f64> {
        &self.m_a
    }
    /// M = M_RB + M_A.
    pub fn mass_matrix(&self) -> &Matrix6<f64> {
        &self.m
    }
    /// M⁻¹ (from the Cholesky factor).
    pub fn mass_matrix_inverse(&self) -> &Matrix6<f64> {
        &self.m_inv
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
        0.5 * nu.0.dot(&(self.m * nu.0))
    }

    /// C(ν)ν + D(ν)ν with no current, the model's selected C_RB.
    #[inline]
    fn coriolis_damping(&self, nu: &Vector6<f64>) -> Vector6<f64> {
        let c = match self.coriolis {
            CoriolisModel::SkewSymmetric => coriolis_times(&self.m, nu),
            CoriolisModel::AsPublishedEq10 => {
                (c_rb_as_published_eq10(&self.params, nu) + c_a_as_published_eq10(&self.params, nu))
                    * nu
            }
        };
        c + self.damping.times(nu)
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
    /// Allocation-free (fixed-size types).
    #[inline]
    pub fn acceleration(
        &self,
        nu: &BodyVelocity,
        ned_from_body: &Rotation<Ned, Body>,
        tau: &BodyWrench,
        current: Option<&CurrentSample>,
    ) -> Vector6<f64> {
        let nu = &nu.0;
        let mut rhs = tau.0;
        match current {
            None => rhs -= self.coriolis_damping(nu),
            Some(cur) => {
                let body_from_ned = ned_from_body.inverse();
                let vc_body = (body_from_ned * cur.velocity_ned_m_s).xyz;
                let omega = Vector3::new(nu[3], nu[4], nu[5]);
                let vc_dot =
                    -omega.cross(&vc_body) + (body_from_ned * cur.acceleration_ned_m_s2).xyz;
                let nu_c = stack(&vc_body, &Vector3::zeros());
                let nu_r = nu - nu_c;
                let c_rb_nu = match self.coriolis {
                    CoriolisModel::SkewSymmetric => coriolis_times(&self.m_rb, nu),
                    CoriolisModel::AsPublishedEq10 => c_rb_as_published_eq10(&self.params, nu) * nu,
                };
                rhs -= c_rb_nu + coriolis_times(&self.m_a, &nu_r) + self.damping.times(&nu_r);
                rhs += matvec6(&self.m_a, &stack(&vc_dot, &Vector3::zeros()));
            }
        }
        if !self.g_vanishes {
            let down = Vec3::<Body>::from_vector(ned_from_body.matrix.row(2).transpose());
            rhs -= self.hydrostatic.g(&down);
        }
        matvec6(&self.m_inv, &rhs)
    }
}
