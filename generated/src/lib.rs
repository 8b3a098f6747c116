//! Inverse-kinematics solvers emitted by kinsym's build script.
//!
//! The build script and the solvers arrive with the code-generation issue.
