//! `loadplan xacro`: a xacro description expanded to URDF, as ROS's `xacro` prints it.

use crate::args::xacro_arg;
use crate::error::CliResult;
use std::path::PathBuf;
use std::process::ExitCode;

/// Print the URDF that a xacro file expands to (the arguments as NAME:=VALUE, packages
/// for $(find) from --package-path and ROS_PACKAGE_PATH)
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The xacro file
    pub file: PathBuf,
    /// Arguments of the description, NAME:=VALUE
    #[arg(value_name = "NAME:=VALUE", value_parser = xacro_arg)]
    pub args: Vec<(String, String)>,
    /// Folder searched for packages ($(find NAME), package://NAME/...) (repeatable;
    /// searched before ROS_PACKAGE_PATH)
    #[arg(long = "package-path", value_name = "DIR")]
    pub package_paths: Vec<PathBuf>,
}

/// Runs `loadplan xacro`.
pub fn run(args: &Args) -> CliResult {
    let package_paths =
        loadplan_robot::geometry::package_search_paths(args.package_paths.iter().cloned());
    let text = loadplan_robot::xacro::expand(&args.file, &args.args, &package_paths)?;
    print!("{text}");
    Ok(ExitCode::SUCCESS)
}
