//! Small types by hand: the DOF indices, names and kinds, the
//! quaternion's normalising, the frame-typed vector's algebra, the Euler
//! trigonometry's accessors and edge cases, angle wrapping, the input
//! fields' range checks and the spheroid's mass and inertia, each case
//! written out so that a changed constant or comparison fails it.

use core::f64::consts::PI;
use hmauv_model::{AttitudeQuat, Dof, PerDof};
use hmauv_model::{Body, BodyWrench, Ned, OdeSystem, QuatDynamics, QuatStateVector, Rotation};
use hmauv_model::{EulerTrig, EulerZyx, NedPose, Vec3, wrap_angle};
use hmauv_model::{Field, SpheroidSpec, from_spheroid};
use nalgebra::{Matrix3, Quaternion, Vector3, Vector6};

/// η order x, y, z, φ, θ, ψ: indices 0..6, the names of the files and
/// tables, the last three rotational; index 6 is no DOF. Catches an
/// index, a name or the kind replaced by a constant, and an off-by-one
/// bound.
#[test]
fn val_dof_indices_names_and_kinds() {
    let names = ["x", "y", "z", "phi", "theta", "psi"];
    for (i, d) in Dof::ALL.into_iter().enumerate() {
        assert_eq!(d.index(), i);
        assert_eq!(Dof::from_index(i), Some(d));
        assert_eq!(d.name(), names[i]);
        assert_eq!(d.to_string(), names[i]);
        assert_eq!(d.is_rotational(), i >= 3);
    }
    assert_eq!(Dof::from_index(6), None);
    let p = PerDof([10, 11, 12, 13, 14, 15]);
    let pairs: Vec<(Dof, i32)> = p.pairs().map(|(d, &v)| (d, v)).collect();
    assert_eq!(pairs.len(), 6);
    assert_eq!(pairs[4], (Dof::Pitch, 14));
}

/// A quaternion of norm 2 is halved, by `new_normalize` and by
/// `renormalize`; a zero or non-finite one is refused (new) or left as it
/// is (renormalize). Catches the norm test turned round, joined by "or",
/// or the division made a product.
#[test]
fn val_quaternion_normalising_by_hand() {
    let q2 = Quaternion::new(1.0, 1.0, -1.0, 1.0); // norm 2
    let unit = AttitudeQuat::new_normalize(q2).expect("a non-zero quaternion");
    assert_eq!(unit.quaternion().coords.as_slice(), &[0.5, -0.5, 0.5, 0.5]);
    assert!(AttitudeQuat::new_normalize(Quaternion::new(0.0, 0.0, 0.0, 0.0)).is_none());
    assert!(AttitudeQuat::new_normalize(Quaternion::new(f64::INFINITY, 0.0, 0.0, 0.0)).is_none());
    let mut a = AttitudeQuat::from_quaternion_unchecked(q2);
    a.renormalize();
    assert_eq!(a.quaternion().coords.as_slice(), &[0.5, -0.5, 0.5, 0.5]);
    let zero = Quaternion::new(0.0, 0.0, 0.0, 0.0);
    let mut z = AttitudeQuat::from_quaternion_unchecked(zero);
    z.renormalize();
    assert_eq!(*z.quaternion(), zero, "a zero quaternion is left as it is");
    let inf = Quaternion::new(f64::INFINITY, 1.0, 0.0, 0.0);
    let mut i = AttitudeQuat::from_quaternion_unchecked(inf);
    i.renormalize();
    assert!(i.quaternion().coords[3].is_infinite(), "left as it is");
}

/// `&PerDof` iterates the six values in η order and `NedPose` indexes by
/// DOF. Catches the iterator made empty and the index replaced by a
/// constant.
#[test]
fn val_per_dof_iterates_and_pose_indexes_by_hand() {
    let p = PerDof([10, 11, 12, 13, 14, 15]);
    let values: Vec<i32> = (&p).into_iter().copied().collect();
    assert_eq!(values, [10, 11, 12, 13, 14, 15]);
    let pose = NedPose::new(Vec3::new(1.5, -2.5, 3.5), EulerZyx::new(0.25, -0.5, 2.0));
    let by_dof: Vec<f64> = Dof::ALL.into_iter().map(|d| pose[d]).collect();
    assert_eq!(by_dof, [1.5, -2.5, 3.5, 0.25, -0.5, 2.0]);
}

