//! `loadplan fk`: forward kinematics of one joint vector or a file of them.

use super::{PoseJson, print_json};
use crate::args::{RobotOptions, check_joint_vector, load};
use crate::error::{CliError, CliResult};
use crate::io;
use loadplan_robot::{FkWorkspace, Robot};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

/// Forward kinematics: the pose of the tip in the base frame, and of every link in the
/// root frame, for a joint vector (radians, metres for prismatic joints).
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub file: crate::args::RobotFile,
    /// One value per active joint, in chain order: "q1,q2,..."
    #[arg(
        long,
        value_name = "Q",
        allow_hyphen_values = true,
        required_unless_present = "joints_file",
        conflicts_with = "joints_file"
    )]
    pub joints: Option<String>,
    /// CSV of joint vectors, one a row (an optional header names the joints, in any
    /// order); prints JSON Lines, one object a row
    #[arg(long, value_name = "FILE.csv")]
    pub joints_file: Option<PathBuf>,
    #[command(flatten)]
    pub robot: RobotOptions,
    /// Print JSON instead of text
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct FkJson<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    index: Option<usize>,
    tip: &'a str,
    base: &'a str,
    joints: &'a [f64],
    position: [f64; 3],
    quaternion: [f64; 4],
    links: BTreeMap<&'a str, PoseJson>,
}

fn solve<'a>(
    robot: &'a Robot,
    ws: &mut FkWorkspace,
    q: &'a [f64],
    index: Option<usize>,
) -> FkJson<'a> {
    robot.forward(q, ws);
    let tip = PoseJson::from(&robot.tip_pose(ws));
    let links = robot
        .links()
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.as_str(), PoseJson::from(ws.link_pose(i))))
        .collect();
    let chain = robot.chain();
    FkJson {
        index,
        tip: &robot.links()[chain.tip].name,
        base: &robot.links()[chain.base].name,
        joints: q,
        position: tip.position,
        quaternion: tip.quaternion,
        links,
    }
}

/// Reads joint vectors from a CSV file, reordering columns by a header when present.
pub fn read_joint_rows(robot: &Robot, path: &std::path::Path) -> Result<Vec<Vec<f64>>, CliError> {
    let table = loadplan_planner::inputs::read_number_table(path)?;
    let names = robot.active_joint_names();
    let order: Vec<usize> = match &table.header {
        None => (0..names.len()).collect(),
        Some(header) => {
            if let Some(unknown) = header.iter().find(|h| !names.contains(&h.as_str())) {
                return Err(CliError(format!(
                    "{}: column '{unknown}' is not an active joint ({})",
                    path.display(),
                    names.join(", ")
                )));
            }
            names
                .iter()
                .map(|n| {
                    header.iter().position(|h| h == n).ok_or_else(|| {
                        CliError(format!(
                            "{}: the header has no column for joint '{n}'",
                            path.display()
                        ))
                    })
                })
                .collect::<Result<_, _>>()?
        }
    };
    table
        .rows
        .iter()
        .map(|(line, row)| {
            if row.len() != names.len() {
                return Err(CliError(format!(
                    "{}:{line}: {} values for {} joints ({})",
                    path.display(),
                    row.len(),
                    names.len(),
                    names.join(", ")
                )));
            }
            Ok(order.iter().map(|&c| row[c]).collect())
        })
        .collect()
}

/// Runs `loadplan fk`.
pub fn run(args: &Args) -> CliResult {
    let urdf = args.file.path();
    let robot = load(&args.robot.inputs(urdf.clone()))?.robot;
    let mut ws = robot.workspace();
    if let Some(path) = &args.joints_file {
        let rows = read_joint_rows(&robot, path)?;
        for (i, q) in rows.iter().enumerate() {
            check_joint_vector(&robot, q, &format!("{} row {}", path.display(), i + 1))?;
        }
        for (i, q) in rows.iter().enumerate() {
            let out = solve(&robot, &mut ws, q, Some(i));
            println!(
                "{}",
                serde_json::to_string(&out).expect("output types serialize")
            );
        }
        return Ok(ExitCode::SUCCESS);
    }
    let q = io::parse_numbers(args.joints.as_deref().unwrap_or_default(), "--joints")?;
    check_joint_vector(&robot, &q, "--joints")?;
    let out = solve(&robot, &mut ws, &q, None);
    if args.json {
        print_json(&out);
    } else {
        let rpy = robot.tip_pose(&ws).rotation.euler_angles();
        println!("{} in {}:", out.tip, out.base);
        println!(
            "  position   [{:.6}, {:.6}, {:.6}] m",
            out.position[0], out.position[1], out.position[2]
        );
        println!(
            "  quaternion [{:.9}, {:.9}, {:.9}, {:.9}] (x, y, z, w)",
            out.quaternion[0], out.quaternion[1], out.quaternion[2], out.quaternion[3]
        );
        println!(
            "  rpy        [{:.9}, {:.9}, {:.9}] rad",
            rpy.0, rpy.1, rpy.2
        );
    }
    Ok(ExitCode::SUCCESS)
}
