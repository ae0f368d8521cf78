//! The grasp subcommands `plan`, `score` and `compare`, and what they share: mesh loading,
//! the contact-model flags, JSON output and progress bars.

pub mod batch;
pub mod choices;
pub mod compare;
pub mod demo;
pub mod evaluate;
pub mod generate;
pub mod json;
pub mod pick;
pub mod plan;
pub mod progress;
pub mod score;
pub mod simulate;
pub mod svg;

use std::io::Write;
use std::path::PathBuf;

use mesh_sampling::{LoadOptions, MeshSurface, RepairOptions};

use crate::error::AppError;
use grasp_planner::RhoChoice;

/// `--rho auto` or a length (m).
pub fn parse_rho(s: &str) -> Result<RhoChoice, String> {
    if s.eq_ignore_ascii_case("auto") {
        return Ok(RhoChoice::Auto);
    }
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(RhoChoice::Value(v)),
        _ => Err(format!(
            "expected `auto` or a positive, finite length in metres, got {s:?}"
        )),
    }
}

/// Object mass (kg) wherever a command takes `--mass`: the course lab's 0.25 kg.
pub const DEFAULT_MASS: f64 = 0.25;

/// The object and contact-model flags every grasp command takes.
#[derive(Debug, Clone, clap::Args)]
pub struct ModelArgs {
    /// The object mesh (.obj or .stl), in its own frame O with z up; the table is at its lowest z.
    #[arg(long)]
    pub mesh: PathBuf,
    /// Unit scale applied to the file's coordinates (0.0254 for inches, 0.001 for millimetres).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub scale: f64,
    /// Coulomb friction coefficient.
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub mu: f64,
    /// Torsional (soft-finger) friction coefficient (m).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub gamma: f64,
    /// Facets of the friction pyramid.
    #[arg(long, default_value_t = 8)]
    pub facets: usize,
    /// Object mass (kg), for the gravity metric.
    #[arg(long, default_value_t = DEFAULT_MASS, allow_negative_numbers = true)]
    pub mass: f64,
    /// Wrench-space characteristic length: `auto` (largest distance from the centre of mass
    /// to the surface) or a length in metres.
    #[arg(long, default_value = "auto", value_parser = parse_rho, allow_negative_numbers = true)]
    pub rho: RhoChoice,
    /// Seed of every random choice (same seed, same output).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// Output flags.
#[derive(Debug, Clone, clap::Args)]
pub struct OutputArgs {
    /// Write the machine-readable result as JSON to this file, or to standard output with `-`.
    #[arg(long)]
    pub json: Option<String>,
    /// No summary and no progress bars (for scripts).
    #[arg(long)]
    pub quiet: bool,
    /// Leave `timing_ms` out of the JSON, so that runs with the same seed are byte-identical.
    #[arg(long)]
    pub no_timing: bool,
}

impl OutputArgs {
    /// Prints the human summary (to stderr when the JSON goes to stdout), unless quiet.
    pub fn summary(&self, text: &str) {
        if self.quiet {
            return;
        }
        if self.json.as_deref() == Some("-") {
            eprint!("{text}");
        } else {
            print!("{text}");
        }
    }

    /// Writes `value` as pretty JSON where `--json` says.
    ///
    /// # Errors
    /// [`AppError::Failure`] when the file cannot be written.
    pub fn write_json<T: serde::Serialize>(&self, value: &T) -> Result<(), AppError> {
        let Some(dest) = &self.json else {
            return Ok(());
        };
        let mut text = serde_json::to_string_pretty(value)
            .map_err(|e| AppError::Failure(format!("cannot serialise the result: {e}")))?;
        text.push('\n');
        if dest == "-" {
            let mut out = std::io::stdout().lock();
            out.write_all(text.as_bytes())
                .and_then(|()| out.flush())
                .map_err(|e| AppError::Failure(format!("cannot write JSON to stdout: {e}")))
        } else {
            std::fs::write(dest, text)
                .map_err(|e| AppError::Failure(format!("cannot write JSON to {dest}: {e}")))
        }
    }
}

/// Loads and repairs the mesh named by `--mesh` at `--scale`.
///
/// # Errors
/// [`AppError::BadInput`] naming the file and what is wrong with it.
pub fn load_mesh(args: &ModelArgs) -> Result<MeshSurface, AppError> {
    let options = LoadOptions::new().with_scale(args.scale);
    MeshSurface::load(&args.mesh, &options, &RepairOptions::default())
        .map_err(|e| AppError::BadInput(format!("--mesh {}: {e}", args.mesh.display())))
}
