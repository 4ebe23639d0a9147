//! (being written)

use std::process::ExitCode;

/// Arguments.
#[derive(clap::Args, Debug)]
pub struct SuiteArgs {}

/// Run the command.
pub fn run(_args: &SuiteArgs) -> ExitCode {
    ExitCode::from(1)
}
