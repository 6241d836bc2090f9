//! Shared generators for the model's property tests.

use hmauv_model::{AddedMass, Damping, Hydrostatics, Inertia, RigidBody, VehicleInfo};
use hmauv_model::{SpheroidSpec, from_spheroid};
use hmauv_model::{Vehicle, VehicleParams};
use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};
use proptest::prelude::*;

/// The default HM-AUV (spheroid), built in code.
pub fn hm_auv() -> Vehicle {
    Vehicle::new(
        from_spheroid(&SpheroidSpec::hm_auv()).unwrap(),
        "<spheroid>",
    )
    .unwrap()
}

/// A random physically valid vehicle:
/// * mass 5–200 kg;
/// * principal moments λ₁, λ₂ drawn, λ₃ drawn inside the triangle
///   inequality, the tensor rotated by a random rotation (full off-diagonals);
/// * CG offset up to 5 cm per axis;
/// * added mass M_A = L Lᵀ with L random lower-triangular, scaled to the
///   rigid body (symmetric positive semi-definite, as for an ideal fluid);
/// * damping derivatives ≤ 0, scaled to the inertia of their DOF so that
///   no damping time constant is shorter than ~0.25 s at 2 m/s or 2 rad/s
///   (a real vehicle's are seconds; stiffer ones would only test the
///   integrator's stability, not the physics).
///
/// So M = M_RB + M_A is symmetric positive-definite by construction; the
/// tests check that the code agrees.
pub fn arb_params() -> impl Strategy<Value = VehicleParams> {
    (
        5.0..200.0_f64,
        (0.05..5.0_f64, 0.05..5.0_f64, 0.05..0.95_f64),
        (-3.2..3.2_f64, -1.5..1.5_f64, -3.2..3.2_f64),
        prop::array::uniform3(-0.05..0.05_f64),
        prop::array::uniform21(-1.0..1.0_f64),
        prop::array::uniform6(-1.0..0.0_f64),
        prop::array::uniform6(-1.0..0.0_f64),
    )
        .prop_map(|(m, (l1, l2, f), (a, b, c), cg, lvals, lin, quad)| {
            let lo = (l1 - l2).abs();
            let hi = l1 + l2;
            let l3 = lo + f * (hi - lo);
            let rot = Rotation3::from_euler_angles(a, b, c);
            let i_c = rot.matrix()
                * Matrix3::from_diagonal(&Vector3::new(l1, l2, l3))
                * rot.matrix().transpose();
            // Shift to CO by the parallel-axis theorem so the tensor about CO
            // stays a physical one: I_o = I_c − m S(r_g)².
            let rg = Vector3::new(cg[0], cg[1], cg[2]);
            let s = hmauv_model::skew(&rg);
            let i_o = i_c - s * s * m;
            let mut l = Matrix6::zeros();
            let mut k = 0;
            for i in 0..6 {
                for j in 0..=i {
                    l[(i, j)] = lvals[k];
                    k += 1;
                }
            }
            let scale = Matrix6::from_diagonal(&Vector6::new(
                m.sqrt(),
                m.sqrt(),
                m.sqrt(),
                l1.sqrt(),
                l2.sqrt(),
                l3.sqrt(),
            ));
            let sl = scale * l;
            let ma = sl * sl.transpose();
            let mrb_diag = [m, m, m, i_o[(0, 0)], i_o[(1, 1)], i_o[(2, 2)]];
            let mut der = [[0.0; 6]; 6];
            for i in 0..6 {
                for j in 0..6 {
                    // Symmetrise exactly: (ma + maᵀ)/2 has bit-identical mirror entries.
                    der[i][j] = -0.5 * (ma[(i, j)] + ma[(j, i)]);
                }
            }
            VehicleParams {
                vehicle: VehicleInfo {
                    name: "random".into(),
                    description: String::new(),
                },
                rigid_body: RigidBody {
                    mass_kg: m,
                    cg_m: cg,
                    inertia_kg_m2: Inertia {
                        ixx: i_o[(0, 0)],
                        iyy: i_o[(1, 1)],
                        izz: i_o[(2, 2)],
                        ixy: -i_o[(0, 1)],
                        ixz: -i_o[(0, 2)],
                        iyz: -i_o[(1, 2)],
                    },
                },
                hydrostatics: Hydrostatics::default(),
                added_mass: AddedMass { derivatives: der },
                damping: Damping {
                    linear: std::array::from_fn(|i| lin[i] * (ma[(i, i)] + mrb_diag[i])),
                    quadratic: std::array::from_fn(|i| quad[i] * (ma[(i, i)] + mrb_diag[i])),
                },
                hull: None,
                thrusters: None,
                control_surfaces: None,
            }
        })
}

/// A random ν with speeds up to 2 m/s and rates up to 2 rad/s.
pub fn arb_nu() -> impl Strategy<Value = Vector6<f64>> {
    prop::array::uniform6(-2.0..2.0_f64).prop_map(|a| Vector6::from_column_slice(&a))
}

/// Euler angles with |θ| ≤ 80° (away from the singularity).
pub fn arb_euler() -> impl Strategy<Value = hmauv_model::EulerZyx> {
    (-3.1..3.1_f64, -1.396..1.396_f64, -3.1..3.1_f64)
        .prop_map(|(a, b, c)| hmauv_model::EulerZyx::new(a, b, c))
}

/// The same parameters with all damping removed.
pub fn undamped(mut p: VehicleParams) -> VehicleParams {
    p.damping = Damping {
        linear: [0.0; 6],
        quadratic: [0.0; 6],
    };
    p
}
