//! Restoring forces g(η): weight and buoyancy (Fossen 2021 Eq. 4.6).

use nalgebra::Vector6;

use crate::frames::{Body, Vec3, stack};

/// Weight, buoyancy and their points of action.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hydrostatic {
    /// W = m g, N.
    pub weight_n: f64,
    /// B, N.
    pub buoyancy_n: f64,
    /// r_g, m, body frame.
    pub cg_m: Vec3<Body>,
    /// r_b, m, body frame.
    pub cb_m: Vec3<Body>,
}

impl Hydrostatic {
    /// True when g(η) ≡ 0 (W = B and r_g = r_b): the paper's case, which lets
    /// the dynamics skip the term.
    pub fn vanishes(&self) -> bool {
        // Exact comparison on purpose: the paper's case is W and B given by
        // the same formula, bit for bit; any genuine difference keeps g(η).
        #[allow(clippy::float_cmp)]
        let same = self.weight_n == self.buoyancy_n && self.cg_m.xyz == self.cb_m.xyz;
        same
    }

    /// g(η) from k = Rᵀe_z, the NED "down" unit vector in body coordinates
    /// (k = [−sθ, cθ sφ, cθ cφ]ᵀ for Euler angles):
    ///
    /// ```text
    /// g = −[ (W − B) k ; (W r_g − B r_b) × k ]
    /// ```
    ///
    /// which expands to Fossen 2021 Eq. 4.6. Valid for any attitude
    /// representation.
    #[inline]
    pub fn g(&self, down_body: &Vec3<Body>) -> Vector6<f64> {
        let k = &down_body.xyz;
        let f = k * (self.weight_n - self.buoyancy_n);
        let lever = self.cg_m.xyz * self.weight_n - self.cb_m.xyz * self.buoyancy_n;
        -stack(&f, &lever.cross(k))
    }

    /// Potential energy U(η) with νᵀg(η) = dU/dt, taking z (down) and the
    /// body-frame CG/CB offsets: U = (B − W) z + k·(B r_b − W r_g).
    pub fn potential_energy_j(&self, z_ned_m: f64, down_body: &Vec3<Body>) -> f64 {
        (self.buoyancy_n - self.weight_n) * z_ned_m
            + down_body
                .xyz
                .dot(&(self.cb_m.xyz * self.buoyancy_n - self.cg_m.xyz * self.weight_n))
    }
}
