//! Singularity maps (`kinsym map`): where the extended Jacobian has solutions, and where it
//! fails, drawn as SVG.
//!
//! Two panels, each computed on a grid in parallel (rayon):
//! - **Workspace** (planar 3-joint arms with the position task): for every pixel x, the fibre
//!   {q : f(q) = x} is a closed curve, parametrised here by the orientation φ of the last link
//!   and the elbow sign of the first two (the arm is written as `d + e^{iq1}(a + e^{iq2}(b +
//!   e^{iq3}c))` with link vectors recovered from f and checked at random configurations). G is
//!   sampled along the fibre and its sign changes, refined by bisection, are the
//!   configurations the extended-Jacobian law can follow through x (Prop. 4.1). A pixel is
//!   coloured by how many there are; where that number changes between neighbouring pixels
//!   away from the kinematic circles, two solutions merge — det J_e = 0, an algorithmic
//!   singularity (Prop. 4.2). The kinematic singularities det JJᵀ = 0 are the circles of radius
//!   ||a| ± |b| ± |c|| about the base (all links aligned).
//! - **Joint slice** (every robot with r = 1): two joints on a grid over (−π, π]², the others
//!   fixed; the zero curves of each branch of G (each irreducible factor from
//!   [`crate::poles`], so crossing branches are told apart), of the algorithmic factors of
//!   det J_e and of the kinematic factors of det JJᵀ, traced by marching squares.
//!
//! Computation is value in, value out; only the binary writes the file. Progress is reported
//! through a callback (one call per grid row), so the binary decides whether to show a bar.
//!
//! One concern per file: `numeric` (the derived quantities as tapes), `workspace` (the
//! planar arm as complex link vectors, its fibres and the workspace panel), `slice` (the
//! joint-slice panel), `contour` (marching squares and isolated zeros, pure functions of a
//! grid) and `render`, the only file that draws (plotters).

mod contour;
mod numeric;
mod render;
mod slice;
mod workspace;

pub use render::render_svg;

use crate::derivation::Derivation;
use crate::expr::Graph;
use crate::kinematics::Task;
use crate::poles::Analysis;

use contour::{isolated_zeros, marching_squares};
use numeric::Numeric;
use slice::slice_map;
use workspace::workspace_map;

use crate::half_angle::Form;

/// Why a map could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MapError {
    /// The map needs r = 1.
    #[error("the singularity map needs r = 1, but the robot has r = {0}")]
    Redundancy(usize),
    /// A symbol has no value.
    #[error("the robot has symbolic parameters without values: {0}")]
    Unbound(String),
    /// The resolution is out of range.
    #[error("--resolution must be between 10 and 2000, got {0}")]
    Resolution(usize),
    /// Drawing failed.
    #[error("drawing the map failed: {0}")]
    Plot(String),
}

/// Options of [`compute`].
#[derive(Clone, Debug)]
pub struct MapOptions {
    /// Grid points per axis.
    pub resolution: usize,
    /// Values of the robot's symbolic parameters.
    pub params: Vec<(String, f64)>,
    /// Samples of the fibre per elbow branch (workspace panel).
    pub fibre_samples: usize,
}

impl Default for MapOptions {
    fn default() -> MapOptions {
        MapOptions { resolution: 200, params: Vec::new(), fibre_samples: 256 }
    }
}

/// The workspace panel.
#[derive(Clone, Debug)]
pub struct WorkspaceMap {
    /// Grid points per axis.
    pub n: usize,
    /// The base point (centre of the grid).
    pub center: (f64, f64),
    /// Half the side of the square grid.
    pub half_width: f64,
    /// Per pixel (row-major, y up from the bottom row): whether the fibre is non-empty.
    pub reachable: Vec<bool>,
    /// Per pixel: the number of solutions of G = 0 on the fibre.
    pub counts: Vec<u8>,
    /// Per pixel: bit j set when branch j of G has a solution there.
    pub branches: Vec<u32>,
    /// Per pixel: a neighbour has a different number of solutions, away from the kinematic
    /// circles (det J_e = 0 in between).
    pub algorithmic: Vec<bool>,
    /// Radii of the kinematic circles (det JJᵀ = 0).
    pub kinematic_radii: Vec<f64>,
}

/// What a curve of the joint slice is the zero set of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CurveKind {
    /// A branch of G = 0.
    Branch,
    /// A factor of det J_e that is a pole of (5.4): algorithmic singularity.
    Algorithmic,
    /// A factor of det J_e that cancels from (5.4).
    Cancelled,
    /// A factor of det JJᵀ: kinematic singularity.
    Kinematic,
}

/// One zero curve of the joint slice, as line segments in joint coordinates.
#[derive(Clone, Debug)]
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// What it is.
    pub kind: CurveKind,
    /// Segments `((qa, qb), (qa, qb))`.
    pub segments: Vec<((f64, f64), (f64, f64))>,
    /// Isolated zeros (for a factor that does not change sign, such as |n_J|²).
    pub points: Vec<(f64, f64)>,
}

/// The joint-slice panel.
#[derive(Clone, Debug)]
pub struct SliceMap {
    /// Grid points per axis.
    pub n: usize,
    /// The names of the two joints on the axes.
    pub joints: (String, String),
    /// The other joints and their fixed values.
    pub fixed: Vec<(String, f64)>,
    /// The zero curves.
    pub curves: Vec<Curve>,
}

/// A computed map.
#[derive(Clone, Debug)]
pub struct Map {
    /// Title line.
    pub title: String,
    /// Branch names (bit order of [`WorkspaceMap::branches`]).
    pub branch_names: Vec<String>,
    /// The workspace panel (planar 3-joint arms).
    pub workspace: Option<WorkspaceMap>,
    /// The joint-slice panel.
    pub slice: Option<SliceMap>,
}

/// The number of progress units [`compute`] reports (grid rows of both panels).
pub fn progress_units(d: &Derivation, options: &MapOptions) -> usize {
    let workspace = usize::from(is_planar3(d));
    options.resolution * (1 + workspace)
}

fn is_planar3(d: &Derivation) -> bool {
    d.model.task == Task::PlanarPosition && d.model.dof() == 3 && d.model.f.is_some()
}

/// Computes the map. `analysis` (unrestricted, from [`crate::poles::analyse`]) supplies the
/// branches of G and the factors of the determinants; without it the slice contours G and
/// det J_e directly. `progress` is called once per finished grid row.
pub fn compute(
    graph: &Graph,
    d: &Derivation,
    analysis: Option<&Analysis>,
    title: &str,
    options: &MapOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<Map, MapError> {
    let r = d.redundancy();
    if r != 1 {
        return Err(MapError::Redundancy(r));
    }
    if !(10..=2000).contains(&options.resolution) {
        return Err(MapError::Resolution(options.resolution));
    }
    let branch_forms: Vec<(String, Form)> =
        analysis.map(Analysis::branch_forms).unwrap_or_default();
    let branch_names: Vec<String> = branch_forms.iter().map(|(n, _)| n.clone()).collect();
    let workspace = if is_planar3(d) {
        workspace_map(graph, d, &branch_forms, options, progress)?
    } else {
        None
    };
    let slice = Some(slice_map(graph, d, analysis, options, progress)?);
    Ok(Map { title: title.to_owned(), branch_names, workspace, slice })
}

#[cfg(test)]
mod tests;
