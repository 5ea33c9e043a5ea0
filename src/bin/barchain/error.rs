//! The command line's one error type and the one place that decides exit codes: 2 for bad
//! input (a case, a spec, a flag, an output location), 1 for an analysis or a run that fails,
//! 0 for a `--resume` of a finished dataset.

use barchain::sweep::SweepError;
use barchain::Error;

/// Anything a command can fail with.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Flags that do not go together, or a value only the command line checks.
    #[error("{0}")]
    Usage(String),
    /// An analysis failed or refused its input.
    #[error(transparent)]
    Analysis(#[from] Error),
    /// A sweep, its dataset or a merge failed or refused its input.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// Several errors of one file (`check`), one a line.
    #[error("{}", .0.iter().map(|e| e.to_string().trim_end().to_owned()).collect::<Vec<_>>().join("\nerror: "))]
    Several(Vec<CliError>),
}

impl From<barchain::case::CaseError> for CliError {
    fn from(e: barchain::case::CaseError) -> CliError {
        CliError::Analysis(e.into())
    }
}

/// The exit code of a failed command.
pub fn exit_code(error: &CliError) -> u8 {
    let bad_input = match error {
        CliError::Usage(_) => true,
        CliError::Analysis(e) => e.is_bad_input(),
        CliError::Sweep(SweepError::AlreadyComplete { .. }) => return 0,
        CliError::Sweep(e) => e.is_bad_input(),
        CliError::Several(errors) => return errors.first().map_or(2, exit_code),
    };
    if bad_input {
        2
    } else {
        1
    }
}

/// An output file that could not be written, naming it.
pub fn output_error(path: &std::path::Path) -> impl Fn(String) -> CliError + '_ {
    move |e| CliError::Analysis(Error::Output(format!("{}: {e}", path.display())))
}
