//! # loadplan-ik
//!
//! Inverse kinematics of a robot's planning chain: given `T_base_tip` (the tip link's
//! pose in the base link's frame, metres and a unit quaternion), the joint vectors that
//! reach it.
//!
//! - [`opw`]: the analytic solver for ortho-parallel arms with a spherical wrist
//!   (Brandstoetter, Angerer and Hofbaur, 2014). Whether a chain is OPW, and its seven
//!   parameters, joint offsets and sign corrections, are found from the URDF itself
//!   ([`opw::detect`]); every solution (up to eight, more where a joint's range spans
//!   more than one turn) is returned.
//! - [`ur`]: the analytic solver for arms with three parallel axes and axes 5 and 6
//!   meeting (Universal Robots'), by subproblems on the product of exponentials of the
//!   URDF's zero configuration ([`ur::detect`]); up to eight solutions, turned as for OPW.
//! - [`geo`]: every six-axis revolute arm whose geometry has a subproblem decomposition
//!   (IK-Geo), found from the axis lines whatever the URDF's frames: a spherical wrist or
//!   shoulder in closed form, two neighbouring axes meeting by a 1-D search; every
//!   solution. Seven-axis arms with an end joint held ([`geo::redundant`]), swept for
//!   every solution.
//! - [`numeric`]: Levenberg-Marquardt within joint limits, with random restarts
//!   budgeted in work (attempts, iterations), for any serial chain.
//! - [`kbaseline`]: the `k` crate's Jacobian solver, as the baseline for benchmarks.
//!
//! Every solver returns [`Solutions`], each solution within the joint limits and checked
//! by forward kinematics, with a [`Branch`] label; choosing among them is
//! [`Solutions::nearest`]'s job.
//!
//! ```no_run
//! use loadplan_ik::{IkSolver, Solutions, solver_for};
//! use loadplan_robot::{LoadOptions, Robot};
//! let robot = Robot::load("robots/loader6/loader6.urdf".as_ref(), &LoadOptions::default()).unwrap();
//! let solver = solver_for(&robot, loadplan_ik::SolverKind::Auto, Default::default()).unwrap();
//! let mut ws = robot.workspace();
//! robot.forward(&[0.3, 1.2, 1.9, 0.1, 0.8, -0.2], &mut ws);
//! let target = robot.tip_pose(&ws);
//! let mut found = Solutions::new(robot.dof());
//! solver.solve(&target, None, &mut found);
//! assert!(found.len() >= 1);
//! ```

mod analytic;
mod branch;
pub mod geo;
pub mod kbaseline;
pub mod numeric;
pub mod opw;
mod subproblems;
pub mod ur;

pub use analytic::{AnalyticSolver, ClosedForm};
pub use branch::{Branch, SingularityMeasures, branch_at, branch_of, singularity_measures};

use loadplan_robot::{FkWorkspace, Isometry, Robot};

/// How far (rad, or m for prismatic joints) a computed solution may lie outside a
/// position limit and still be accepted, clamped onto the limit: a configuration exactly
/// at a limit comes back from the closed-form solver a rounding error away from it.
pub const LIMIT_TOLERANCE: f64 = 1e-9;

/// A set of IK solutions: joint vectors (radians, metres for prismatic joints, in the
/// robot's active-joint order) with their branch labels. Reused between calls so a hot
/// loop does not allocate.
#[derive(Clone, Debug, PartialEq)]
pub struct Solutions {
    dof: usize,
    values: Vec<f64>,
    branches: Vec<Branch>,
    truncated: bool,
}

impl Solutions {
    /// An empty set for `dof` joints.
    pub fn new(dof: usize) -> Self {
        Self {
            dof,
            values: Vec::new(),
            branches: Vec::new(),
            truncated: false,
        }
    }

    /// Number of solutions.
    pub fn len(&self) -> usize {
        self.branches.len()
    }

    /// True when there is no solution (the pose is unreachable within the limits).
    pub fn is_empty(&self) -> bool {
        self.branches.is_empty()
    }

    /// Solution `i`.
    pub fn get(&self, i: usize) -> &[f64] {
        &self.values[i * self.dof..(i + 1) * self.dof]
    }

    /// Branch label of solution `i`.
    pub fn branch(&self, i: usize) -> Branch {
        self.branches[i]
    }

