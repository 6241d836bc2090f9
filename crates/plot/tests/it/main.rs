//! The plotting crate's one integration-test binary: the actuator tracks'
//! convention, the animation's frames and errors, and the figures drawn
//! from a synthetic run.

mod animation;
mod common;
mod tracks;
