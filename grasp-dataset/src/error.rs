//! What can go wrong in a batch: bad input (named), or files that cannot be read or written.

use std::path::PathBuf;

use thiserror::Error;

/// A batch error. Per-object failures (a broken mesh, no feasible grasp) are not errors: they
/// are the object's status in the shard manifest ([`crate::ObjectStatus`]).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum DatasetError {
    /// A parameter out of its range.
    #[error("{field} must be {expected}, got {got}")]
    Invalid {
        /// The parameter.
        field: &'static str,
        /// What it must be.
        expected: &'static str,
        /// What it was.
        got: String,
    },
    /// A line of an object manifest that is not an object.
    #[error("manifest {path} line {line}: {message}")]
    Manifest {
        /// The manifest file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A file or folder that cannot be read or written.
    #[error("cannot {action} {path}: {source}")]
    Io {
        /// `read`, `write`, `rename`, `create` or `list`.
        action: &'static str,
        /// The path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The Parquet writer refused the rows or the file.
    #[error("parquet {path}: {message}")]
    Parquet {
        /// The file being written.
        path: PathBuf,
        /// The writer's message.
        message: String,
    },
    /// A planner configuration the planner refuses (checked once for the whole batch).
    #[error("planner configuration: {0}")]
    Plan(#[from] grasp_planner::PlanError),
    /// A simulation protocol grasp-sim refuses (checked once for the whole batch).
    #[error("simulation protocol: {0}")]
    Sim(#[from] grasp_sim::SimError),
}

impl DatasetError {
    /// Whether the error is the caller's input (a parameter, an object list or folder that
    /// cannot be read) rather than the machine (files that cannot be written).
    pub fn is_bad_input(&self) -> bool {
        match self {
            Self::Io { action, .. } => matches!(*action, "read" | "list"),
            Self::Parquet { .. } => false,
            _ => true,
        }
    }
}
