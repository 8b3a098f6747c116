//! Inverse-kinematics solvers emitted by kinsym at build time, one module per spec in
//! `generated/robots/`. Each module has `qdot` (the branch-free extended-Jacobian kernel,
//! returning q̇ and det J_e), `qdot_with_bound`, `jacobian`, `objective`, `constraint`,
//! `extended_jacobian`, a safe `Solver` wrapper, and position-level IK: `forward` (f(q)),
//! `LIMITS`, and `ik` (`kinsym::ik::solve` on the module's kernels), and `C_HEADER`, the same
//! kernels as C99. The `_f32` modules are the same solvers in single precision (no `ik`). The formatted sources are snapshotted in
//! `tests/snapshots/` of the workspace so that a change in the math shows up in review.
// The emitted code and this wrapper handle user input without unwrap()/expect(), as in kinsym.
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

/// Includes a generated module from `$OUT_DIR`. Nothing is allowed: the emitted code passes
/// clippy's default lints with warnings denied (`tests/user_crate.rs` checks it outside the
/// workspace too). Under `clippy::pedantic`, which this workspace does not enable, the modules
/// would trip `similar_names` (`s12`, `c12`), `too_many_lines` (straight-line kernels),
/// `doc_markdown`, `missing_errors_doc` and `unnecessary_literal_bound`.
macro_rules! solver {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        pub mod $name {
            include!(concat!(env!("OUT_DIR"), "/", stringify!($name), ".rs"));

            /// The C99 header the build script wrote beside this module (the spec's
            /// `lang = ["rust", "c"]`), functions prefixed with the module's name: what a
            /// `cc` or CMake step of a user's build would include from `OUT_DIR`.
            pub const C_HEADER: &str =
                include_str!(concat!(env!("OUT_DIR"), "/", stringify!($name), ".h"));
        }
    };
}

solver! {
    /// The paper's Example 4.3: planar 3R, unit links, g = sin²q2 + sin²q3.
    planar3r_sin_sq
}
solver! {
    /// Planar 3R maximising det JJᵀ (Example 4.1).
    planar3r_manipulability
}
solver! {
    /// A redundant spherical wrist (orientation task) maximising det JJᵀ.
    wrist4_manipulability
}
solver! {
    /// KUKA LBR iiwa 14 R820, pose task, joint centering.
    iiwa7_joint_centering
}
solver! {
    /// Planar 4R (r = 2) with g = sin²q2 + sin²q3 + sin²q4.
    planar4r_sin_sq
}
solver! {
    /// Planar 5R (r = 3) with g = Σ sin²qᵢ, i = 2…5: the scaling series of the benches.
    planar5r_sin_sq
}
solver! {
    /// Planar 6R (r = 4) with g = Σ sin²qᵢ, i = 2…6: the scaling series of the benches.
    planar6r_sin_sq
}
solver! {
    /// Planar 7R (r = 5) with g = Σ sin²qᵢ, i = 2…7: the scaling series of the benches.
    planar7r_sin_sq
}
solver! {
    /// Planar 8R (r = 6) with g = Σ sin²qᵢ, i = 2…8: the scaling series of the benches.
    planar8r_sin_sq
}
solver! {
    /// KUKA LBR iiwa 14 R820 from its URDF (`tests/data/iiwa14_r820.urdf`), pose task,
    /// joint centering: TRAC-IK's benchmark arm.
    iiwa14_joint_centering
}
solver! {
    /// KUKA LBR iiwa 14 R820 from its URDF, pose task, g = det JJᵀ.
    iiwa14_manipulability2
}
solver! {
    /// Franka Emika Panda from its URDF (`tests/data/panda.urdf`), pose task, joint
    /// centering: TRAC-IK's benchmark arm.
    panda_joint_centering
}
solver! {
    /// Franka Emika Panda from its URDF, pose task, g = det JJᵀ.
    panda_manipulability2
}
solver! {
    /// Example 4.3 in single precision: planar3r_sin_sq in f32.
    planar3r_sin_sq_f32
}
solver! {
    /// The iiwa7 preset with joint centering in single precision.
    iiwa7_joint_centering_f32
}
