//! Expressions of a graph compiled once into numeric functions of the joint angles, so that a
//! numeric law can be set up from a robot description without touching the symbolic engine at
//! run time: [`TapeFunction`] (any expressions: g, ∇g, relations h) and [`TapeKinematics`]
//! (a task model's f or tip pose, as a [`TaskFunction`] with J by central differences).
//!
//! Evaluation reuses one scratch buffer behind a mutex, so a call allocates only its result;
//! a call that finds the buffer in use (another thread) works on a fresh one instead of
//! waiting, and the functions are `Send + Sync`.

use std::sync::Mutex;

use nalgebra::{DVector, Dyn, Matrix3, OMatrix, Vector3};

use super::task::{pose_jacobian, vector_jacobian};
use super::{ObjectiveFunction, SolveError, TaskFunction, TaskKind, TaskPoint};
use crate::expr::{ExprId, Graph, SymbolId};
use crate::kinematics::TaskModel;
use crate::tape::{Bindings, EvalError, Tape};

/// Expressions of a graph as a numeric function of the joints.
#[derive(Debug)]
pub struct TapeFunction {
    tape: Tape,
    joint_slots: Vec<usize>,
    outputs: usize,
    /// Per joint, whether every output is 2π-periodic in it ([`Tape::periodic_in`]).
    periodic: Vec<bool>,
    /// Symbol values with the parameters bound.
    base: Vec<f64>,
    /// A working copy of `base` and the tape's scratch.
    state: Mutex<(Vec<f64>, Vec<f64>)>,
}

impl Clone for TapeFunction {
    fn clone(&self) -> Self {
        TapeFunction {
            tape: self.tape.clone(),
            joint_slots: self.joint_slots.clone(),
            outputs: self.outputs,
            periodic: self.periodic.clone(),
            base: self.base.clone(),
            state: Mutex::new((self.base.clone(), Vec::new())),
        }
    }
}

impl TapeFunction {
    /// Compiles `outputs`, functions of the joint symbols `joints`; `params` gives values to the
    /// other symbols (robot parameters). Fails when a symbol is left without a value.
    pub fn new(
        graph: &Graph,
        joints: &[SymbolId],
        outputs: &[ExprId],
        params: &[(&str, f64)],
    ) -> Result<TapeFunction, EvalError> {
        let tape = Tape::new(graph, outputs);
        let mut bindings = Bindings::new(graph);
        for &(name, value) in params {
            if let Some(s) = graph.find_symbol(name) {
                bindings.set(s, value);
            }
        }
        for &s in joints {
            bindings.set(s, 0.0);
        }
        for &s in tape.symbols() {
            if bindings.get(s).is_nan() {
                return Err(EvalError::Unbound(graph.symbol_name(s).to_owned()));
            }
        }
        Ok(TapeFunction {
            joint_slots: joints.iter().map(|s| s.index()).collect(),
            outputs: outputs.len(),
            periodic: joints.iter().map(|&s| tape.periodic_in(s)).collect(),
            tape,
            base: bindings.values().to_vec(),
            state: Mutex::new((bindings.values().to_vec(), Vec::new())),
        })
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.joint_slots.len()
    }

    /// The number of outputs.
    pub fn outputs(&self) -> usize {
        self.outputs
    }

    /// Whether every output is 2π-periodic in joint `joint` (it enters only through sines and
    /// cosines of whole multiples of it, as a revolute joint does), so that its angle may be
    /// reduced: false for a prismatic joint, for joint centering's (q − mid)², and past the end.
    pub fn periodic(&self, joint: usize) -> bool {
        self.periodic.get(joint).copied().unwrap_or(false)
    }

    /// Evaluates at joint values `q`, writing one value per output to `out`.
    pub fn eval_into(&self, q: &[f64], out: &mut [f64]) -> Result<(), SolveError> {
        super::check_len("q", q.len(), self.dof())?;
        super::check_len("the output buffer", out.len(), self.outputs)?;
        let mut run = |state: &mut (Vec<f64>, Vec<f64>)| {
            for (&slot, &v) in self.joint_slots.iter().zip(q) {
                state.0[slot] = v;
            }
            self.tape.eval_into(&state.0, &mut state.1, out);
        };
        match self.state.try_lock() {
            Ok(mut state) => run(&mut state),
            // Busy (or poisoned by a panic elsewhere, which leaves the buffers valid anyway).
            Err(_) => run(&mut (self.base.clone(), Vec::new())),
        }
        Ok(())
    }

    /// Evaluates at joint values `q`.
    pub fn eval(&self, q: &[f64]) -> Result<Vec<f64>, SolveError> {
        let mut out = vec![0.0; self.outputs];
        self.eval_into(q, &mut out)?;
        Ok(out)
    }
}

/// A task model's forward kinematics compiled to a tape: f(q) for vector tasks and the tip
/// pose for all, with J by central differences (the geometric Jacobian for orientation and
/// pose). This is the numeric laws' view of a robot loaded from a spec.
#[derive(Clone, Debug)]
pub struct TapeKinematics {
    function: TapeFunction,
    kind: TaskKind,
    n: usize,
    m: usize,
    f_len: usize,
}

