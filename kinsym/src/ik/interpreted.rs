//! [`Kernels`] over a derivation's expressions compiled to tapes: the same IK algorithm as the
//! generated solvers, with no code generation (and the reference the generated `ik` is checked
//! against).

use super::task::{Orientation, PlanarPose, PlanarPosition, Pose, Position, TaskSpace};
use super::Kernels;
use crate::derivation::Derivation;
use crate::expr::{ExprId, Graph};
use crate::kinematics::Task;
use crate::solve::TapeFunction;
use crate::tape::EvalError;

/// A task space whose values the interpreter can build from the tip pose and f.
pub trait FromTape<const M: usize>: TaskSpace<M> {
    /// The kinsym task this space is for.
    const TASK: Task;

    /// The value from the tip position, its rotation (rows) and f (vector tasks only).
    fn value(position: [f64; 3], rotation: [[f64; 3]; 3], f: &[f64]) -> Self::Value;

    /// The value from its numbers in [`TaskSpace::for_each`]'s order, `None` for a slice of
    /// another length.
    fn from_flat(values: &[f64]) -> Option<Self::Value>;
}

/// The numbers of a value, in [`TaskSpace::for_each`]'s order.
pub(super) fn flat<T: TaskSpace<M>, const M: usize>(value: &T::Value) -> Vec<f64> {
    let mut out = Vec::new();
    T::for_each(value, &mut |v| out.push(v));
    out
}

/// An array from a slice of exactly its length.
fn array<const K: usize>(values: &[f64]) -> Option<[f64; K]> {
    values.try_into().ok()
}

/// Rows of 3 from 9 numbers.
fn rows3(values: &[f64]) -> Option<[[f64; 3]; 3]> {
    let v: [f64; 9] = array(values)?;
    Some([[v[0], v[1], v[2]], [v[3], v[4], v[5]], [v[6], v[7], v[8]]])
}

impl FromTape<6> for Pose {
    const TASK: Task = Task::Pose;

    fn value(p: [f64; 3], r: [[f64; 3]; 3], _: &[f64]) -> [[f64; 4]; 4] {
        [
            [r[0][0], r[0][1], r[0][2], p[0]],
            [r[1][0], r[1][1], r[1][2], p[1]],
            [r[2][0], r[2][1], r[2][2], p[2]],
            [0.0, 0.0, 0.0, 1.0],
        ]
    }

    fn from_flat(values: &[f64]) -> Option<[[f64; 4]; 4]> {
        let v: [f64; 16] = array(values)?;
        Some([
            [v[0], v[1], v[2], v[3]],
            [v[4], v[5], v[6], v[7]],
            [v[8], v[9], v[10], v[11]],
            [v[12], v[13], v[14], v[15]],
        ])
    }
}

impl FromTape<3> for Position {
    const TASK: Task = Task::Position;

    fn value(p: [f64; 3], _: [[f64; 3]; 3], _: &[f64]) -> [f64; 3] {
        p
    }

    fn from_flat(values: &[f64]) -> Option<[f64; 3]> {
        array(values)
    }
}

impl FromTape<2> for PlanarPosition {
    const TASK: Task = Task::PlanarPosition;

    fn value(_: [f64; 3], _: [[f64; 3]; 3], f: &[f64]) -> [f64; 2] {
        [f[0], f[1]]
    }

    fn from_flat(values: &[f64]) -> Option<[f64; 2]> {
        array(values)
    }
}

impl FromTape<3> for PlanarPose {
    const TASK: Task = Task::PlanarPose;

    fn value(_: [f64; 3], _: [[f64; 3]; 3], f: &[f64]) -> [f64; 3] {
        [f[0], f[1], f[2]]
    }

    fn from_flat(values: &[f64]) -> Option<[f64; 3]> {
        array(values)
    }
}

impl FromTape<3> for Orientation {
    const TASK: Task = Task::Orientation;

    fn value(_: [f64; 3], r: [[f64; 3]; 3], _: &[f64]) -> [[f64; 3]; 3] {
        r
    }

    fn from_flat(values: &[f64]) -> Option<[[f64; 3]; 3]> {
        rows3(values)
    }
}

