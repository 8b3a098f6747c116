//! What emitted code is for: the language ([`Lang`]), the floating-point type ([`Float`]) and,
//! for Rust, whether it may use `std` ([`Target`]). The printers (`rust.rs`, `c.rs`) read these;
//! the spec files, the CLI and the derive attribute parse them with the same names.

/// The languages kinsym emits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Lang {
    /// A Rust module (kernels, and in the `std` form the `Solver` and `ik`).
    #[default]
    Rust,
    /// One self-contained C99 header of the kernels (also valid C++).
    C,
}

impl Lang {
    /// The languages by name, as specs and the CLI spell them.
    pub const ALL: [Lang; 2] = [Lang::Rust, Lang::C];

    /// `"rust"` or `"c"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Lang::Rust => "rust",
            Lang::C => "c",
        }
    }

    /// The language named `name` (`rust`, `c`), if any.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Lang> {
        Lang::ALL.into_iter().find(|l| l.name() == name)
    }
}

/// The floating-point type of the emitted arithmetic.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Float {
    /// IEEE double precision (`f64`, C `double`).
    #[default]
    F64,
    /// IEEE single precision (`f32`, C `float`), for FPUs without double precision. The same
    /// program with every constant rounded to single precision; its error grows like
    /// 2⁻²⁴·cond(J_e) (README, "On a microcontroller").
    F32,
}

impl Float {
    /// The types by name.
    pub const ALL: [Float; 2] = [Float::F64, Float::F32];

    /// `"f64"` or `"f32"`: the Rust type.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Float::F64 => "f64",
            Float::F32 => "f32",
        }
    }

    /// The type named `name` (`f64`, `f32`), if any.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Float> {
        Float::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The C type: `double` or `float`.
    #[must_use]
    pub fn c_type(self) -> &'static str {
        match self {
            Float::F64 => "double",
            Float::F32 => "float",
        }
    }

    /// `value` rounded to this type (exact for `f64`), as the emitted constant holds it.
    #[must_use]
    pub fn round(self, value: f64) -> f64 {
        match self {
            Float::F64 => value,
            // Round to nearest, as the compiler reads the literal.
            Float::F32 => f64::from(value as f32),
        }
    }

    /// The default singularity thresholds (μ_K, μ_E) of the emitted `Solver`. For `f64`,
    /// `kinsym::solve::singularity`'s defaults (1e-8). For `f32`, 1e-4: q̇'s relative error is
    /// about ε·cond(J_e) with ε = 2⁻²⁴ ≈ 6e-8, and cond(J_e) ≤ √n/μ_E, so at the threshold the
    /// error stays near 1e-3 for the arms kinsym emits (n ≤ 12), where 1e-8 would accept
    /// configurations whose q̇ has no correct digit.
    #[must_use]
    pub fn default_thresholds(self) -> (f64, f64) {
        match self {
            Float::F64 => (1e-8, 1e-8),
            Float::F32 => (1e-4, 1e-4),
        }
    }
}

/// The form of emitted Rust: its float type, and whether it may use `std`.
///
/// `no_std` kernels use `core` and the [`libm`](https://docs.rs/libm) crate for `sin`, `cos`,
/// `sqrt` (the user's crate depends on `libm`); they name nothing of kinsym, so a firmware
/// crate needs only `libm`. They return plain arrays (the guard as `[m·det JJᵀ, tr JJᵀ·tr adj
/// JJᵀ, ‖Ĵ_e⁻¹‖_F²]`); the safe `Solver`, its `VelocitySolver` impl and `ik` exist only in the
/// `std` form.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Target {
    /// The floating-point type.
    pub float: Float,
    /// Whether the code may use only `core` and `libm`.
    pub no_std: bool,
}

impl Target {
    /// Whether the sines and cosines of the joint variables come from kinsym's own
    /// [`crate::angle::sin_cos_n`] (one branch-free call for all of them, within an ulp): the
    /// `std` `f64` form, which names kinsym anyway. `no_std` kernels name nothing of kinsym and
    /// call `libm`; `f32` ones call the single-precision functions.
    #[must_use]
    pub fn kinsym_sin_cos(self) -> bool {
        self.float == Float::F64 && !self.no_std
    }
}
