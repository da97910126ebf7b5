//! `loadplan ik`: inverse kinematics of one pose or a file of them.

use super::print_json;
use crate::args::{RobotOptions, check_joint_vector, load};
use crate::error::{CliError, CliResult};
use crate::io;
use loadplan_ik::numeric::NumericOptions;
use loadplan_ik::{IkSolver, Solutions, SolverKind, solver_for};
use loadplan_robot::{Isometry, Robot, nalgebra as na};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Inverse kinematics: the joint vectors that put the tip at a pose given in the base
/// frame. An unreachable pose is a result (no solutions, exit code 1), not an error.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub file: crate::args::RobotFile,
    /// Tip pose in the base frame: "x,y,z,qx,qy,qz,qw" (metres; unit quaternion, scalar
    /// last). A quaternion whose norm is within 1% of 1 is normalized (with a warning);
    /// any other norm is refused.
    #[arg(
        long,
        value_name = "POSE",
        allow_hyphen_values = true,
        required_unless_present = "poses",
        conflicts_with = "poses"
    )]
    pub pose: Option<String>,
    /// CSV of poses, one "x,y,z,qx,qy,qz,qw" a row (optional header); prints JSON Lines
    /// {"index", "solutions", "branches", "time_us"} and a summary on stderr
    #[arg(long, value_name = "FILE.csv")]
    pub poses: Option<PathBuf>,
    /// Configuration to stay near, one value per joint: without --all the solution
    /// nearest it is printed [default: the middle of each joint's range]
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    pub seed: Option<String>,
    /// Print every solution (all branches, and every angle a turn apart within limits)
    #[arg(long)]
    pub all: bool,
    /// Solver: auto (OPW when the chain is OPW, else ur when it has three parallel axes,
    /// else geo when a subproblem family fits, else numeric), opw, ur, geo, numeric, or k
    /// (the k crate's Jacobian solver, the baseline)
    #[arg(long, value_enum, default_value_t = SolverArg(SolverKind::Auto))]
    pub solver: SolverArg,
    /// A wall-clock cap on the numeric search of each pose, milliseconds [default: none;
    /// the search is budgeted in attempts]. When it cuts a search short the output says
    /// so, and which solutions are found then depends on the machine's speed
    #[arg(long, value_name = "MS")]
    pub time_limit: Option<f64>,
    #[command(flatten)]
    pub robot: RobotOptions,
    /// Print JSON instead of text
    #[arg(long)]
    pub json: bool,
}

/// A solver on the command line: [`SolverKind`]'s names and summaries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SolverArg(pub SolverKind);

impl clap::ValueEnum for SolverArg {
    fn value_variants<'a>() -> &'a [Self] {
        const ALL: [SolverArg; 5] = [
            SolverArg(SolverKind::ALL[0]),
            SolverArg(SolverKind::ALL[1]),
            SolverArg(SolverKind::ALL[2]),
            SolverArg(SolverKind::ALL[3]),
            SolverArg(SolverKind::ALL[4]),
        ];
        &ALL
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.0.name()).help(self.0.summary()))
    }
}

/// Parses "x,y,z,qx,qy,qz,qw" into `T_base_tip`; normalizes a nearly unit quaternion
/// with a warning, refuses others.
pub fn parse_pose(text: &str, what: &str) -> Result<Isometry, CliError> {
    let v = io::parse_numbers(text, what)?;
    pose_from_values(&v, what)
}

/// Reads a CSV of poses, one `x,y,z,qx,qy,qz,qw` a row (an optional header), as
/// [`parse_pose`] reads each.
pub fn read_poses(path: &std::path::Path) -> Result<Vec<Isometry>, CliError> {
    let table = loadplan_planner::inputs::read_number_table(path)?;
    table
        .rows
        .iter()
        .map(|(line, row)| pose_from_values(row, &format!("{}:{line}", path.display())))
        .collect()
}

