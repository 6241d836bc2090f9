//! `FixedVec`, the fixed-capacity lists of per-thruster and per-component
//! values: capacities, constructors and the slice they give.

use hmauv_model::{MAX_COMPONENTS, MAX_THRUSTERS, PerComponent, PerThruster};

/// Two force components per thruster at most (a tilting thruster has two),
/// so the component list holds 32 and no more; a capacity of 2 + 16 or
/// 2 / 16 fails.
#[test]
fn val_capacities() {
    assert_eq!(MAX_COMPONENTS, 2 * MAX_THRUSTERS);
    assert!(PerComponent::filled(2 * MAX_THRUSTERS).is_some());
    assert!(PerComponent::filled(2 * MAX_THRUSTERS + 1).is_none());
    assert!(PerThruster::<f64>::filled(MAX_THRUSTERS).is_some());
    assert!(PerThruster::<f64>::filled(MAX_THRUSTERS + 1).is_none());
}

/// Each constructor gives the values asked for, the slice (and `Deref`)
/// shows exactly those, and writing through `DerefMut` or `as_mut_slice`
/// changes them. Constructors that return `None`, or slices that come back
/// empty or with one default value, fail it.
#[test]
fn val_constructors_and_slices() {
    let a = PerThruster::from_slice(&[1.0, -2.0, 3.5]).expect("three fit");
    assert_eq!(a.as_slice(), &[1.0, -2.0, 3.5]);
    assert_eq!(&a[..], &[1.0, -2.0, 3.5]);
    assert_eq!(a.len(), 3);
    let b = PerThruster::from_fn(3, |i| [1.0, -2.0, 3.5][i]).expect("three fit");
    assert_eq!(
        a, b,
        "unused slots hold the default, so equal lists compare equal"
    );
    let mut c = PerThruster::<f64>::filled(4).expect("four fit");
    assert_eq!(c.as_slice(), &[0.0; 4]);
    c[1] = 7.0;
    c.as_mut_slice()[3] = -1.0;
    assert_eq!(&c[..], &[0.0, 7.0, 0.0, -1.0]);
    assert!(PerThruster::<f64>::from_slice(&[0.0; MAX_THRUSTERS + 1]).is_none());
    assert!(PerThruster::from_fn(MAX_THRUSTERS + 1, |_| 0.0).is_none());
}

/// `assign` makes an equal copy, longer or shorter than the list it
/// replaces: a copy of a shorter list compares equal to that list built
/// afresh (its unused slots back at the default), and a longer one shows
/// every value. An `assign` that copied the values but left the old slots
/// (or the old length) fails the equality.
#[test]
fn val_assign_copies_and_resets_the_unused_slots() {
    let long = PerThruster::from_slice(&[1.0, 2.0, 3.0, 4.0]).expect("four fit");
    let short = PerThruster::from_slice(&[-5.0, 6.0]).expect("two fit");
    let mut v = long;
    v.assign(&short);
    assert_eq!(v, short);
    assert_eq!(v.as_slice(), &[-5.0, 6.0]);
    v.assign(&long);
    assert_eq!(v, long);
}
