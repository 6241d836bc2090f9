//! Shared helpers for the integration tests.
#![allow(dead_code)]

use hmauv_alloc::{ThrusterLayout, ThrusterSpec};
use hmauv_model::BodyWrench;
use nalgebra::Vector6;

/// The default layout with every thruster changed by `f`.
pub fn modified(f: impl Fn(usize, &mut ThrusterSpec)) -> ThrusterLayout {
    let mut t = *ThrusterLayout::hm_auv().thrusters();
    for (i, s) in t.iter_mut().enumerate() {
        f(i, s);
    }
    ThrusterLayout::new(t, "<test>").unwrap()
}

/// τ from six numbers.
pub fn wrench(v: [f64; 6]) -> BodyWrench {
    BodyWrench(Vector6::from_column_slice(&v))
}
