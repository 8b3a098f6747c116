//! The report's sections, one file each, in the order `paper` writes them; each `build`
//! computes its section (with its findings) from the shared graph.

pub(super) mod certify;
pub(super) mod closed_path;
pub(super) mod functional;
pub(super) mod manipulability;
pub(super) mod poles;
pub(super) mod robot;
pub(super) mod speed;
pub(super) mod table_4_1;
