//! The application's error type and its mapping to process exit codes.

use std::fmt;

/// What went wrong, classified by the exit code scripts can rely on.
#[derive(Debug)]
pub enum AppError {
    /// Bad input: a flag, a file or its contents is wrong. Exit code 2.
    BadInput(String),
    /// The inputs were fine but no feasible result exists (for example no feasible grasp). Exit code 3.
    NoFeasible(String),
    /// Anything else (I/O failure writing output, a driver fault). Exit code 1.
    Failure(String),
}

impl AppError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            AppError::BadInput(_) => 2,
            AppError::NoFeasible(_) => 3,
            AppError::Failure(_) => 1,
        }
    }
}

impl fmt::Display for AppError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AppError::BadInput(m) => write!(f, "bad input: {m}"),
            AppError::NoFeasible(m) => write!(f, "no feasible result: {m}"),
            AppError::Failure(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for AppError {}
