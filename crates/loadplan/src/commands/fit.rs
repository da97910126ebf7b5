//! `loadplan fit`: a trajectory through key points, sampled to CSV, with metrics and
//! exact limit checks.

use super::print_json;
use crate::args::{MethodArg, ViaRuleArg, bounds_for_columns};
use crate::error::{CliError, CliResult};
use crate::io;
use loadplan_output::files;
use loadplan_trajectory::timing::{self, AllocationOptions};
use loadplan_trajectory::{
    EndConditions, JointBounds, KeyPoints, LimitReport, Method, Trajectory, fit, limits, metrics,
};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

/// Fit a trajectory through key points (CSV `t,NAME1,NAME2,...`; seconds, rad) and write
/// its samples (CSV `t,NAME.pos,NAME.vel,NAME.acc,NAME.jerk,...`).
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Interpolation method
    #[arg(long, value_enum, default_value_t = MethodArg::Bspline)]
    pub method: MethodArg,
    /// Via velocities and accelerations of the quintic method
    #[arg(long, value_enum, default_value_t = ViaRuleArg::MeanSlope)]
    pub via_rule: ViaRuleArg,
    /// Key points: CSV with header t,NAME1,NAME2,... and one row per key point
    #[arg(long, value_name = "FILE.csv")]
    pub points: PathBuf,
    /// Sample step of the output, seconds
    #[arg(long, default_value_t = 0.004, value_name = "S", value_parser = crate::args::positive_seconds)]
    pub dt: f64,
    /// Output CSV of samples
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,
    /// Limits file (TOML with `[defaults]` and `[joints.NAME]` tables, or MoveIt YAML) by column name:
    /// adds the exact peak ratios and the time-scaled durations
    #[arg(long, value_name = "FILE")]
    pub limits: Option<PathBuf>,
    /// Which timing to write when limits are given: the key times as given, uniform time
    /// scaling, or per-segment allocation
    #[arg(long, value_enum, default_value_t = Retime::None)]
    pub retime: Retime,
    /// Also save the exact trajectory (piecewise polynomial) as JSON
    #[arg(long, value_name = "FILE.json")]
    pub trajectory: Option<PathBuf>,
    /// Velocity at the first key point, one per joint (default rest)
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub start_velocity: Option<String>,
    /// Velocity at the last key point, one per joint (default rest)
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub end_velocity: Option<String>,
    /// Print the metrics (and limit results) as JSON
    #[arg(long)]
    pub json: bool,
}

/// Which timing `fit` writes.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Retime {
    /// The key times as given
    None,
    /// The same curve uniformly slowed (or sped up) to just meet the tightest limit
    Uniform,
    /// Per-segment durations chosen to shorten the motion within every limit
    Allocate,
}

/// Timing results of a fit under limits.
#[derive(Serialize)]
pub struct TimingReport {
    /// Exact peaks and ratios of the trajectory at the given key times.
    pub as_given: LimitReport,
    /// Uniform scaling: the factor and the duration it gives, seconds.
    pub uniform: Scaled,
    /// Per-segment allocation: duration and key times, seconds.
    pub allocated: Allocated,
    /// The time-optimal duration of the allocated trajectory's own path under the
    /// velocity and acceleration limits (TOPP-RA on 4000 steps), seconds.
    pub optimal_duration: f64,
    /// Allocated duration / optimal duration.
    pub allocated_to_optimal: f64,
}

/// A uniformly scaled duration.
#[derive(Serialize)]
pub struct Scaled {
    /// New duration / old duration.
    pub scale: f64,
    /// Duration, seconds.
    pub duration: f64,
}

/// An allocated timing.
#[derive(Serialize)]
pub struct Allocated {
    /// Duration, seconds.
    pub duration: f64,
    /// Times of the key points, seconds.
    pub key_times: Vec<f64>,
    /// Fits made by the search.
    pub evaluations: usize,
}

