//! `loadplan compare`: the paper's study reproduced (quintic segments against cubic
//! B-splines, plus the degree-5 B-spline) on Table 1.

use super::fit::{TimingReport, timing_report};
use super::print_json;
use crate::args::{ViaRuleArg, bounds_for_columns, load, project_file};
use crate::error::{CliError, CliResult};
use crate::io;
use loadplan_output::{files, plot};
use loadplan_planner::effort::{self, EffortReport};
use loadplan_planner::inputs::{Inputs, Loaded};
use loadplan_trajectory::metrics::{self, Metrics};
use loadplan_trajectory::{EndConditions, Method, fit};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Reproduce the paper's comparison: fit the key points (default: the paper's Table 1,
/// docs/table1.csv) with fifth-degree polynomials (Method 1), cubic B-splines (Method 2),
/// cubic B-splines at rest at both ends and degree-5 B-splines; write samples, metrics,
/// the joint torques of each motion on a robot (default: loader6 carrying its steel
/// column), a Markdown table and the figures.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Key points, CSV t,NAME1,...  [default: the project's docs/table1.csv]
    #[arg(long, value_name = "FILE.csv")]
    pub points: Option<PathBuf>,
    /// Limits for the time-scaling columns [default: docs/table1_limits.toml, 2 rad/s and 4 rad/s^2]
    #[arg(long, value_name = "FILE")]
    pub limits: Option<PathBuf>,
    /// Output folder
    #[arg(long, default_value = "out/compare", value_name = "DIR")]
    pub out: PathBuf,
    /// Sample step of the CSV files and figures, seconds
    #[arg(long, default_value_t = 0.01, value_name = "S", value_parser = crate::args::positive_seconds)]
    pub dt: f64,
    /// Via rule of the quintic method
    #[arg(long, value_enum, default_value_t = ViaRuleArg::MeanSlope)]
    pub via_rule: ViaRuleArg,
    /// The robot whose joints follow the key points (one per column, in order), for the
    /// torques [default: robots/loader6/loader6.urdf]
    #[arg(long, value_name = "URDF")]
    pub robot: Option<PathBuf>,
    /// A scene whose attached objects the robot carries [default:
    /// docs/loader6_column.toml, the steel column]
    #[arg(long, value_name = "SCENE")]
    pub scene: Option<PathBuf>,
    /// Print metrics.json on stdout instead of the summary
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct MethodResult {
    metrics: Metrics,
    timing: TimingReport,
    torques: EffortReport,
}

#[derive(Serialize)]
struct Report {
    points: String,
    limits: String,
    robot: String,
    scene: String,
    via_rule: &'static str,
    key_times: Vec<f64>,
    methods: BTreeMap<&'static str, MethodResult>,
}

