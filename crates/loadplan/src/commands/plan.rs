//! `loadplan plan` and `loadplan regress`.

use crate::args::project_file;
use crate::error::{CliError, CliResult};
use crate::io;
use loadplan_output::files;
use loadplan_output::plan::{report_json, write_plan};
use loadplan_planner::{PlanReport, Task, plan, regress};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Plan a task: from Cartesian key poses to a smooth trajectory within every joint limit,
/// certified collision-free at every instant (repairing it when it collides).
#[derive(clap::Args, Debug)]
pub struct PlanArgs {
    /// The task file (TOML; see docs/files.md) [default: the example loading cell,
    /// scenes/loading_task.toml]
    #[arg(conflicts_with_all = ["robot", "srdf", "scene", "request"])]
    pub task: Option<PathBuf>,
    /// A MoveIt MotionPlanRequest (YAML: start_state and joint goal_constraints, joints
    /// matched by name) to plan instead of a task file; needs --robot and --scene
    #[arg(long, value_name = "FILE", requires_all = ["robot", "scene"])]
    pub request: Option<PathBuf>,
    /// The robot of --request (URDF or xacro)
    #[arg(long, value_name = "URDF", requires = "request")]
    pub robot: Option<PathBuf>,
    /// The robot's SRDF for --request: its disabled collision pairs
    #[arg(long, value_name = "FILE", requires = "request")]
    pub srdf: Option<PathBuf>,
    /// The scene of --request (a MoveIt PlanningScene .yaml, a .scene, or TOML/JSON)
    #[arg(long, value_name = "FILE", requires = "request")]
    pub scene: Option<PathBuf>,
    /// Output folder: trajectory.csv, trajectory.json, report.json, plots (SVG), and
    /// view.html (the motion in 3D, opened from disk in a browser)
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
            "  key '{}' ({}): {} IK solutions{}, {} in collision{}{at}{reached}",
            k.name,
            k.kind,
            k.solutions_found,
            match k.solutions_left_out_a_turn_apart {
                0 => String::new(),
                n => format!(" ({n} more a turn apart left out)"),
            },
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
    for l in &r.linear {
        let limit = l
            .tcp_speed_limit
            .map(|v| format!(" (tcp_speed {v} m/s)"))
            .unwrap_or_default();
        println!(
            "  linear '{}' -> '{}' ({:.3} m, {} via points): off the line at most {:.2} mm certified ({:.2} measured, tolerance {}), {:.4} rad ({:.4} measured, tolerance {}); TCP speed at most {:.3} m/s ({:.3} measured){limit}",
            l.from,
            l.to,
            l.length,
            l.via_points,
            1e3 * l.position.certified,
            1e3 * l.position.measured,
            1e3 * l.position.tolerance,
            l.orientation.certified,
            l.orientation.measured,
            l.orientation.tolerance,
            l.tcp_speed_bound,
            l.tcp_speed_measured,
        );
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
        if let Some(e) = &r.effort {
            let worst = e
                .joints
                .iter()
                .filter_map(|j| j.ratio.map(|ratio| (ratio, j)))
                .max_by(|a, b| a.0.total_cmp(&b.0));
            let step = e
                .joints
                .iter()
                .filter_map(|j| Some((j.largest_step?, j.step_at?, j)))
                .max_by(|a, b| a.0.total_cmp(&b.0));
            let use_of_limit = match worst {
                Some((ratio, j)) => format!(
                    "peak use of an effort limit {:.1}% ({} {:.0} N m at {:.3} s)",
                    100.0 * ratio,
                    j.name,
                    j.peak,
                    j.at_time
                ),
                None => "no effort limits given".into(),
            };
            if let Some((value, at, j)) = step {
                println!(
                    "  torques: {use_of_limit}; largest torque step {value:.1} N m ({} at {at:.3} s)",
                    j.name
                );
            }
        }
        println!("  written to {}", out.display());
    }
    let t = &r.timings_ms;
    println!(
        "  time (ms): IK {:.2}, choice {:.2}, timing {:.2}, linear {:.2}, check {:.2}, repair {:.2}, total {:.2} after loading",
        t.ik, t.choose, t.timing, t.linear, t.check, t.repair, t.total
    );
    for n in &r.notes {
        println!("  note: {n}");
    }
}

