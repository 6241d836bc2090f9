//! Vehicle files from a hull's geometry (the prolate-spheroid design and
//! the file it writes), and what a vehicle's thrusters keep when one fails.

pub(crate) mod faults;
pub(crate) mod file;
pub(crate) mod spheroid;
