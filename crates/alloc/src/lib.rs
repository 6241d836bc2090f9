//! # hmauv-alloc
//!
//! Thrust allocation for the HM-AUV's three tilting thrusters (paper
//! Eq. 17–20) and actuator dynamics. Not yet implemented (issue 3).