/// Runs `loadplan plan`.
pub fn run_plan(args: &PlanArgs) -> CliResult {
    let loaded = match (&args.request, &args.robot, &args.scene) {
        (Some(request), Some(robot), Some(scene)) => {
            Task::from_request(robot, args.srdf.as_deref(), scene, request)
        }
        _ => Task::load(
            &args
                .task
                .clone()
                .unwrap_or_else(|| project_file("scenes/loading_task.toml")),
        ),
    };
    let mut task = loaded?;
    if let Some(seed) = args.seed {
        task.seed = seed;
    }
    let result = plan(&task);
    for note in write_plan(&task, &result, &args.out, args.dt)? {
        eprintln!("note: view.html: {note}");
    }
    if args.json {
        println!("{}", report_json(&result.report));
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
/// against its expectations; print a table; exit 1 on any regression. Cases run in
/// parallel; the table and the JUnit file are in case order, as a serial run writes them.
#[derive(clap::Args, Debug)]
pub struct RegressArgs {
    /// The folder of cases [default: the project's tests/regress]
    #[arg(conflicts_with = "merge")]
    pub dir: Option<PathBuf>,
    /// Also write the results as JUnit XML
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Run only the cases whose name contains this
    #[arg(long, value_name = "TEXT", conflicts_with = "merge")]
    pub only: Option<String>,
    /// Cases run at once [default: the machine's cores]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..), conflicts_with = "merge")]
    pub jobs: Option<u32>,
    /// Run only shard K of N (the cases at positions K-1, K-1+N, ... in name order), for a
    /// CI matrix; each shard writes its own --junit, and --merge joins them
    #[arg(long, value_name = "K/N", conflicts_with = "merge")]
    pub partition: Option<regress::Partition>,
    /// Run nothing: join these JUnit files of shards into one (--junit FILE), in case
    /// order, and print the summary; exit 1 if any case failed
    #[arg(long, value_name = "FILE", num_args = 1.., requires = "junit")]
    pub merge: Vec<PathBuf>,
}

/// Runs `loadplan regress`.
pub fn run_regress(args: &RegressArgs) -> CliResult {
    if !args.merge.is_empty() {
        return merge(args);
    }
    let dir = args
        .dir
        .clone()
        .unwrap_or_else(|| project_file("tests/regress"));
    let mut cases = regress::cases(&dir).map_err(CliError)?;
    cases.retain(|c| {
        args.only
            .as_ref()
            .is_none_or(|o| c.to_string_lossy().contains(o.as_str()))
    });
    if let Some(partition) = &args.partition {
        cases = partition.select(&cases);
    }
    let jobs = args.jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |j| j as usize,
    );
    let results = regress::run_cases(&cases, jobs).map_err(CliError)?;
    print!("{}", regress::table(&results));
    if let Some(path) = &args.junit {
        files::write_atomic(path, regress::junit(&results).as_bytes())?;
    }
    Ok(if results.iter().all(|r| r.passed) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// `regress --merge`: joins the shards' JUnit files.
fn merge(args: &RegressArgs) -> CliResult {
    let files = args
        .merge
        .iter()
        .map(|p| Ok((p.clone(), io::read_text(p)?)))
        .collect::<Result<Vec<_>, CliError>>()?;
    let (xml, cases) = regress::merge_junit(&files).map_err(CliError)?;
    let out = args
        .junit
        .as_ref()
        .expect("clap requires --junit with --merge");
    files::write_atomic(out, xml.as_bytes())?;
    let failed: Vec<&str> = cases
        .iter()
        .filter(|c| !c.problems.is_empty())
        .map(|c| c.name.as_str())
        .collect();
    println!(
        "{} cases from {} files, {} passed, {} failed{}; written to {}",
        cases.len(),
        files.len(),
        cases.len() - failed.len(),
        failed.len(),
        if failed.is_empty() {
            String::new()
        } else {
            format!(" ({})", failed.join(", "))
        },
        out.display()
    );
    Ok(if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