/// Why a derivation cannot be interpreted with the requested sizes.
#[derive(Debug, thiserror::Error)]
pub enum InterpretedError {
    /// N, M or the task do not match the derivation.
    #[error("the derivation has {dof} joints and task {task} (m = {task_dim}); the IK solver was asked for {n} joints and task {asked} (m = {m})")]
    Shape {
        /// The derivation's joints.
        dof: usize,
        /// The derivation's task dimension.
        task_dim: usize,
        /// The derivation's task.
        task: &'static str,
        /// The requested joints.
        n: usize,
        /// The requested task dimension.
        m: usize,
        /// The requested task.
        asked: &'static str,
    },
    /// A symbol (a robot parameter) has no value.
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// More joints than [`super::DynamicIk`] is instantiated for.
    #[error(
        "kinsym ik handles 1 to {max} joints (and at least the task's {m}); this robot has {dof}"
    )]
    Joints {
        /// The robot's joints.
        dof: usize,
        /// The task dimension.
        m: usize,
        /// The most joints handled.
        max: usize,
    },
}

/// A derivation's f, J, G, J_e and g as tapes, for [`super::solve`].
#[derive(Debug, Clone)]
pub struct Interpreted<T, const N: usize, const M: usize> {
    /// Position (3), rotation by rows (9), then f for vector tasks.
    forward: TapeFunction,
    jacobian: TapeFunction,
    constraint: TapeFunction,
    /// J_e by rows.
    extended: TapeFunction,
    objective: TapeFunction,
    limits: [(f64, f64); N],
    task: std::marker::PhantomData<T>,
}

impl<T: FromTape<M>, const N: usize, const M: usize> Interpreted<T, N, M> {
    /// Compiles the quantities of `d`; `params` gives values to the robot's symbolic parameters.
    pub fn new(
        graph: &Graph,
        d: &Derivation,
        params: &[(&str, f64)],
    ) -> Result<Self, InterpretedError> {
        let model = &d.model;
        if model.dof() != N || model.task_dim() != M || model.task != T::TASK {
            return Err(InterpretedError::Shape {
                dof: model.dof(),
                task_dim: model.task_dim(),
                task: model.task.name(),
                n: N,
                m: M,
                asked: T::TASK.name(),
            });
        }
        let tape = |outputs: &[ExprId]| TapeFunction::new(graph, &model.joints, outputs, params);
        let mut forward: Vec<ExprId> = model.position.to_vec();
        forward.extend(model.rotation.iter().flatten());
        forward.extend(model.f.iter().flatten());
        let jacobian: Vec<ExprId> = model.jacobian.iter().flatten().copied().collect();
        let mut extended = jacobian.clone();
        extended.extend(d.extension.constraint_grad.iter().flatten());
        let mut limits = [(f64::NEG_INFINITY, f64::INFINITY); N];
        for (l, m) in limits.iter_mut().zip(&model.limits) {
            if let Some(bounds) = m {
                *l = *bounds;
            }
        }
        Ok(Interpreted {
            forward: tape(&forward)?,
            jacobian: tape(&jacobian)?,
            constraint: tape(&d.extension.constraint)?,
            extended: tape(&extended)?,
            objective: tape(&[d.g])?,
            limits,
            task: std::marker::PhantomData,
        })
    }
}

/// Evaluates `tape` at q into `out`; NaN everywhere when it cannot (the algorithm rejects
/// non-finite values, so a failure is a rejected step, never a wrong answer).
fn eval(tape: &TapeFunction, q: &[f64], out: &mut [f64]) {
    if tape.eval_into(q, out).is_err() {
        out.fill(f64::NAN);
    }
}

impl<T: FromTape<M>, const N: usize, const M: usize> Kernels<N, M> for Interpreted<T, N, M> {
    type Task = T;

    fn forward(&self, q: &[f64; N]) -> T::Value {
        // Position (3), rotation (9) and f (at most 3, planar pose).
        let mut buffer = [0.0; 15];
        let out = &mut buffer[..self.forward.outputs()];
        eval(&self.forward, q, out);
        let rotation =
            [[out[3], out[4], out[5]], [out[6], out[7], out[8]], [out[9], out[10], out[11]]];
        T::value([out[0], out[1], out[2]], rotation, &out[12..])
    }

    fn jacobian(&self, q: &[f64; N]) -> [[f64; N]; M] {
        let mut out = [[0.0; N]; M];
        eval(&self.jacobian, q, out.as_flattened_mut());
        out
    }

    fn constraint(&self, q: &[f64; N], out: &mut [f64]) {
        eval(&self.constraint, q, out);
    }

    fn extended_jacobian(&self, q: &[f64; N]) -> [[f64; N]; N] {
        let mut out = [[0.0; N]; N];
        eval(&self.extended, q, out.as_flattened_mut());
        out
    }

    fn objective(&self, q: &[f64; N]) -> f64 {
        let mut out = [0.0];
        eval(&self.objective, q, &mut out);
        out[0]
    }

    fn limits(&self) -> [(f64, f64); N] {
        self.limits
    }
}
