//! `loadplan view`: a 3D page of any trajectory.

use super::check::WorldArgs;
use crate::error::CliResult;
use loadplan_collision::CheckOptions;
use loadplan_output::{files, view};
use loadplan_robot::Isometry;
use std::path::PathBuf;
use std::process::ExitCode;

/// Write a 3D view of a trajectory: one HTML page, opened from disk with no network, that
/// plays the robot's motion in its scene with the certified clearance, the nearest pair
/// and any collision interval in red. Exit 1 when the trajectory collides (the page is
/// written all the same).
#[derive(clap::Args, Debug)]
pub struct ViewArgs {
    #[command(flatten)]
    pub world: WorldArgs,
    /// The trajectory: JSON from `plan` or `fit --trajectory` (exact), or CSV as for
    /// `check`
    #[arg(long, value_name = "FILE")]
    pub trajectory: PathBuf,
    /// The page to write
    #[arg(long, default_value = "view.html", value_name = "FILE")]
    pub out: PathBuf,
}

/// Runs `loadplan view`.
pub fn run_view(args: &ViewArgs) -> CliResult {
    let (loaded, trajectory) = args.world.load_with(&args.trajectory)?;
    let world = loaded.world()?;
    let (robot, scene) = (&loaded.robot, &loaded.scene);
    let report = world.check(
        &trajectory,
        &CheckOptions::default(),
        &mut world.workspace(),
    );
    let title = format!(
        "{} in {}: {}",
        robot.name(),
        scene.name,
        args.trajectory
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
    );
    let keys = [
        ("start".to_string(), trajectory.start()),
        ("end".to_string(), trajectory.end()),
    ];
    let page = view::page(&view::ViewInput {
        title: &title,
        world: &world,
        scene,
        trajectory: &trajectory,
        tool: Isometry::identity(),
        keys: &keys,
        check: &report,
    });
    for note in &page.notes {
        eprintln!("note: {note}");
    }
    files::write_atomic(&args.out, page.html.as_bytes())?;
    let verdict = if !report.min_measured.is_finite() {
        "no pair to check".to_string()
    } else if report.clear {
        format!(
            "certified clear, every pair at least {:.4} m apart",
            report.min_clearance
        )
    } else {
        format!(
            "{} collision interval(s), shown in red",
            report.collisions.len()
        )
    };
    println!(
        "{}: {:.2} MB, {:.3} s of motion; {verdict}",
        args.out.display(),
        page.html.len() as f64 / 1e6,
        trajectory.duration()
    );
    Ok(if report.clear {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
