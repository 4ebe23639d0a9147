//! (being written)

use std::process::ExitCode;

/// Arguments.
#[derive(clap::Args, Debug)]
pub struct ErrorSurfaceArgs {}

/// Run the command.
pub fn run(_args: &ErrorSurfaceArgs) -> ExitCode {
    ExitCode::from(1)
}
