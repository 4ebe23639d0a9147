//! (being written)

use std::process::ExitCode;

/// Arguments.
#[derive(clap::Args, Debug)]
pub struct LocateArgs {}

/// Run the command.
pub fn locate(_args: &LocateArgs) -> ExitCode {
    ExitCode::from(1)
}