/// Uniform scaling, allocation and the optimum for `q`, the fit of `key` with `method`.
pub fn timing_report(
    q: &Trajectory,
    key: &KeyPoints,
    method: Method,
    ends: &EndConditions,
    bounds: &[JointBounds],
) -> Result<(TimingReport, Trajectory, Trajectory), CliError> {
    let names = q.joint_names();
    let as_given = limits::check(q, bounds, 1e-9);
    let (uniform, k) = timing::uniform_scale(q, bounds);
    let allocation = timing::allocate(
        key,
        method,
        ends,
        names,
        bounds,
        AllocationOptions::default(),
    )?;
    let optimal_duration = timing::optimal_duration(&allocation.trajectory, bounds, 4000);
    let report = TimingReport {
        as_given,
        uniform: Scaled {
            scale: k,
            duration: uniform.duration(),
        },
        allocated: Allocated {
            duration: allocation.trajectory.duration(),
            key_times: allocation.key_times.clone(),
            evaluations: allocation.evaluations,
        },
        optimal_duration,
        allocated_to_optimal: allocation.trajectory.duration() / optimal_duration,
    };
    Ok((report, uniform, allocation.trajectory))
}

#[derive(Serialize)]
struct Output {
    points: String,
    key_points: usize,
    method: &'static str,
    via_rule: Option<&'static str>,
    written: String,
    written_timing: &'static str,
    metrics: metrics::Metrics,
    #[serde(skip_serializing_if = "Option::is_none")]
    limits: Option<TimingReport>,
}

/// Runs `loadplan fit`.
pub fn run(args: &Args) -> CliResult {
    let (names, key) = io::read_key_points(&args.points)?;
    let ends = EndConditions {
        start_velocity: args
            .start_velocity
            .as_deref()
            .map(|v| io::parse_numbers(v, "--start-velocity"))
            .transpose()?,
        end_velocity: args
            .end_velocity
            .as_deref()
            .map(|v| io::parse_numbers(v, "--end-velocity"))
            .transpose()?,
        ..EndConditions::default()
    };
    let method = args.method.method(args.via_rule);
    let fitted = fit(&key, method, &ends, names.clone())
        .map_err(|e| CliError(format!("{}: {e}", args.points.display())))?;
    let (timing, written, written_timing) = match &args.limits {
        None => {
            if args.retime != Retime::None {
                return Err(CliError("--retime needs --limits".into()));
            }
            (None, fitted.clone(), "as given")
        }
        Some(path) => {
            let bounds = bounds_for_columns(path, &names)?;
            let (report, uniform, allocated) =
                timing_report(&fitted, &key, method, &ends, &bounds)?;
            let (written, label) = match args.retime {
                Retime::None => (fitted.clone(), "as given"),
                Retime::Uniform => (uniform, "uniform"),
                Retime::Allocate => (allocated, "allocated"),
            };
            (Some(report), written, label)
        }
    };
    let mut files = vec![(
        args.out.clone(),
        loadplan_output::plan::trajectory_csv(&written, args.dt, None).into_bytes(),
    )];
    if let Some(path) = &args.trajectory {
        files.push((path.clone(), written.to_json().into_bytes()));
    }
    files::write_files(&files)?;
    let metrics = metrics::measure(&fitted, Some(&key));
    let out = Output {
        points: args.points.display().to_string(),
        key_points: key.len(),
        method: method.name(),
        via_rule: match method {
            Method::Quintic(rule) => Some(rule.as_str()),
            _ => None,
        },
        written: args.out.display().to_string(),
        written_timing,
        metrics,
        limits: timing,
    };
    if args.json {
        print_json(&out);
    } else {
        print_summary(&out, &written);
    }
    Ok(ExitCode::SUCCESS)
}

fn print_summary(out: &Output, written: &Trajectory) {
    println!(
        "{} through {} key points of {} joints: {:.4} s, written to {} ({} timing, {:.4} s)",
        out.method,
        out.key_points,
        written.dof(),
        out.metrics.duration,
        out.written,
        out.written_timing,
        written.duration()
    );
    println!("  joint          peak |v|     peak |a|     peak |j|   key error");
    for j in &out.metrics.joints {
        println!(
            "  {:<12} {:>10.4} {:>12.4} {:>12.4} {:>11.2e}",
            j.name,
            j.peak_velocity.value,
            j.peak_acceleration.value,
            j.peak_jerk.value,
            j.key_point_error
        );
    }
    if let Some(t) = &out.limits {
        println!(
            "  limits: {} at the given times; uniform scaling x{:.4} -> {:.4} s; allocated {:.4} s ({:.3} x the {:.4} s optimum of its path)",
            if t.as_given.within {
                "within"
            } else {
                "exceeded"
            },
            t.uniform.scale,
            t.uniform.duration,
            t.allocated.duration,
            t.allocated_to_optimal,
            t.optimal_duration
        );
    }
}