    /// All solutions, in order.
    pub fn iter(&self) -> impl Iterator<Item = &[f64]> + '_ {
        self.values.chunks(self.dof)
    }

    /// True when a solution within `tolerance` of `q` on every joint is already there.
    pub fn contains_near(&self, q: &[f64], tolerance: f64) -> bool {
        self.iter()
            .any(|s| s.iter().zip(q).all(|(a, b)| (a - b).abs() <= tolerance))
    }

    /// Removes every solution.
    pub fn clear(&mut self) {
        self.values.clear();
        self.branches.clear();
        self.truncated = false;
    }

    /// True when a wall-clock cap cut the search short: then which solutions were found
    /// depends on the machine's speed (see [`numeric::NumericOptions::time_limit`]).
    pub fn truncated(&self) -> bool {
        self.truncated
    }

    /// Marks the set as cut short by a wall-clock cap.
    pub fn set_truncated(&mut self) {
        self.truncated = true;
    }

    /// Adds `q` unless an equal solution (within `1e-9` per joint) is already there.
    pub fn push(&mut self, q: &[f64], branch: Branch) {
        assert_eq!(q.len(), self.dof, "solution length");
        if self.contains_near(q, 1e-9) {
            return;
        }
        self.values.extend_from_slice(q);
        self.branches.push(branch);
    }

    /// Adds `q`, known to differ from every solution there.
    pub(crate) fn push_new(&mut self, q: &[f64], branch: Branch) {
        assert_eq!(q.len(), self.dof, "solution length");
        self.values.extend_from_slice(q);
        self.branches.push(branch);
    }

    /// Index of the solution nearest `reference` in the weighted distance
    /// `sum w_i (q_i - r_i)^2` (all weights 1 when `weights` is `None`).
    pub fn nearest(&self, reference: &[f64], weights: Option<&[f64]>) -> Option<usize> {
        let distance = |q: &[f64]| -> f64 {
            q.iter()
                .zip(reference)
                .enumerate()
                .map(|(i, (a, b))| weights.map_or(1.0, |w| w[i]) * (a - b) * (a - b))
                .sum()
        };
        (0..self.len()).min_by(|&a, &b| distance(self.get(a)).total_cmp(&distance(self.get(b))))
    }
}

/// An inverse kinematics solver for one robot's planning chain.
pub trait IkSolver {
    /// Short name (`opw`, `numeric`, `k`).
    fn name(&self) -> &'static str;

    /// The arm's family as the solver found it, in words ("spherical wrist (axes 4, 5, 6
    /// meet); axes 2 and 3 parallel"); the name where the solver knows no family.
    fn family(&self) -> String {
        self.name().to_string()
    }

    /// Replaces the contents of `out` with the solutions found for `target`
    /// (`T_base_tip`); each is within the joint limits and reproduces `target` by forward
    /// kinematics within the solver's tolerance. `seed` (one value per joint) is the
    /// configuration to stay near: solvers that find one solution find the one nearest
    /// it, the OPW solver uses it for the defined choice at a wrist singularity.
    fn solve(&self, target: &Isometry, seed: Option<&[f64]>, out: &mut Solutions);
}

/// Which solver to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolverKind {
    /// OPW when the chain is OPW, else the three-parallel-axes solver when it has those,
    /// else the subproblem solver when a family fits, else numeric.
    Auto,
    /// The analytic OPW solver (an error when the chain is not OPW).
    Opw,
    /// The analytic solver for three parallel axes (an error when the chain has not).
    Ur,
    /// The solver by subproblems, in closed form or by a 1-D search (an error when no
    /// family fits the chain).
    Geo,
    /// The numeric solver.
    Numeric,
    /// The `k` crate's Jacobian solver.
    K,
}

impl SolverKind {
    /// Every kind, in the order help texts list them.
    pub const ALL: [SolverKind; 6] = [
        SolverKind::Auto,
        SolverKind::Opw,
        SolverKind::Ur,
        SolverKind::Geo,
        SolverKind::Numeric,
        SolverKind::K,
    ];

    /// The kind's name wherever a user gives one (command line, Python): `auto`, `opw`,
    /// `ur`, `numeric` or `k`.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Auto => "auto",
            SolverKind::Opw => "opw",
            SolverKind::Ur => "ur",
            SolverKind::Geo => "geo",
            SolverKind::Numeric => "numeric",
            SolverKind::K => "k",
        }
    }

    /// What the kind is, in one line (for help texts).
    pub fn summary(self) -> &'static str {
        match self {
            SolverKind::Auto => {
                "OPW when the chain is OPW, else ur when it has three parallel axes, else geo \
                 when a subproblem family fits, else numeric"
            }
            SolverKind::Opw => "The analytic OPW solver",
            SolverKind::Ur => {
                "The analytic solver for three parallel axes and axes 5 and 6 meeting \
                 (Universal Robots' arms)"
            }
            SolverKind::Geo => {
                "The solver by subproblems (IK-Geo), found from the axes whatever the URDF's \
                 frames: closed form for a spherical wrist or shoulder, a 1-D search where two \
                 neighbouring axes meet; on seven axes an end joint held at the seed's value, \
                 or swept without a seed"
            }
            SolverKind::Numeric => {
                "Levenberg-Marquardt with restarts, budgeted in attempts (the same result on \
                 any machine)"
            }
            SolverKind::K => "The k crate's Jacobian solver",
        }
    }

    /// The kind named `name` (see [`SolverKind::name`]), else a message that lists the
    /// names.
    pub fn from_name(name: &str) -> Result<SolverKind, String> {
        SolverKind::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| {
                format!(
                    "'{name}': use {}",
                    SolverKind::ALL
                        .map(|k| format!("'{}'", k.name()))
                        .join(", ")
                )
            })
    }
}

