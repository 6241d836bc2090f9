//! Small types by hand: the DOF indices, names and kinds, and the
//! quaternion's normalising, each case written out so that a changed
//! constant or comparison fails it.

use hmauv_model::{AttitudeQuat, Dof, PerDof};
use nalgebra::Quaternion;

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
