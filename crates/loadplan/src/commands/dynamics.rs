//! `loadplan dynamics`: joint torques along a trajectory, or at given states.

use crate::args::{RobotOptions, load};
use crate::error::{CliError, CliResult};
use crate::io;
use loadplan_output::files;
use loadplan_planner::effort::{self, EffortReport, Torques};
use loadplan_planner::inputs::{Inputs, Loaded, read_number_table, read_trajectory};
use loadplan_robot::Robot;
use loadplan_trajectory::State;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Joint torques (N m; N for prismatic joints) by inverse dynamics: along a trajectory
/// (JSON, evaluated exactly as `plan` samples it or every --dt, with its peaks and torque
/// steps), or at the states
/// of a CSV (columns t, NAME.pos, NAME.vel, NAME.acc per joint, each row a state), with
/// the attached objects of a scene and gravity. Exit 1 when a torque exceeds its effort
/// limit.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub file: crate::args::RobotFile,
    /// The trajectory: JSON from `fit --trajectory` or `plan`, or a CSV of states
    #[arg(long, value_name = "FILE")]
    pub trajectory: PathBuf,
    /// A scene whose `[[attached]]` objects with a mass or density are carried, and whose
    /// `[robot]` pose places the robot in the world
    #[arg(long, value_name = "SCENE")]
    pub scene: Option<PathBuf>,
    /// Gravity in the world frame, m/s^2
    #[arg(
        long,
        value_name = "GX,GY,GZ",
        default_value = "0,0,-9.81",
        allow_hyphen_values = true
    )]
    pub gravity: String,
    /// Step of the evaluation of a JSON trajectory, seconds [default: as `plan` samples
    /// it, along the trajectory's pieces: every break, and equal intervals within each
    /// piece]
    #[arg(long, value_name = "S", value_parser = crate::args::positive_seconds)]
    pub dt: Option<f64>,
    /// Also draw the torques as an SVG plot
    #[arg(long, value_name = "FILE.svg")]
    pub svg: Option<PathBuf>,
    #[command(flatten)]
    pub robot: RobotOptions,
    /// Print JSON Lines: one {"t", "effort"} per state, then {"summary"}
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Line<'a> {
    t: f64,
    effort: &'a [f64],
}

#[derive(Serialize)]
struct Summary<'a> {
    summary: &'a EffortReport,
}

/// The states of a CSV: columns `t`, then `NAME.pos`, `NAME.vel`, `NAME.acc` for every
/// active joint (in any order; other columns are ignored).
pub fn read_states(path: &Path, robot: &Robot) -> Result<Vec<State>, CliError> {
    let table = read_number_table(path)?;
    let header = table.header.as_ref().ok_or_else(|| {
        CliError(format!(
            "{}: the first row must be a header: t, then NAME.pos, NAME.vel, NAME.acc per joint",
            path.display()
        ))
    })?;
    let column = |name: &str| {
        header.iter().position(|h| h == name).ok_or_else(|| {
            CliError(format!(
                "{}: no column '{name}' (a CSV of states has t, then NAME.pos, NAME.vel and NAME.acc for each of {})",
                path.display(),
                robot.active_joint_names().join(", ")
            ))
        })
    };
    let time = column("t")?;
    let names = robot.active_joint_names();
    let columns = names
        .iter()
        .map(|n| {
            Ok([
                column(&format!("{n}.pos"))?,
                column(&format!("{n}.vel"))?,
                column(&format!("{n}.acc"))?,
            ])
        })
        .collect::<Result<Vec<_>, CliError>>()?;
    Ok(table
        .rows
        .iter()
        .map(|(_, row)| State {
            t: row[time],
            position: columns.iter().map(|c| row[c[0]]).collect(),
            velocity: columns.iter().map(|c| row[c[1]]).collect(),
            acceleration: columns.iter().map(|c| row[c[2]]).collect(),
            jerk: vec![0.0; names.len()],
        })
        .collect())
}