/// The frame-typed vector's algebra on small integers (exact in floating
/// point): a·b, |a|, a + b, a − b, −a, a·s. Catches a result replaced by a
/// constant and an operator swapped.
#[test]
fn val_vec3_algebra_by_hand() {
    let a = Vec3::<Body>::new(1.0, 2.0, 2.0);
    let b = Vec3::<Body>::new(3.0, -1.0, 4.0);
    assert_eq!(a.dot(&b).to_bits(), 9.0_f64.to_bits());
    assert_eq!(a.norm().to_bits(), 3.0_f64.to_bits());
    assert_eq!((a + b).xyz, Vector3::new(4.0, 1.0, 6.0));
    assert_eq!((a - b).xyz, Vector3::new(-2.0, 3.0, -2.0));
    assert_eq!((-a).xyz, Vector3::new(-1.0, -2.0, -2.0));
    assert_eq!((a * 3.0).xyz, Vector3::new(3.0, 6.0, 6.0));
}

/// `EulerTrig`'s accessors return (sin, cos) of their own angle, bit for
/// bit `f64::sin_cos`. The fast-path tests read both sides through the
/// accessors, so only this test catches an accessor replaced by a
/// constant pair or returning another angle's values.
#[test]
fn val_euler_trig_accessors_are_sin_cos() {
    let att = EulerZyx::new(0.3, -0.4, 1.2);
    let t = EulerTrig::new(&att);
    assert_eq!(t.roll(), att.roll_rad.sin_cos());
    assert_eq!(t.pitch(), att.pitch_rad.sin_cos());
    assert_eq!(t.yaw(), att.yaw_rad.sin_cos());
}

/// At θ = +90° exactly (R = R_z(ψ) R_y(90°) written with exact zeros) the
/// trigonometry read off R takes φ = 0 and ψ from the upper rows:
/// sψ = −R₁₂, cψ = R₂₂. Catches the cθ > 0 test made ≥ (0/0 = NaN) and
/// the sign of sψ dropped.
#[test]
fn val_trig_from_rotation_at_ninety_degrees_pitch() {
    let (s, c) = 0.5_f64.sin_cos();
    let r = Rotation::<Ned, Body>::from_matrix_unchecked(Matrix3::new(
        0.0, -s, c, //
        0.0, c, s, //
        -1.0, 0.0, 0.0,
    ));
    let t = EulerTrig::from_rotation(&r);
    assert_eq!(t.roll(), (0.0, 1.0));
    assert_eq!(t.pitch(), (1.0, 0.0));
    assert_eq!(t.yaw(), (s, c));
}

/// wrap_angle maps onto (−π, π]: −π itself goes to +π, and 3π, whose
/// a − 2π·round(a/2π) is exactly −π, is moved up to +π. Catches the
/// interval's open end made closed and the final shift turned round.
#[test]
fn val_wrap_angle_edges() {
    for (a, wrapped) in [(-PI, PI), (PI, PI), (3.0 * PI, PI), (-0.5, -0.5)] {
        assert_eq!(
            wrap_angle(a).to_bits(),
            wrapped.to_bits(),
            "wrap_angle({a})"
        );
    }
}

/// The quaternion step's projection renormalises q in the state (entries
/// 3..7) and nothing else, and leaves a zero or non-finite q as it is.
/// Catches the projection or the renormalising made a no-op, its norm
/// test turned round or joined by "or", and the division made a
/// remainder.
#[test]
fn val_quat_state_projection_by_hand() {
    let v = crate::common::hm_auv();
    let sys = QuatDynamics {
        vehicle: &v,
        tau: BodyWrench(Vector6::zeros()),
        current: None,
    };
    let mut x = QuatStateVector::zeros();
    x[0] = 7.0;
    x[3] = 1.0;
    x[4] = 1.0;
    x[5] = -1.0;
    x[6] = 1.0;
    x[7] = 2.0;
    sys.project(&mut x);
    assert_eq!(&x.as_slice()[3..7], &[0.5, 0.5, -0.5, 0.5]);
    assert_eq!((x[0], x[7]), (7.0, 2.0), "only q is touched");
    let mut zero = QuatStateVector::zeros();
    sys.project(&mut zero);
    assert_eq!(zero, QuatStateVector::zeros(), "a zero q is left as it is");
    let mut inf = QuatStateVector::zeros();
    inf[3] = f64::INFINITY;
    inf[4] = 1.0;
    sys.project(&mut inf);
    assert_eq!((inf[3], inf[4]), (f64::INFINITY, 1.0), "left as it is");
}

