//! Vehicle files from a hull's geometry: the prolate-spheroid design and
//! the file it writes.

pub(crate) mod file;
pub(crate) mod spheroid;