/// The methods compared, with their file stems and the paper's figure numbers for
/// angle, velocity and acceleration (none for the degree-5 B-spline, which the paper
/// does not have).
fn methods(via: ViaRuleArg) -> [(&'static str, Method, Option<[u32; 3]>); 4] {
    [
        (
            "quintic",
            crate::args::MethodArg::Quintic.method(via),
            Some([1, 2, 3]),
        ),
        ("bspline", Method::BSpline, Some([4, 5, 6])),
        ("bspline-rest", Method::BSplineRest, None),
        ("bspline5", Method::BSpline5, None),
    ]
}

/// The file and title of the chart of derivative `order` of `method`'s fit (`stem` names
/// the method's files): the paper's figure numbers where it has them.
fn chart_names(
    stem: &str,
    method: Method,
    figures: Option<[u32; 3]>,
    order: usize,
) -> (String, String) {
    let (what, _) = plot::quantity(order);
    match (figures, order) {
        (Some(numbers), 0..=2) => (
            format!(
                "fig{}_{stem}_{}.svg",
                numbers[order],
                what.replace(' ', "_")
            ),
            format!(
                "Figure {}: {what} of each joint, {}",
                numbers[order],
                label(method)
            ),
        ),
        _ => (
            format!("{stem}_{}.svg", what.replace(' ', "_")),
            format!("{what} of each joint, {}", label(method)),
        ),
    }
}

/// Runs `loadplan compare`.
pub fn run(args: &Args) -> CliResult {
    let points = args
        .points
        .clone()
        .unwrap_or_else(|| project_file("docs/table1.csv"));
    let limits = args
        .limits
        .clone()
        .unwrap_or_else(|| project_file("docs/table1_limits.toml"));
    let (names, key) = io::read_key_points(&points)?;
    let bounds = bounds_for_columns(&limits, &names)?;
    let ends = EndConditions::default();
    let urdf = args
        .robot
        .clone()
        .unwrap_or_else(|| project_file("robots/loader6/loader6.urdf"));
    let scene_path = args
        .scene
        .clone()
        .unwrap_or_else(|| project_file("docs/loader6_column.toml"));
    let Loaded { robot, scene, .. } = load(&Inputs {
        scene: Some(scene_path.clone()),
        ..Inputs::robot(urdf.clone(), Default::default())
    })?;
    if robot.dof() != names.len() {
        return Err(CliError(format!(
            "{}: {} joint columns, but {} has {} active joints ({}): give --robot for these key points",
            points.display(),
            names.len(),
            urdf.display(),
            robot.dof(),
            robot.active_joint_names().join(", ")
        )));
    }
    let gravity = [0.0, 0.0, -9.81];
    let (dynamics, gravity_root) = effort::dynamics_of(&robot, &scene, gravity);
    let mut report = Report {
        points: points.display().to_string(),
        limits: limits.display().to_string(),
        robot: urdf.display().to_string(),
        scene: scene_path.display().to_string(),
        via_rule: match methods(args.via_rule)[0].1 {
            Method::Quintic(rule) => rule.as_str(),
            _ => unreachable!("the first method is quintic"),
        },
        key_times: key.times().to_vec(),
        methods: BTreeMap::new(),
    };
    let folder = files::OutputFolder::new(&args.out, OUTPUTS)?;
    let mut written = Vec::new();
    let mut write = |name: String, contents: &str| -> Result<(), CliError> {
        folder.write(&name, contents.as_bytes())?;
        written.push(args.out.join(&name));
        Ok(())
    };
    for (stem, method, figures) in methods(args.via_rule) {
        let q = fit(&key, method, &ends, names.clone())
            .map_err(|e| CliError(format!("{}: {e}", points.display())))?;
        write(
            format!("{stem}.csv"),
            &loadplan_output::plan::trajectory_csv(&q, args.dt, None),
        )?;
        for order in 0..4 {
            let (file, title) = chart_names(stem, method, figures, order);
            write(
                file,
                &plot::trajectory_chart(&q, order, &title, args.dt, key.times())?,
            )?;
        }
        let (timing, _, _) = timing_report(&q, &key, method, &ends, &bounds)?;
        let mut torques = effort::Torques::new(&dynamics, gravity_root);
        write(
            format!("{stem}_torque.svg"),
            &plot::torque_chart(
                &format!("joint torques on {}, {}", robot.name(), label(method)),
                &names.iter().map(String::as_str).collect::<Vec<_>>(),
                &q,
                &mut torques,
                args.dt,
            )?,
        )?;
        report.methods.insert(
            stem,
            MethodResult {
                metrics: metrics::measure(&q, Some(&key)),
                timing,
                torques: effort::check(
                    &dynamics,
                    gravity_root,
                    gravity,
                    &q,
                    &effort::sample(&dynamics, gravity_root, &q, effort::Sampling::Pieces),
                ),
            },
        );
    }
    let json = serde_json::to_string_pretty(&report).expect("reports serialize");
    write("metrics.json".into(), &json)?;
    let table = markdown(&report);
    write("comparison.md".into(), &table)?;
    let count = written.len();
    folder.commit()?;
    if args.json {
        print_json(&report);
    } else {
        print!("{table}");
        println!("\nwrote {count} files to {}", display(&args.out));
    }
    Ok(ExitCode::SUCCESS)
}

/// The files `compare` writes into its folder.
const OUTPUTS: &[&str] = &["*.csv", "*.svg", "metrics.json", "comparison.md"];

fn display(p: &Path) -> String {
    p.display().to_string()
}

fn label(method: Method) -> &'static str {
    match method {
        Method::Quintic(_) => "fifth-degree polynomials (Method 1)",
        Method::BSpline => "cubic B-spline (Method 2)",
        Method::BSplineRest => "cubic B-spline at rest at both ends",
        Method::BSpline5 => "degree-5 B-spline",
    }
}

