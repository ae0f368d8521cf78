//! `baxter-grasp`: the command-line front end that composes the workspace's crates.
//!
//! Exit codes: 0 success, 2 bad input (the message names the problem), 3 no feasible result
//! (for example no feasible grasp), 1 any other failure.

mod cli;
mod error;
mod locate_cube;
mod pick;
mod planner;

use clap::{Parser, Subcommand};
use error::AppError;

/// Plan, score, locate and pick two-finger grasps with a Baxter robot.
#[derive(Debug, Parser)]
#[command(name = "baxter-grasp", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Locate a coloured cube on the table from one camera image, in world coordinates.
    LocateCube(locate_cube::Args),
    /// Plan two-finger grasps on a mesh: sample, score, rank and collision-check (the course planner).
    Plan(cli::plan::Args),
    /// Score given contact pairs on a mesh under every metric.
    Score(cli::score::Args),
    /// Physics trials (grasp-sim) of the grasps `plan --json` wrote: success rates with Wilson intervals.
    Simulate(cli::simulate::Args),
    /// The course experiment: plan with every metric and compare their rankings.
    Compare(cli::compare::Args),
    /// Find the object, choose a grasp the arm can execute, and pick and place it (simulated by default).
    Pick(Box<cli::pick::Args>),
    /// The whole system with no files and no robot: a pawn and a cube, located, planned, picked and placed in simulation.
    Demo(cli::demo::Args),
}

fn run(cli: Cli) -> Result<(), AppError> {
    match cli.command {
        Command::LocateCube(args) => locate_cube::run(args),
        Command::Plan(args) => cli::plan::run(args),
        Command::Score(args) => cli::score::run(args),
        Command::Simulate(args) => cli::simulate::run(args),
        Command::Compare(args) => cli::compare::run(args),
        Command::Pick(args) => cli::pick::run(*args),
        Command::Demo(args) => cli::demo::run(args),
    }
}

fn main() {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // clap's own help/version output is a success; every parse failure is bad input.
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            std::process::exit(code);
        }
    };
    if let Err(e) = run(cli) {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