/// Runs `loadplan dynamics`.
pub fn run(args: &Args) -> CliResult {
    let urdf = args.file.path();
    let Loaded { robot, scene, .. } = load(&Inputs {
        scene: args.scene.clone(),
        ..args.robot.inputs(urdf.clone())
    })?;
    let gravity: [f64; 3] = io::parse_numbers(&args.gravity, "--gravity")?
        .try_into()
        .map_err(|v: Vec<f64>| {
            CliError(format!(
                "--gravity: {} values; give gx,gy,gz (m/s^2)",
                v.len()
            ))
        })?;
    let (dynamics, gravity_root) = effort::dynamics_of(&robot, &scene, gravity);
    if !dynamics.has_mass() {
        return Err(CliError(format!(
            "{}: no link has an <inertial> element (and no attached object a mass): there are no torques to compute",
            urdf.display()
        )));
    }
    for warning in dynamics.warnings() {
        eprintln!("warning: {warning}");
    }
    let is_json = args.trajectory.extension().is_some_and(|e| e == "json");
    let n = robot.dof();
    let mut tau = vec![0.0; n];
    let mut lines: Vec<(f64, Vec<f64>)> = Vec::new();
    let report = if is_json {
        let trajectory = read_trajectory(&args.trajectory, &robot)?;
        let sampling = args
            .dt
            .map_or(effort::Sampling::Pieces, effort::Sampling::Every);
        let samples = effort::sample(&dynamics, gravity_root, &trajectory, sampling);
        lines.extend(
            samples
                .times
                .iter()
                .copied()
                .zip(samples.torques.iter().cloned()),
        );
        effort::check(&dynamics, gravity_root, gravity, &trajectory, &samples)
    } else {
        let states = read_states(&args.trajectory, &robot)?;
        let mut torques = Torques::new(&dynamics, gravity_root);
        let mut peaks = vec![(0.0_f64, 0.0); n];
        for s in &states {
            torques.of(s, &mut tau);
            for (p, v) in peaks.iter_mut().zip(&tau) {
                if v.abs() > p.0 {
                    *p = (v.abs(), s.t);
                }
            }
            lines.push((s.t, tau.clone()));
        }
        effort::report(
            &dynamics,
            gravity,
            "the given states: the largest over the rows".to_string(),
            None,
            &peaks,
            &vec![None; n],
        )
    };
    if let Some(path) = &args.svg {
        let names = robot.active_joint_names();
        let series: Vec<loadplan_output::plot::Series> = names
            .iter()
            .enumerate()
            .map(|(j, name)| loadplan_output::plot::Series {
                name: name.to_string(),
                points: lines.iter().map(|(t, tau)| (*t, tau[j])).collect(),
            })
            .collect();
        let svg = loadplan_output::plot::line_chart(
            &format!("{} - joint torques", robot.name()),
            "t (s)",
            "torque (N m)",
            &series,
            &[],
        )?;
        files::write_atomic(path, svg.as_bytes())?;
    }
    if args.json {
        for (t, effort) in &lines {
            println!(
                "{}",
                serde_json::to_string(&Line { t: *t, effort }).expect("output types serialize")
            );
        }
        println!(
            "{}",
            serde_json::to_string(&Summary { summary: &report }).expect("output types serialize")
        );
    } else {
        print_text(&report, lines.len());
    }
    Ok(if report.within {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn print_text(r: &EffortReport, states: usize) {
    println!(
        "{states} states, gravity {:?} m/s^2; peaks {}",
        r.gravity, r.method
    );
    println!(
        "  {:<16} {:>12} {:>9} {:>12} {:>8} {:>13} {:>9}",
        "joint", "peak N m", "at s", "limit N m", "use", "largest step", "at s"
    );
    for j in &r.joints {
        let opt = |v: Option<f64>, digits: usize| {
            v.map_or_else(|| "-".to_string(), |x| format!("{x:.digits$}"))
        };
        println!(
            "  {:<16} {:>12.2} {:>9.3} {:>12} {:>8} {:>13} {:>9}",
            j.name,
            j.peak,
            j.at_time,
            opt(j.limit, 1),
            j.ratio
                .map_or_else(|| "-".into(), |x| format!("{:.1}%", 100.0 * x)),
            opt(j.largest_step, 2),
            opt(j.step_at, 3)
        );
    }
    println!(
        "  {}",
        if r.within {
            "every torque within its effort limit (joints without a limit are not checked)"
        } else {
            "a torque exceeds its effort limit"
        }
    );
}