/// Each range check of an input field returns the value it passes and
/// refuses, naming the field, what it must refuse: ±∞ unless allowed, a
/// negative, a value outside its range, a reversed or non-finite range,
/// and a NaN element of an array. Catches a check replaced by `Ok` of a
/// constant, an "and" made "or", a comparison turned round and the name
/// dropped.
#[test]
fn val_field_checks_by_hand() {
    let f = Field::new("v.toml", "a.b");
    assert_eq!(f.name(), "a.b");
    assert_eq!(f.finite(2.5).unwrap().to_bits(), 2.5_f64.to_bits());
    assert!(f.finite(f64::NAN).is_err() && f.finite(f64::INFINITY).is_err());
    assert!(
        f.positive(f64::INFINITY).is_err(),
        "+∞ only with or_infinite"
    );
    assert!(f.clone().or_infinite().positive(f64::INFINITY).is_ok());
    assert_eq!(f.non_negative(0.5).unwrap().to_bits(), 0.5_f64.to_bits());
    assert!(f.non_negative(-0.5).is_err() && f.non_negative(f64::NAN).is_err());
    assert_eq!(
        f.in_range(0.25, 0.0, 1.0).unwrap().to_bits(),
        0.25_f64.to_bits()
    );
    assert!(f.in_range(5.0, 0.0, 1.0).is_err() && f.in_range(f64::NAN, 0.0, 1.0).is_err());
    let r = f.finite_range([-1.0, 2.0]).unwrap();
    assert_eq!(
        (r[0].to_bits(), r[1].to_bits()),
        ((-1.0_f64).to_bits(), 2.0_f64.to_bits())
    );
    assert!(f.finite_range([1.0, 1.0]).is_ok(), "lo = hi is a range");
    for bad in [[2.0, -1.0], [f64::NAN, 1.0], [0.0, f64::INFINITY]] {
        assert!(f.finite_range(bad).is_err(), "{bad:?}");
    }
    assert!(f.all_finite(&[1.0, 2.0]).is_ok());
    let e = f.all_finite(&[1.0, f64::NAN]).unwrap_err().to_string();
    assert!(e.contains("a.b[1]") && e.starts_with("v.toml"), "{e}");
}

/// A spheroid of L = 2 m, D = 0.5 m in water of 1000 kg/m³ (so a = 1 m,
/// b = 0.25 m; the default vehicle's L = 1 m cannot tell 0.5·L from 0.5/L):
/// m = ρ (4/3)π a b² = 261.8 kg, I_x = (2/5) m b², I_y = (1/5) m (a² + b²);
/// a density that is negative, zero or NaN is refused. Catches a semi-axis
/// formed by division and the density test joined by "and".
#[test]
fn val_spheroid_by_hand() {
    let spec = SpheroidSpec {
        length_m: 2.0,
        diameter_m: 0.5,
        rho_kg_m3: 1000.0,
        ..SpheroidSpec::hm_auv()
    };
    let p = from_spheroid(&spec).expect("a valid spheroid");
    let m = 1000.0 * 4.0 / 3.0 * PI * 1.0 * 0.0625;
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    assert!(
        rel(p.rigid_body.mass_kg, m) < 1e-14,
        "mass {}",
        p.rigid_body.mass_kg
    );
    let i = &p.rigid_body.inertia_kg_m2;
    assert!(rel(i.ixx, 0.4 * m * 0.0625) < 1e-14, "I_x {}", i.ixx);
    assert!(rel(i.iyy, 0.2 * m * 1.0625) < 1e-14, "I_y {}", i.iyy);
    for rho in [-1000.0, 0.0, f64::NAN] {
        let bad = SpheroidSpec {
            rho_kg_m3: rho,
            ..spec
        };
        assert!(from_spheroid(&bad).is_none(), "ρ = {rho}");
    }
}
