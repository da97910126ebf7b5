//! `loadplan check` and `loadplan clearance`: a robot in a scene, over a trajectory or at
//! one configuration.

use super::print_json;
use crate::args::{RobotOptions, check_joint_vector, load};
use crate::error::{CliError, CliResult};
use crate::io;
use loadplan_collision::CheckOptions;
use loadplan_output::json::{CheckJson, ClearanceJson};
use loadplan_planner::inputs::{Inputs, Loaded};
use loadplan_trajectory::Trajectory;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The robot and scene arguments shared by `check` and `clearance`.
#[derive(clap::Args, Debug)]
pub struct WorldArgs {
    /// The robot's URDF file
    #[arg(long = "robot", value_name = "URDF")]
    pub urdf: PathBuf,
    /// The scene: TOML or JSON (see docs/files.md), a MoveIt .scene file, or a MoveIt
    /// PlanningScene message as .yaml
    #[arg(long, value_name = "SCENE")]
    pub scene: PathBuf,
    /// SRDF whose <disable_collisions> pairs are allowed
    #[arg(long, value_name = "FILE")]
    pub srdf: Option<PathBuf>,
    /// Safety margin, metres [default: the scene's, 0 for .scene and .yaml files]
    #[arg(long, value_name = "M", allow_hyphen_values = true, value_parser = crate::args::non_negative_metres)]
    pub margin: Option<f64>,
    #[command(flatten)]
    pub robot: RobotOptions,
}

impl WorldArgs {
    /// What to load: the robot, the scene (with `--margin` in place of its margin) and the
    /// SRDF.
    pub fn inputs(&self) -> Inputs {
        Inputs {
            scene: Some(self.scene.clone()),
            srdf: self.srdf.clone(),
            margin: self.margin,
            ..self.robot.inputs(self.urdf.clone())
        }
    }

    /// Loads the robot, the scene and the SRDF, and the trajectory at `trajectory`.
    pub fn load_with(&self, trajectory: &Path) -> Result<(Loaded, Trajectory), CliError> {
        let mut loaded = load(&Inputs {
            trajectory: Some(trajectory.to_path_buf()),
            ..self.inputs()
        })?;
        let trajectory = loaded
            .trajectory
            .take()
            .expect("a trajectory was named, so one was read");
        Ok((loaded, trajectory))
    }
}

/// Check a trajectory for collisions at every instant (certified), or at samples.
#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    #[command(flatten)]
    pub world: WorldArgs,
    /// The trajectory: JSON from `fit --trajectory` or `plan` (exact), or CSV with a `t`
    /// column and one column per joint named NAME or NAME.pos (straight segments between
    /// rows; other columns ignored)
    #[arg(long, value_name = "FILE")]
    pub trajectory: PathBuf,
    /// Instead of the certified check, sample every S seconds as sampling checkers do
    #[arg(long, value_name = "S", value_parser = crate::args::positive_seconds)]
    pub sampled: Option<f64>,
    /// Print JSON instead of text
    #[arg(long)]
    pub json: bool,
}

fn pair_text(pair: &[String; 2]) -> String {
    format!("{} / {}", pair[0], pair[1])
}

/// Runs `loadplan check`.
pub fn run_check(args: &CheckArgs) -> CliResult {
    let (loaded, trajectory) = args.world.load_with(&args.trajectory)?;
    let world = loaded.world()?;
    let mut ws = world.workspace();
    let report = match args.sampled {
        Some(step) => world.check_sampled(&trajectory, step, &mut ws),
        None => world.check(&trajectory, &CheckOptions::default(), &mut ws),
    };
    if args.json {
        print_json(&CheckJson {
            report: &report,
            trajectory: args.trajectory.display().to_string(),
            duration: trajectory.duration(),
            allowed_pairs: world.allowed_pairs(),
        });
    } else {
        let how = if report.certified {
            "certified"
        } else {
            "sampled"
        };
        if report.clear {
            println!(
                "clear ({how}): {} over {:.3} s; the nearest pair was {} at t = {:.3} s ({:.4} m); margin {} m; {} pairs, {} distance queries",
                if report.certified {
                    format!(
                        "every pair stays at least {:.4} m apart",
                        report.min_clearance
                    )
                } else {
                    format!("no sample closer than {:.4} m", report.min_clearance)
                },
                trajectory.duration(),
                pair_text(&report.pair),
                report.at_time,
                report.min_measured,
                report.margin,
                report.pairs_checked,
                report.distance_queries
            );
        } else {
            println!(
                "collision ({how}){}:",
                if report.start_in_collision {
                    ", already at the start"
                } else {
                    ""
                }
            );
            for c in &report.collisions {
                println!(
                    "  {:.4} s .. {:.4} s  {}  (closest {:.4} m at t = {:.4} s; margin {} m)",
                    c.t_start,
                    c.t_end,
                    pair_text(&c.pair),
                    c.min_distance,
                    c.at_time,
                    report.margin
                );
            }
        }
        println!(
            "{} pairs allowed (adjacent, rigid, SRDF, attached, scene; --json lists them)",
            world.allowed_pairs().len()
        );
    }
    Ok(if report.clear {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// Clearance of the robot in a scene at one configuration.
#[derive(clap::Args, Debug)]
pub struct ClearanceArgs {
    #[command(flatten)]
    pub world: WorldArgs,
    /// One value per active joint: "q1,q2,..."
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    pub joints: String,
    /// Also measure every pair whose boxes are within this of the nearest, metres
    #[arg(long, default_value_t = 0.1, value_name = "M", value_parser = crate::args::non_negative_metres)]
    pub band: f64,
    /// Print JSON instead of text
    #[arg(long)]
    pub json: bool,
}

/// Runs `loadplan clearance`.
pub fn run_clearance(args: &ClearanceArgs) -> CliResult {
    let loaded = load(&args.world.inputs())?;
    let q = io::parse_numbers(&args.joints, "--joints")?;
    check_joint_vector(&loaded.robot, &q, "--joints")?;
    let world = loaded.world()?;
    let mut ws = world.workspace();
    let report = world.clearance(&q, args.band, &mut ws);
    if args.json {
        print_json(&ClearanceJson {
            report: &report,
            joints: &q,
            allowed_pairs: world.allowed_pairs(),
        });
    } else {
        match &report.nearest {
            Some(n) => println!(
                "{}: nearest pair {} at {:.6} m (margin {} m)",
                if report.clear { "clear" } else { "collision" },
                pair_text(&n.pair),
                n.distance,
                report.margin
            ),
            None => println!("no pairs to check"),
        }
        for c in &report.colliding {
            println!(
                "  within the margin: {} at {:.6} m",
                pair_text(&c.pair),
                c.distance
            );
        }
        println!(
            "{} pairs checked ({} culled by their bounding boxes), {} distance queries",
            report.pairs_checked, report.pairs_culled, report.distance_queries
        );
    }
    Ok(if report.clear {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