/// The solver of `kind` for `robot` (`numeric` configures the numeric solver), or why it
/// cannot be built (the chain is not OPW, or has not three parallel axes).
pub fn solver_for(
    robot: &Robot,
    kind: SolverKind,
    numeric: numeric::NumericOptions,
) -> Result<Box<dyn IkSolver + '_>, String> {
    SolverSetup::new().solver(robot, kind, numeric)
}

/// What building a solver for one robot costs most, found once (on first use) and shared
/// by the solvers built from it, by any thread: whether the chain is OPW or has three
/// parallel axes, with its model, and the numeric solver's library of starts.
#[derive(Default)]
pub struct SolverSetup {
    opw: std::sync::OnceLock<Result<opw::OpwModel, String>>,
    ur: std::sync::OnceLock<Result<ur::UrModel, String>>,
    geo: std::sync::OnceLock<Result<geo::GeoModel, String>>,
    redundant: std::sync::OnceLock<Result<geo::redundant::RedundantModel, String>>,
    library: std::sync::OnceLock<std::sync::Arc<numeric::Library>>,
}

impl SolverSetup {
    /// An empty setup: nothing is found until a solver needs it.
    pub fn new() -> Self {
        Self::default()
    }

    /// The solver of `kind` for `robot` (the robot this setup was made for), as
    /// [`solver_for`] builds it.
    pub fn solver<'a>(
        &self,
        robot: &'a Robot,
        kind: SolverKind,
        numeric: numeric::NumericOptions,
    ) -> Result<Box<dyn IkSolver + 'a>, String> {
        let numeric_solver = |options: numeric::NumericOptions| {
            let library = self
                .library
                .get_or_init(|| {
                    std::sync::Arc::new(numeric::Library::new(robot, options.random_seed))
                })
                .clone();
            Box::new(numeric::NumericSolver::with_library(
                robot, options, library,
            ))
        };
        let opw = || self.opw.get_or_init(|| opw::detect(robot));
        let ur = || self.ur.get_or_init(|| ur::detect(robot));
        let geo = || self.geo.get_or_init(|| geo::detect(robot));
        Ok(match kind {
            SolverKind::Auto => match opw() {
                Ok(model) => Box::new(AnalyticSolver::new(robot, *model)),
                Err(_) => match ur() {
                    Ok(model) => Box::new(AnalyticSolver::new(robot, *model)),
                    Err(_) => match geo() {
                        Ok(model) => Box::new(AnalyticSolver::new(robot, *model)),
                        Err(_) => numeric_solver(numeric),
                    },
                },
            },
            SolverKind::Opw => match opw() {
                Ok(model) => Box::new(AnalyticSolver::new(robot, *model)),
                Err(reason) => return Err(format!("not an OPW arm: {reason}")),
            },
            SolverKind::Ur => match ur() {
                Ok(model) => Box::new(AnalyticSolver::new(robot, *model)),
                Err(reason) => {
                    return Err(format!("not an arm with three parallel axes: {reason}"));
                }
            },
            SolverKind::Geo if robot.dof() == 7 => {
                match self.redundant.get_or_init(|| geo::redundant::detect(robot)) {
                    Ok(model) => Box::new(geo::redundant::RedundantSolver::new(robot, *model)),
                    Err(reason) => return Err(format!("no subproblem family fits: {reason}")),
                }
            }
            SolverKind::Geo => match geo() {
                Ok(model) => Box::new(AnalyticSolver::new(robot, *model)),
                Err(reason) => return Err(format!("no subproblem family fits: {reason}")),
            },
            SolverKind::Numeric => numeric_solver(numeric),
            SolverKind::K => Box::new(
                kbaseline::KSolver::new(robot)
                    .map_err(|e| format!("the k crate cannot build the chain: {e}"))?,
            ),
        })
    }
}

/// Position error (m) and orientation error (rad) of the tip at `q` against `target`.
pub fn pose_error(robot: &Robot, ws: &mut FkWorkspace, q: &[f64], target: &Isometry) -> (f64, f64) {
    robot.forward(q, ws);
    let reached = robot.tip_pose(ws);
    (
        (reached.translation.vector - target.translation.vector).norm(),
        reached.rotation.angle_to(&target.rotation),
    )
}
