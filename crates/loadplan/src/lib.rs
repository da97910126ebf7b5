//! # loadplan (the command-line tool)
//!
//! Plans and proves the motions of industrial loading arms. This crate only wires the
//! library crates together: it parses arguments, reads and writes files (atomically)
//! and prints; the binary `loadplan` calls [`main`]. Exit codes: 0 success, 1 a plan or
//! check failed (an unreachable pose, a collision), 2 bad input.
//!
//! ```text
//! loadplan plan scenes/loading_task.toml --out out/plan      # plan, certify, write files
//! loadplan check --robot arm.urdf --scene cell.toml --trajectory out/plan/trajectory.json
//! loadplan ik --robot arm.urdf --pose 0.8,0,0.6,0,1,0,0 --all
//! ```
//!
//! The modules are public so that the fuzz targets (`fuzz/`) and the tests that replay
//! their corpora reach the same parsers the commands use ([`fuzz`]).

pub mod args;
pub mod commands;
pub mod error;
pub mod fuzz;
pub mod io;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Plans and proves the motions of industrial loading arms.
///
/// Units are metres, radians and seconds everywhere. Exit codes: 0 success, 1 a plan or
/// check failed, 2 bad input.
#[derive(Parser, Debug)]
#[command(name = "loadplan", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    Plan(commands::plan::PlanArgs),
    Regress(commands::plan::RegressArgs),
    Inspect(commands::inspect::Args),
    Fk(commands::fk::Args),
    Ik(commands::ik::Args),
    Check(commands::check::CheckArgs),
    Clearance(commands::check::ClearanceArgs),
    Fit(commands::fit::Args),
    Compare(commands::compare::Args),
    Dynamics(commands::dynamics::Args),
    View(commands::view::ViewArgs),
    Xacro(commands::xacro::Args),
    Srdf(commands::srdf::Args),
}

/// Parses the command line, runs the command, prints an error (`error: ...`) when the
/// input was bad, and returns the exit code.
pub fn main() -> ExitCode {
    loadplan_robot::geometry::quiet_mesh_reader_panics();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Plan(a) => commands::plan::run_plan(&a),
        Command::Regress(a) => commands::plan::run_regress(&a),
        Command::Inspect(a) => commands::inspect::run(&a),
        Command::Fk(a) => commands::fk::run(&a),
        Command::Ik(a) => commands::ik::run(&a),
        Command::Check(a) => commands::check::run_check(&a),
        Command::Clearance(a) => commands::check::run_clearance(&a),
        Command::Fit(a) => commands::fit::run(&a),
        Command::Compare(a) => commands::compare::run(&a),
        Command::Dynamics(a) => commands::dynamics::run(&a),
        Command::View(a) => commands::view::run_view(&a),
        Command::Xacro(a) => commands::xacro::run(&a),
        Command::Srdf(a) => commands::srdf::run(&a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    }
}
