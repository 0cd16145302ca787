//! How the project's command-line programs end: an error is one line on
//! stderr (`error: ` and its chain of causes) and a failing exit status,
//! never a panic or a backtrace.

use std::process::ExitCode;

/// The exit status of a program whose work returned `result`, printing
/// the error, with its causes, if there is one.
pub fn report(result: anyhow::Result<()>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
