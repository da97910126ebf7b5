//! `loadplan plan` and `loadplan regress`.

use crate::args::project_file;
use crate::error::{CliError, CliResult};
use crate::{io, plot};
use loadplan_collision::CollisionWorld;
use loadplan_planner::{PlanReport, Task, plan, regress};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Plan a task: from Cartesian key poses to a smooth trajectory within every joint limit,
/// certified collision-free at every instant (repairing it when it collides).
#[derive(clap::Args, Debug)]
pub struct PlanArgs {
    /// The task file (TOML; see the README) [default: the example loading cell,
    /// scenes/loading_task.toml]
    pub task: Option<PathBuf>,
    /// Output folder: trajectory.csv, trajectory.json, report.json, plots
    #[arg(long, default_value = "out/plan", value_name = "DIR")]
    pub out: PathBuf,
    /// Sample step of trajectory.csv and the plots, seconds
    #[arg(long, default_value_t = 0.004, value_name = "S", value_parser = crate::args::positive_seconds)]
    pub dt: f64,
    /// Seed of every random choice [default: the task's, else 1]
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Print report.json instead of the summary
    #[arg(long)]
    pub json: bool,
}

/// The clearance (m) at `samples` evenly spaced times, for the clearance plot.
fn clearance_profile(
    task: &Task,
    trajectory: &loadplan_trajectory::Trajectory,
    samples: usize,
) -> Result<Vec<(f64, f64)>, CliError> {
    let world = CollisionWorld::new(
        &task.robot,
        &task.scene,
        &task.srdf.0,
        task.srdf.1.as_deref(),
    )
    .map_err(|e| CliError(e.to_string()))?;
    let mut ws = world.workspace();
    let mut q = vec![0.0; trajectory.dof()];
    Ok((0..=samples)
        .map(|i| {
            let t = trajectory.start() + trajectory.duration() * i as f64 / samples as f64;
            trajectory.position_into(t, &mut q);
            (t, world.clearance(&q, 0.0, &mut ws).min_clearance)
        })
        .collect())
}

fn print_summary(r: &PlanReport, out: &Path) {
    println!(
        "{} ({}, {} solver, {} method): {}",
        r.name, r.robot, r.solver, r.method, r.outcome
    );
    if let Some(f) = &r.failure {
        println!("  failed at {}: {}", f.stage, f.message);
    }
    for k in &r.keys {
        let reached = match (k.position_error, k.orientation_error) {
            (Some(p), Some(o)) => format!(", reached to {p:.1e} m / {o:.1e} rad"),
            _ => String::new(),
        };
        let at = k.time.map(|t| format!(" at {t:.3} s")).unwrap_or_default();
        println!(
            "  key '{}' ({}): {} IK solutions, {} in collision{}{at}{reached}",
            k.name,
            k.kind,
            k.solutions_found,
            k.solutions_in_collision,
            k.branch
                .as_ref()
                .map(|b| format!(", branch {b}"))
                .unwrap_or_default()
        );
    }
    for step in &r.repair {
        println!("  repair: {}: {}", step.action, step.result);
    }
    if let (Some(c), Some(l)) = (&r.clearance, &r.limits) {
        let tightest = l
            .joints
            .iter()
            .map(|j| j.velocity_ratio.max(j.acceleration_ratio).max(j.jerk_ratio))
            .fold(0.0, f64::max);
        println!(
            "  {:.3} s; certified clear: every pair at least {:.4} m apart (margin {} m); peak use of a joint limit {:.1}%",
            r.duration,
            c.min_clearance,
            c.margin,
            100.0 * tightest
        );
        println!("  written to {}", out.display());
    }
    let t = &r.timings_ms;
    println!(
        "  time (ms): IK {:.2}, choice {:.2}, timing {:.2}, check {:.2}, repair {:.2}, total {:.2} after loading",
        t.ik, t.choose, t.timing, t.check, t.repair, t.total
    );
    for n in &r.notes {
        println!("  note: {n}");
    }
}

/// Runs `loadplan plan`.
pub fn run_plan(args: &PlanArgs) -> CliResult {
    let path = args
        .task
        .clone()
        .unwrap_or_else(|| project_file("scenes/loading_task.toml"));
    let mut task = Task::load(&path).map_err(|e| CliError(e.to_string()))?;
    if let Some(seed) = args.seed {
        task.seed = seed;
    }
    let result = plan(&task);
    let report_json = serde_json::to_string_pretty(&result.report).expect("reports serialize");
    if let Some(trajectory) = &result.trajectory {
        let out = &args.out;
        io::write_atomic(
            &out.join("trajectory.csv"),
            io::trajectory_csv(trajectory, args.dt).as_bytes(),
        )?;
        io::write_atomic(
            &out.join("trajectory.json"),
            trajectory.to_json().as_bytes(),
        )?;
        let marks: Vec<f64> = result.report.keys.iter().filter_map(|k| k.time).collect();
        for (order, file) in [
            (0, "position"),
            (1, "velocity"),
            (2, "acceleration"),
            (3, "jerk"),
        ] {
            let (what, _) = plot::quantity(order);
            let svg = plot::trajectory_chart(
                trajectory,
                order,
                &format!("{} - joint {what}", task.name),
                args.dt,
                &marks,
            )?;
            io::write_atomic(&out.join(format!("{file}.svg")), svg.as_bytes())?;
        }
        let profile = clearance_profile(&task, trajectory, 400)?;
        let series = [
            plot::Series {
                name: "nearest pair".into(),
                points: profile,
            },
            plot::Series {
                name: "margin".into(),
                points: vec![
                    (trajectory.start(), task.scene.margin),
                    (trajectory.end(), task.scene.margin),
                ],
            },
        ];
        let svg = plot::line_chart(
            &format!("{} - clearance", task.name),
            "t (s)",
            "clearance (m)",
            &series,
            &marks,
        )?;
        io::write_atomic(&out.join("clearance.svg"), svg.as_bytes())?;
    }
    io::write_atomic(&args.out.join("report.json"), report_json.as_bytes())?;
    if args.json {
        println!("{report_json}");
    } else {
        print_summary(&result.report, &args.out);
    }
    Ok(if result.trajectory.is_some() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// Run every regression case in a folder (each a folder with task.toml and expect.toml)
/// against its expectations; print a table; exit 1 on any regression.
#[derive(clap::Args, Debug)]
pub struct RegressArgs {
    /// The folder of cases [default: the project's tests/regress]
    pub dir: Option<PathBuf>,
    /// Also write the results as JUnit XML
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Run only the cases whose name contains this
    #[arg(long, value_name = "TEXT")]
    pub only: Option<String>,
}

/// Runs `loadplan regress`.
pub fn run_regress(args: &RegressArgs) -> CliResult {
    let dir = args
        .dir
        .clone()
        .unwrap_or_else(|| project_file("tests/regress"));
    let cases = regress::cases(&dir).map_err(CliError)?;
    let results: Vec<regress::CaseResult> = cases
        .iter()
        .filter(|c| {
            args.only
                .as_ref()
                .is_none_or(|o| c.to_string_lossy().contains(o.as_str()))
        })
        .map(|c| regress::run_case(c))
        .collect();
    print!("{}", regress::table(&results));
    if let Some(path) = &args.junit {
        io::write_atomic(path, regress::junit(&results).as_bytes())?;
    }
    Ok(if results.iter().all(|r| r.passed) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