fn pose_from_values(v: &[f64], what: &str) -> Result<Isometry, CliError> {
    let [x, y, z, qx, qy, qz, qw] = v else {
        return Err(CliError(format!(
            "{what}: {} values; give x,y,z,qx,qy,qz,qw",
            v.len()
        )));
    };
    let norm = (qx * qx + qy * qy + qz * qz + qw * qw).sqrt();
    if (norm - 1.0).abs() > 0.01 {
        return Err(CliError(format!(
            "{what}: the quaternion [{qx}, {qy}, {qz}, {qw}] has norm {norm}, not 1: give a unit quaternion, scalar last (x,y,z,w)"
        )));
    }
    if (norm - 1.0).abs() > 1e-12 {
        eprintln!("warning: {what}: quaternion norm {norm}; normalized");
    }
    let q = na::UnitQuaternion::from_quaternion(na::Quaternion::new(*qw, *qx, *qy, *qz));
    Ok(Isometry::from_parts(na::Translation3::new(*x, *y, *z), q))
}

#[derive(Serialize)]
struct IkJson<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    index: Option<usize>,
    solver: &'static str,
    /// The arm's family as the solver found it (`--pose` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    family: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tip: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    base: Option<&'a str>,
    solutions: Vec<Vec<f64>>,
    branches: Vec<String>,
    /// True when `--time-limit` cut the search short.
    truncated: bool,
    time_us: f64,
}

/// What one solve gave: the chosen solutions, their branch labels, whether a time limit
/// cut the search short, and the time it took (microseconds).
struct Solved {
    solutions: Vec<Vec<f64>>,
    branches: Vec<String>,
    truncated: bool,
    time_us: f64,
}

fn solve(
    solver: &dyn IkSolver,
    target: &Isometry,
    seed: Option<&[f64]>,
    reference: &[f64],
    all: bool,
    found: &mut Solutions,
) -> Solved {
    let start = Instant::now();
    solver.solve(target, seed, found);
    let time_us = start.elapsed().as_secs_f64() * 1e6;
    let chosen: Vec<usize> = if all {
        (0..found.len()).collect()
    } else {
        found.nearest(reference, None).into_iter().collect()
    };
    Solved {
        solutions: chosen.iter().map(|&i| found.get(i).to_vec()).collect(),
        branches: chosen
            .iter()
            .map(|&i| found.branch(i).to_string())
            .collect(),
        truncated: found.truncated(),
        time_us,
    }
}

/// Runs `loadplan ik`.
pub fn run(args: &Args) -> CliResult {
    let urdf = args.file.path();
    let robot = load(&args.robot.inputs(urdf.clone()))?.robot;
    let seed = args
        .seed
        .as_deref()
        .map(|s| io::parse_numbers(s, "--seed"))
        .transpose()?;
    if let Some(s) = &seed {
        check_joint_vector(&robot, s, "--seed")?;
    }
    let kind = args.solver.0;
    let time_limit = args
        .time_limit
        .map(|ms| {
            if ms.is_finite() && ms >= 0.0 {
                Ok(std::time::Duration::from_secs_f64(ms / 1e3))
            } else {
                Err(CliError(format!(
                    "--time-limit {ms}: give a non-negative number of milliseconds"
                )))
            }
        })
        .transpose()?;
    let numeric = NumericOptions {
        all: args.all,
        time_limit,
        ..NumericOptions::default()
    };
    let solver = solver_for(&robot, kind, numeric)
        .map_err(|e| CliError(format!("{}: {e}", urdf.display())))?;
    let reference = seed
        .clone()
        .unwrap_or_else(|| robot.active_joints().map(|j| j.limits.middle()).collect());
    let query = Query {
        solver: solver.as_ref(),
        seed: seed.as_deref(),
        reference: &reference,
        all: args.all,
    };
    match &args.poses {
        Some(path) => run_poses(path, &query),
        None => run_pose(args, &robot, &query),
    }
}

