//! `baxter-grasp`: the command-line front end that composes the workspace's crates (see
//! `baxter-grasp --help` for the subcommands and the exit codes).

fn main() {
    std::process::exit(baxter_grasp::run_cli(std::env::args_os()));
}
