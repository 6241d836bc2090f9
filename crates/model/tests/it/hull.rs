//! The streamlined hull's terms (`[hull]`): zero at rest, the cross-flow
//! drag odd in the cross flow, the body lift odd in the angle of attack,
//! the Munk-moment removal exactly the entries it names, and the refusals.

use hmauv_model::{
    AddedMassCoriolis, BodyLift, CrossFlow, HullSpec, body_lift_drag, coriolis_matrix,
    cross_flow_drag,
};
use nalgebra::{Matrix6, Vector6};
use proptest::prelude::*;

/// The REMUS 100's hull (vehicles/remus100.toml).
fn remus_hull() -> HullSpec {
    HullSpec {
        water_density_kg_m3: 1026.0,
        linear_damping_decay_s_m: [3.0, 3.0, 0.0, 0.0, 0.0, 0.0],
        added_mass_coriolis: AddedMassCoriolis::WithoutMunkMoments,
        body_lift: Some(BodyLift {
            reference_area_m2: 0.2128,
            zero_lift_drag_coefficient: 0.05595961914206819,
            lift_slope_per_rad: 0.2659967942359403,
            oswald_efficiency: 0.7,
            aspect_ratio: 0.16964285714285715,
        }),
        cross_flow: Some(CrossFlow {
            length_m: 1.6,
            draft_m: 0.19,
            drag_coefficient_2d: 1.1977288343558283,
            strips: 20,
        }),
    }
}

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(256))]

    /// The cross-flow drag is odd in (v, r) (each strip's |v| v is) and
    /// only in sway and yaw; the body lift and drag are odd and even in w
    /// (lift across the flow, drag along it). Would catch a v² for |v| v,
    /// a sign of the lift's rotation into body axes, or a term leaking into
    /// another DOF. Tolerance: the sums' rounding, 1e-12 of the size.
    #[test]
    fn prop_hull_forces_odd_and_even(nu in prop::array::uniform6(-3.0..3.0f64)) {
        let h = remus_hull();
        let nu = Vector6::from(nu);
        let c = cross_flow_drag(h.cross_flow.as_ref().unwrap(), 1026.0, &nu);
        let mut flip = nu;
        flip[1] = -flip[1];
        flip[5] = -flip[5];
        let cf = cross_flow_drag(h.cross_flow.as_ref().unwrap(), 1026.0, &flip);
        let size = c.norm().max(f64::MIN_POSITIVE);
        prop_assert!((c + cf).norm() <= 1e-12 * size, "{c:?} {cf:?}");
        prop_assert!(c[0] == 0.0 && c[2] == 0.0 && c[3] == 0.0 && c[4] == 0.0);
        if nu[0] > 0.0 {
            let b = body_lift_drag(h.body_lift.as_ref().unwrap(), 1026.0, &nu);
            let mut w = nu;
            w[2] = -w[2];
            let bw = body_lift_drag(h.body_lift.as_ref().unwrap(), 1026.0, &w);
            let size = b.norm().max(f64::MIN_POSITIVE);
            prop_assert!((b[0] - bw[0]).abs() <= 1e-12 * size, "{b:?} {bw:?}");
            prop_assert!((b[2] + bw[2]).abs() <= 1e-12 * size, "{b:?} {bw:?}");
        }
    }
}

/// At rest every hull force is zero and the damping decays by nothing.
#[test]
fn val_hull_at_rest_is_silent() {
    let h = remus_hull();
    assert!(h.forces(&Vector6::zeros()).iter().all(|x| *x == 0.0));
    assert_eq!(h.linear_decay(&Vector6::zeros()), Vector6::repeat(1.0));
}

/// Straight ahead at U, the body makes only drag: X = −½ρU²S C_D0 (by
/// hand; 1e-12 relative), and the decay is e^(−3U) in surge and sway.
#[test]
fn val_hull_straight_ahead_by_hand() {
    let h = remus_hull();
    let nu = Vector6::new(2.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let f = h.forces(&nu);
    let x = -0.5 * 1026.0 * 4.0 * 0.2128 * 0.05595961914206819;
    approx::assert_relative_eq!(f[0], x, max_relative = 1e-12);
    assert!(f.iter().skip(1).all(|v| *v == 0.0), "{f:?}");
    let d = h.linear_decay(&nu);
    approx::assert_relative_eq!(d[0], (-6.0f64).exp(), max_relative = 1e-15);
    assert_eq!(d[2].to_bits(), 1f64.to_bits());
}

/// Without the Munk moments, exactly the eight entries named are zero and
/// every other entry of C_A keeps its bits.
#[test]
fn val_munk_removal_zeroes_the_named_entries() {
    let m_a = Matrix6::from_diagonal(&Vector6::new(0.8, 29.4, 29.4, 0.03, 3.4, 3.4));
    let c = coriolis_matrix(&m_a, &Vector6::new(2.0, 0.3, -0.2, 0.1, 0.05, -0.07));
    let kept = remus_hull().added_mass_coriolis(c);
    let zeroed = [
        (4, 0),
        (0, 4),
        (4, 2),
        (2, 4),
        (5, 0),
        (0, 5),
        (5, 1),
        (1, 5),
    ];
    for i in 0..6 {
        for j in 0..6 {
            if zeroed.contains(&(i, j)) {
                assert_eq!(kept[(i, j)].to_bits(), 0f64.to_bits(), "({i}, {j})");
            } else {
                assert_eq!(kept[(i, j)].to_bits(), c[(i, j)].to_bits(), "({i}, {j})");
            }
        }
    }
    let mut full = remus_hull();
    full.added_mass_coriolis = AddedMassCoriolis::Full;
    assert_eq!(full.added_mass_coriolis(c), c);
}

/// Bad hull values are refused naming the file and the key.
#[test]
fn val_bad_hull_names_the_key() {
    let mut h = remus_hull();
    h.cross_flow.as_mut().unwrap().strips = 0;
    let e = h.validate("v.toml").unwrap_err().to_string();
    assert!(
        e.contains("v.toml") && e.contains("hull.cross_flow.strips"),
        "{e}"
    );
    let mut h = remus_hull();
    h.body_lift.as_mut().unwrap().oswald_efficiency = 1.5;
    let e = h.validate("v.toml").unwrap_err().to_string();
    assert!(e.contains("hull.body_lift.oswald_efficiency"), "{e}");
    let mut h = remus_hull();
    h.linear_damping_decay_s_m[1] = -1.0;
    let e = h.validate("v.toml").unwrap_err().to_string();
    assert!(e.contains("hull.linear_damping_decay_s_m[1]"), "{e}");
}