/// The comparison as Markdown: a summary table per method and the per-joint peaks.
fn markdown(r: &Report) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Trajectory comparison\n");
    let _ = writeln!(
        s,
        "Key points: `{}`; quintic via rule: {}; time scaling under `{}`.\n",
        r.points, r.via_rule, r.limits
    );
    let _ = writeln!(
        s,
        "| method | duration (s) | key error (rad) | max jump pos / vel / acc / jerk | accel. at start, end (max, rad/s^2) | peak abs v (rad/s) | peak abs a (rad/s^2) | peak abs j (rad/s^3) | jerk^2 integral | uniform scaling (s) | allocated (s) | optimum of its path (s) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, m) in &r.methods {
        let j = &m.metrics.joints;
        let max = |f: &dyn Fn(&metrics::JointMetrics) -> f64| j.iter().map(f).fold(0.0, f64::max);
        let _ = writeln!(
            s,
            "| {name} | {:.3} | {:.1e} | {:.1e} / {:.1e} / {:.1e} / {:.3} | {:.3}, {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.3} | {:.3} | {:.3} |",
            m.metrics.duration,
            max(&|x| x.key_point_error),
            max(&|x| x.max_jump.position),
            max(&|x| x.max_jump.velocity),
            max(&|x| x.max_jump.acceleration),
            max(&|x| x.max_jump.jerk),
            max(&|x| x.end_accelerations[0].abs()),
            max(&|x| x.end_accelerations[1].abs()),
            max(&|x| x.peak_velocity.value),
            max(&|x| x.peak_acceleration.value),
            max(&|x| x.peak_jerk.value),
            j.iter().map(|x| x.jerk_squared_integral).sum::<f64>(),
            m.timing.uniform.duration,
            m.timing.allocated.duration,
            m.timing.optimal_duration,
        );
    }
    let _ = writeln!(
        s,
        "\nPer joint: peak abs velocity (rad/s), acceleration (rad/s^2), jerk (rad/s^3) and the time of the acceleration peak (s).\n"
    );
    let _ = writeln!(s, "| joint | method | peak v | peak a | at t | peak j |");
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    let joints = r
        .methods
        .values()
        .next()
        .map_or(0, |m| m.metrics.joints.len());
    for k in 0..joints {
        for (name, m) in &r.methods {
            let j = &m.metrics.joints[k];
            let _ = writeln!(
                s,
                "| {} | {name} | {:.3} | {:.3} | {:.3} | {:.3} |",
                j.name,
                j.peak_velocity.value,
                j.peak_acceleration.value,
                j.peak_acceleration.t,
                j.peak_jerk.value
            );
        }
    }
    let _ = writeln!(
        s,
        "\nJoint torques on `{}` carrying `{}` (gravity -9.81 m/s^2 along z), N m: the largest |torque| and the largest step of the torque at an instant, over the joints (peaks sampled at every break and at least {} times per piece, no joint moving more than {} rad between samples, and refined, not exact).\n",
        r.robot,
        r.scene,
        effort::PIECE_INTERVALS,
        effort::SAMPLE_TRAVEL
    );
    let _ = writeln!(
        s,
        "| method | peak torque | joint | largest step | joint | at t (s) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for (name, m) in &r.methods {
        let joints = &m.torques.joints;
        let peak = joints
            .iter()
            .max_by(|a, b| a.peak.total_cmp(&b.peak))
            .expect("joints");
        let step = joints
            .iter()
            .max_by(|a, b| {
                a.largest_step
                    .unwrap_or(0.0)
                    .total_cmp(&b.largest_step.unwrap_or(0.0))
            })
            .expect("joints");
        let _ = writeln!(
            s,
            "| {name} | {:.1} | {} | {:.1} | {} | {:.3} |",
            peak.peak,
            peak.name,
            step.largest_step.unwrap_or(0.0),
            step.name,
            step.step_at.unwrap_or(0.0)
        );
    }
    s
}
