//! # hmauv-control
//!
//! Earth-frame PID (paper Eq. 15–16) and stronger controllers. Not yet
//! implemented (issue 4).
