//! `loadplan xacro`: a xacro description expanded to URDF, as ROS's `xacro` prints it.

use crate::args::xacro_arg;
use crate::error::{CliError, CliResult};
use loadplan_output::files;
use std::path::PathBuf;
use std::process::ExitCode;

/// Print the URDF that a xacro file expands to (the arguments as NAME:=VALUE, packages
/// for $(find) from --package-path and ROS_PACKAGE_PATH); xacro's warnings and messages
/// go to standard error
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
    /// Write the URDF to FILE instead of standard output (its folder is created; nothing
    /// is written when the expansion fails)
    #[arg(
        short = 'o',
        long = "out",
        visible_alias = "output",
        value_name = "FILE"
    )]
    pub out: Option<PathBuf>,
    /// Resolve relative paths (the xacro file, and `$(cwd)`) from DIR instead of the
    /// working folder, as xacro's --root-dir does (--out stays relative to the working
    /// folder)
    #[arg(long = "root-dir", value_name = "DIR")]
    pub root_dir: Option<PathBuf>,
}

/// Runs `loadplan xacro`.
pub fn run(args: &Args) -> CliResult {
    // Paths given on the command line stay relative to the working folder, whatever
    // --root-dir says; only the xacro file and `$(cwd)` follow it.
    let here = std::env::current_dir()
        .map_err(|e| CliError(format!("the working folder cannot be read: {e}")))?;
    let package_paths = loadplan_robot::geometry::package_search_paths(
        args.package_paths.iter().map(|p| here.join(p)),
    );
    let out = args.out.as_ref().map(|o| here.join(o));
    if let Some(root) = &args.root_dir {
        // The process works from DIR, so that `$(cwd)` is DIR, as in xacro.
        std::env::set_current_dir(root)
            .map_err(|e| CliError(format!("--root-dir {}: {e}", root.display())))?;
    }
    // Errors as xacro prints them: the message first, then where (file and line, the
    // macro calls and includes that led there).
    let expansion =
        loadplan_robot::xacro::expand(&args.file, &args.args, &package_paths).map_err(|e| {
            let chain: String = e.chain.iter().map(|c| format!("\n  {c}")).collect();
            CliError(format!("{}\n  at {}{chain}", e.message, e.at))
        })?;
    for warning in &expansion.warnings {
        eprintln!("{warning}");
    }
    match &out {
        Some(path) => {
            if let Some(folder) = path.parent().filter(|f| !f.as_os_str().is_empty()) {
                std::fs::create_dir_all(folder).map_err(|e| {
                    CliError(format!(
                        "{}: cannot create the folder: {e}",
                        folder.display()
                    ))
                })?;
            }
            files::write_atomic(path, expansion.urdf.as_bytes())?;
        }
        None => print!("{}", expansion.urdf),
    }
    Ok(ExitCode::SUCCESS)
}
