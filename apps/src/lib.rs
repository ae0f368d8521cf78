//! The `baxter-grasp` program as a library: [`run_cli`] is the whole command line, and
//! [`inputs`] parses the files it reads, so that fuzz targets and tests reach exactly the code
//! the program runs.
//!
//! Exit codes: 0 success, 1 a robot or runtime fault, 2 bad input (the message names the
//! problem), 3 no feasible result (for example no feasible grasp).

mod cli;
mod error;
pub mod inputs;
mod locate_cube;
mod pick;

use clap::{Parser, Subcommand};
use error::AppError;

/// `--fingers`, the finger sets `plan` and `pick` model (also the ROS stand-in's).
pub use cli::plan::Fingers;

/// Plan, score, locate and pick two-finger grasps with a Baxter robot.
#[derive(Debug, Parser)]
#[command(
    name = "baxter-grasp",
    version,
    about,
    after_help = "Every subcommand takes --quiet (no summary, no progress bars) and --json FILE|- \
(machine-readable result; `-` is standard output, the summary then goes to stderr); those that \
draw random numbers take --seed (default 0), those that read a mesh take --scale (default 1) \
and, where mass matters, --mass (kg, default 0.25).\n\nExit codes:\n  0  success\n  1  a robot \
or runtime fault (a lost ROS connection, an e-stop, a file that cannot be written)\n  2  bad \
input: a flag, a file or its contents; the message names it and says what was expected\n  3  \
no feasible result: no collision-free grasp, no cube in the image, an object not placed"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Locate a coloured cube on the table from one camera image, in world coordinates.
    LocateCube(locate_cube::Args),
    /// Plan two-finger grasps on a mesh: sample, rank, collision-check (or `--profile course`).
    Plan(cli::plan::Args),
    /// Score given contact pairs on a mesh under every metric.
    Score(cli::score::Args),
    /// Physics trials (grasp-sim) of the grasps `plan --json` wrote: success rates with Wilson intervals.
    Simulate(cli::simulate::Args),
    /// The course experiment: plan with every metric and compare their rankings.
    Compare(cli::compare::Args),
    /// Judge every metric by physics: candidates across the score range, scored and simulated.
    Evaluate(cli::evaluate::Args),
    /// Find the object, choose a grasp the arm can execute, and pick and place it (simulated by default).
    Pick(Box<cli::pick::Args>),
    /// The whole system with no files and no robot: a pawn and a cube, located, planned, picked and placed in simulation.
    Demo(cli::demo::Args),
    /// One shard of a grasp dataset: planned grasps and candidates with every metric, as Parquet.
    Batch(cli::batch::Args),
    /// Seeded random test objects (unions of convex pieces) as OBJ files and a batch manifest.
    GenerateObjects(cli::generate::Args),
}

fn run(cli: Cli) -> Result<(), AppError> {
    match cli.command {
        Command::LocateCube(args) => locate_cube::run(args),
        Command::Plan(args) => cli::plan::run(args),
        Command::Score(args) => cli::score::run(args),
        Command::Simulate(args) => cli::simulate::run(args),
        Command::Compare(args) => cli::compare::run(args),
        Command::Evaluate(args) => cli::evaluate::run(args),
        Command::Pick(args) => cli::pick::run(*args),
        Command::Demo(args) => cli::demo::run(args),
        Command::Batch(args) => cli::batch::run(args),
        Command::GenerateObjects(args) => cli::generate::run(args),
    }
}

/// Parses `args` (the program name first, as [`std::env::args_os`] gives them), runs the
/// subcommand and returns the process exit code; errors are printed to stderr.
pub fn run_cli<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            // clap's own help/version output is a success; every parse failure is bad input.
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    match run(cli) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    /// clap checks a command's definition (duplicate flags among flattened groups, bad
    /// defaults) only in debug builds; CI tests the release build, so ask for it here.
    #[test]
    fn the_command_line_is_well_formed() {
        super::Cli::command().debug_assert();
    }
}
