//! `loadplan srdf`: the `<disable_collisions>` pairs of a robot, found by sampling as
//! MoveIt's Setup Assistant finds them, or an audit of an SRDF's pairs.

use crate::args::{RobotFile, RobotOptions, load};
use crate::error::{CliError, CliResult};
use loadplan_collision::read_disabled_pairs;
use loadplan_output::files;
use loadplan_planner::self_pairs::{self, SampleOptions};
use std::path::PathBuf;
use std::process::ExitCode;

/// Write an SRDF whose <disable_collisions> pairs are the robot's adjacent links and the
/// link pairs always or never in contact over seeded random configurations within the
/// limits (Adjacent, Always, Never, as MoveIt names them); pairs in contact at the
/// default pose but not always stay enabled, with a note. With --audit, check an SRDF's
/// disabled pairs against the samples instead: exit 1 when one is in contact in a sample
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub file: RobotFile,
    /// Random configurations to sample
    #[arg(long, default_value_t = SampleOptions::default().samples, value_name = "N",
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub samples: usize,
    /// Seed of the sampling (the same seed gives the same pairs on any machine)
    #[arg(long, default_value_t = SampleOptions::default().seed, value_name = "N")]
    pub seed: u64,
    /// Write the SRDF here instead of printing it
    #[arg(long, value_name = "FILE", conflicts_with = "audit")]
    pub out: Option<PathBuf>,
    /// Audit this SRDF: list its disabled pairs that are in contact in a sample, with the
    /// configuration
    #[arg(long, value_name = "FILE")]
    pub audit: Option<PathBuf>,
    #[command(flatten)]
    pub robot: RobotOptions,
}

/// Runs `loadplan srdf`.
pub fn run(args: &Args) -> CliResult {
    let urdf = args.file.path();
    let robot = load(&args.robot.inputs(urdf.clone()))?.robot;
    let options = SampleOptions {
        samples: args.samples,
        seed: args.seed,
    };
    let bad = |e: String| CliError(format!("{}: {e}", urdf.display()));
    if let Some(srdf) = &args.audit {
        let disabled = read_disabled_pairs(srdf)?;
        let findings = self_pairs::audit(&robot, &disabled, options).map_err(bad)?;
        for f in &findings {
            let q: Vec<String> = f.q.iter().map(|v| format!("{v:.6}")).collect();
            println!(
                "{}:{}: {} / {} ({}) are in contact ({:.4} m) at {}",
                srdf.display(),
                f.pair.line,
                f.pair.link1,
                f.pair.link2,
                if f.pair.reason.is_empty() {
                    "no reason given"
                } else {
                    &f.pair.reason
                },
                f.distance,
                q.join(",")
            );
        }
        println!(
            "{} of {} disabled pairs are in contact in {} samples (seed {})",
            findings.len(),
            disabled.len(),
            args.samples,
            args.seed
        );
        return Ok(if findings.is_empty() {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(1)
        });
    }
    let found = self_pairs::find(&robot, options).map_err(bad)?;
    for pair in &found.default_contacts {
        eprintln!(
            "note: {} / {} are in contact at the default pose but not in every sample: left enabled (disabling them could hide a real collision)",
            pair[0], pair[1]
        );
    }
    let text = self_pairs::srdf_text(robot.name(), &found);
    match &args.out {
        Some(path) => {
            files::write_atomic(path, text.as_bytes())?;
            eprintln!(
                "{}: {} pairs disabled, {} left enabled that collide in some of {} samples",
                path.display(),
                found.disabled.len(),
                found.sometimes + found.default_contacts.len(),
                found.samples
            );
        }
        None => print!("{text}"),
    }
    Ok(ExitCode::SUCCESS)
}
