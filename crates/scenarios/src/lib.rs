//! # hmauv-scenarios
//!
//! Trajectories (paper Eq. 22), the closed-loop runner, metrics and the
//! `hmauv` command. Not yet implemented (issue 4).