/// `--poses FILE`: one JSON line per pose, a summary on stderr; exit 1 when a pose is
/// unreachable.
fn run_poses(path: &std::path::Path, query: &Query<'_>) -> CliResult {
    let mut found = Solutions::new(query.reference.len());
    let targets = read_poses(path)?;
    let mut times = Vec::with_capacity(targets.len());
    let mut unreachable = 0;
    let mut truncated = 0;
    for (index, target) in targets.iter().enumerate() {
        let solved = query.solve(target, &mut found);
        unreachable += usize::from(solved.solutions.is_empty());
        truncated += usize::from(solved.truncated);
        times.push(solved.time_us);
        let line = IkJson {
            index: Some(index),
            solver: query.solver.name(),
            family: None,
            tip: None,
            base: None,
            solutions: solved.solutions,
            branches: solved.branches,
            truncated: solved.truncated,
            time_us: solved.time_us,
        };
        println!(
            "{}",
            serde_json::to_string(&line).expect("output types serialize")
        );
    }
    times.sort_by(f64::total_cmp);
    eprintln!(
        "{} poses with {}: {} solved, {} unreachable; time per pose median {:.2} us, 99th percentile {:.2} us",
        targets.len(),
        query.solver_label(),
        targets.len() - unreachable,
        unreachable,
        times[times.len() / 2],
        times[(times.len() * 99) / 100]
    );
    if truncated > 0 {
        eprintln!(
            "note: --time-limit cut {truncated} search(es) short: more solutions may exist, and another run may find others"
        );
    }
    Ok(if unreachable == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// `--pose`: the solutions as text or JSON; exit 1 when it is unreachable.
fn run_pose(args: &Args, robot: &Robot, query: &Query<'_>) -> CliResult {
    let target = parse_pose(args.pose.as_deref().unwrap_or_default(), "--pose")?;
    let mut found = Solutions::new(robot.dof());
    let solved = query.solve(&target, &mut found);
    let reachable = !solved.solutions.is_empty();
    let time_us = solved.time_us;
    let chain = robot.chain();
    let out = IkJson {
        index: None,
        solver: query.solver.name(),
        family: Some(query.solver.family()),
        tip: Some(&robot.links()[chain.tip].name),
        base: Some(&robot.links()[chain.base].name),
        solutions: solved.solutions,
        branches: solved.branches,
        truncated: solved.truncated,
        time_us,
    };
    if args.json {
        print_json(&out);
    } else if !reachable {
        println!(
            "unreachable: no solution within the joint limits ({} solver, {:.1} us)",
            query.solver_label(),
            time_us
        );
    } else {
        println!(
            "{} solution(s) by {} in {:.1} us ({}):",
            out.solutions.len(),
            query.solver_label(),
            time_us,
            robot.active_joint_names().join(", ")
        );
        for (q, b) in out.solutions.iter().zip(&out.branches) {
            let values: Vec<String> = q.iter().map(|v| format!("{v:.9}")).collect();
            println!("  {b}  [{}]", values.join(", "));
        }
    }
    if out.truncated && !args.json {
        println!(
            "note: --time-limit cut the search short: more solutions may exist, and another run may find others"
        );
    }
    Ok(if reachable {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// What every pose is solved with: the solver, the seed, the configuration to stay near
/// and whether all solutions are kept.
struct Query<'a> {
    solver: &'a dyn IkSolver,
    seed: Option<&'a [f64]>,
    reference: &'a [f64],
    all: bool,
}

impl Query<'_> {
    /// The solver's name, with the arm's family where it found one: `geo (spherical
    /// wrist (axes 4, 5, 6 meet); axes 2 and 3 parallel)`.
    fn solver_label(&self) -> String {
        let (name, family) = (self.solver.name(), self.solver.family());
        if family == name {
            name.to_string()
        } else {
            format!("{name} ({family})")
        }
    }

    fn solve(&self, target: &Isometry, found: &mut Solutions) -> Solved {
        solve(
            self.solver,
            target,
            self.seed,
            self.reference,
            self.all,
            found,
        )
    }
}