impl TapeKinematics {
    /// Compiles the task function of `model`; `params` gives values to the robot's symbolic
    /// parameters.
    pub fn new(
        graph: &Graph,
        model: &TaskModel,
        params: &[(&str, f64)],
    ) -> Result<TapeKinematics, EvalError> {
        let kind = TaskKind::of(model.task);
        let mut outputs: Vec<ExprId> = Vec::new();
        let f_len = match (&model.f, kind) {
            (Some(f), TaskKind::Vector) => {
                outputs.extend(f);
                f.len()
            }
            _ => 0,
        };
        outputs.extend(model.position);
        outputs.extend(model.rotation.iter().flatten());
        Ok(TapeKinematics {
            function: TapeFunction::new(graph, &model.joints, &outputs, params)?,
            kind,
            n: model.dof(),
            m: model.task_dim(),
            f_len,
        })
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// The task dimension.
    pub fn task_dim(&self) -> usize {
        self.m
    }

    fn values(&self, q: &[f64]) -> Result<Vec<f64>, SolveError> {
        let v = self.function.eval(q)?;
        super::check_finite(&v, "the forward kinematics")?;
        Ok(v)
    }

    /// The tip position and rotation matrix in base coordinates.
    pub fn pose(&self, q: &[f64]) -> Result<(Vector3<f64>, Matrix3<f64>), SolveError> {
        let v = self.values(q)?;
        Ok(split_pose(&v[self.f_len..]))
    }

    /// f(q) for a vector task.
    fn vector(&self, q: &[f64]) -> Result<DVector<f64>, SolveError> {
        let v = self.values(q)?;
        Ok(DVector::from_column_slice(&v[..self.f_len]))
    }
}

fn split_pose(v: &[f64]) -> (Vector3<f64>, Matrix3<f64>) {
    let p = Vector3::new(v[0], v[1], v[2]);
    // The model lists the rotation by rows.
    let r = Matrix3::from_row_slice(&v[3..12]);
    (p, r)
}

impl TaskFunction for TapeKinematics {
    type Dof = Dyn;
    type Task = Dyn;

    fn dims(&self) -> (Dyn, Dyn) {
        (Dyn(self.n), Dyn(self.m))
    }

    fn kind(&self) -> TaskKind {
        self.kind
    }

    fn point(&self, q: &DVector<f64>) -> Result<TaskPoint, SolveError> {
        Ok(match self.kind {
            TaskKind::Vector => TaskPoint::Vector(self.vector(q.as_slice())?),
            TaskKind::Orientation => TaskPoint::Orientation(self.pose(q.as_slice())?.1),
            TaskKind::Pose => {
                let (position, rotation) = self.pose(q.as_slice())?;
                TaskPoint::Pose { position, rotation }
            }
        })
    }

    fn jacobian(&self, q: &DVector<f64>) -> Result<OMatrix<f64, Dyn, Dyn>, SolveError> {
        let (n, m) = self.dims();
        match self.kind {
            TaskKind::Vector => {
                vector_jacobian(n, m, q, |i| self.periodic(i), |q| self.vector(q.as_slice()))
            }
            kind => pose_jacobian(n, m, kind, q, |i| self.periodic(i), |q| self.pose(q.as_slice())),
        }
    }

    fn periodic(&self, joint: usize) -> bool {
        self.function.periodic(joint)
    }
}

/// A one-output tape as an objective g, with ∇g by central differences centred at the reduced
/// angles of the joints g is periodic in.
impl ObjectiveFunction<Dyn> for TapeFunction {
    fn value(&self, q: &DVector<f64>) -> f64 {
        self.eval(q.as_slice()).ok().and_then(|v| v.first().copied()).unwrap_or(f64::NAN)
    }

    fn periodic(&self, joint: usize) -> bool {
        TapeFunction::periodic(self, joint)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::Chain;

    /// J from the tape by differences against J from the symbolic model, for every kind of
    /// task: ≈ 1e-11 apart (the central-difference error of `task.rs`).
    #[test]
    fn tape_jacobians_match_the_symbolic_ones() {
        for robot in ["planar3r", "wrist4", "iiwa7"] {
            let mut g = Graph::new();
            let (chain, task) = Chain::preset(&mut g, robot).unwrap();
            let model = chain.model(&mut g, task).unwrap();
            let kin = TapeKinematics::new(&g, &model, &[]).unwrap();
            let entries: Vec<ExprId> = model.jacobian.iter().flatten().copied().collect();
            let exact = TapeFunction::new(&g, &model.joints, &entries, &[]).unwrap();
            let q: Vec<f64> = (0..model.dof()).map(|i| 0.3 + 0.17 * i as f64).collect();
            let j = kin.jacobian(&DVector::from_vec(q.clone())).unwrap();
            let e = exact.eval(&q).unwrap();
            let (m, n) = (model.task_dim(), model.dof());
            for r in 0..m {
                for c in 0..n {
                    assert!((j[(r, c)] - e[r * n + c]).abs() < 1e-9, "{robot} J[{r},{c}]");
                }
            }
            assert_eq!(kin.point(&DVector::from_vec(q)).unwrap().dim(), m);
        }
    }

    #[test]
    fn unbound_parameters_are_errors() {
        let mut g = Graph::new();
        let (chain, task) = Chain::preset(&mut g, "planar:r1,1,1").unwrap();
        let model = chain.model(&mut g, task).unwrap();
        assert_eq!(
            TapeKinematics::new(&g, &model, &[]).unwrap_err(),
            EvalError::Unbound("r1".into())
        );
        let kin = TapeKinematics::new(&g, &model, &[("r1", 2.0)]).unwrap();
        let p = kin.pose(&[0.0, 0.0, 0.0]).unwrap().0;
        assert!((p[0] - 4.0).abs() < 1e-15);
        assert!(kin.pose(&[0.0, 0.0]).is_err());
    }
}
