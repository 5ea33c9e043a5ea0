//! `barchain check`: validates a case file (with its overrides) or a sweep spec (told apart by
//! its keys: a spec names a `case`) without analysing it, and reports every error of the file
//! it can find at once, not just the first.

use crate::args::CaseArgs;
use crate::error::CliError;
use barchain::case::{Case, CaseError};
use barchain::sweep::engine::design_case;
use barchain::sweep::{Designs, SweepError, SweepSpec};
use std::fmt::Display;
use std::path::Path;

/// At most this many errors of one file are reported.
const MAX_ERRORS: usize = 20;

/// `barchain check`.
pub fn run(args: CaseArgs) -> Result<(), CliError> {
    let path = args.case.clone();
    let text = std::fs::read_to_string(&path).map_err(|source| CaseError::Io { file: path.clone(), source })?;
    if is_sweep_spec(&text) {
        if args.has_overrides() {
            return Err(CliError::Usage(format!("{}: --set, --segments and --modes apply to a case file, not to a sweep spec", path.display())));
        }
        return check_spec(&path, &text);
    }
    every_error(&text, |t| Case::parse(t, &path).map(drop), case_error_line)?;
    let case = args.load()?;
    println!("{}: ok ({})", path.display(), case.name);
    Ok(())
}

/// A sweep spec names its `case`; a case file has none.
fn is_sweep_spec(text: &str) -> bool {
    text.parse::<toml::Table>().is_ok_and(|table| table.contains_key("case"))
}

/// The spec, the case it names, its fields and every one of its designs.
fn check_spec(path: &Path, text: &str) -> Result<(), CliError> {
    every_error(text, |t| SweepSpec::parse(t, path).map(drop), spec_error_line)?;
    let spec = SweepSpec::parse(text, path)?;
    let case_text = std::fs::read_to_string(spec.case_path()).map_err(|source| CaseError::Io { file: spec.case_path().to_owned(), source })?;
    every_error(&case_text, |t| Case::parse(t, spec.case_path()).map(drop), case_error_line)?;
    let case = Case::parse(&case_text, spec.case_path())?;
    let base = spec.validate_fields(|field| case.get(field).map_err(|e| e.to_string()))?;
    let designs = Designs::new(&spec, &base)?;
    barchain::gradient::Parameter::parse_names(spec.gradients(), &case)?;
    if let Some(refusal) = designs.invalid_design(&spec, |i| design_case(&case, &designs, i).map(drop)) {
        return Err(refusal.into());
    }
    println!(
        "{}: ok (sweep spec: {} designs of {} ({}), {} speeds)",
        path.display(),
        designs.len(),
        case.name,
        spec.case_path().display(),
        spec.speeds().count()
    );
    Ok(())
}

/// Every error `parse` finds in `text`, up to [`MAX_ERRORS`]: after an error that names its line,
/// that line is commented out and the text parsed again, so that an unknown field or a bad
/// value does not hide the next one. Stops at an error with no line, on a table header or on a
/// value that spans lines, or at a missing field that commenting out caused (that one is not reported).
fn every_error<E: Display>(text: &str, parse: impl Fn(&str) -> Result<(), E>, line_of: impl Fn(&E) -> Option<usize>) -> Result<(), CliError>
where
    CliError: From<E>,
{
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let mut commented_keys: Vec<String> = Vec::new();
    let mut errors: Vec<CliError> = Vec::new();
    while errors.len() < MAX_ERRORS {
        let Err(error) = parse(&lines.join("\n")) else { break };
        let message = error.to_string();
        if commented_keys.iter().any(|key| reports_missing(&message, key)) {
            break;
        }
        // Only a whole `key = value` line is commented out: the rest of a value that spans
        // lines would read as an error of its own, and the keys of a table header left out
        // would land in the table above it.
        let whole_entry = |l: &usize| {
            let entry = lines[l - 1].trim_start();
            !entry.starts_with('#') && !entry.starts_with('[') && entry.parse::<toml::Table>().is_ok()
        };
        let line = line_of(&error).filter(|l| (1..=lines.len()).contains(l) && whole_entry(l));
        errors.push(error.into());
        let Some(line) = line else { break };
        let entry = &mut lines[line - 1];
        commented_keys.push(entry.split('=').next().unwrap_or("").trim().trim_matches('"').to_owned());
        *entry = format!("# {entry}");
    }
    match errors.len() {
        0 => Ok(()),
        1 => Err(errors.remove(0)),
        _ => Err(CliError::Several(errors)),
    }
}

/// Whether `message` says that field `key` is missing (`missing field `x_cg``, or
/// `field `structure.x_cg` = missing`).
fn reports_missing(message: &str, key: &str) -> bool {
    message.contains("missing") && (message.contains(&format!("`{key}`")) || message.contains(&format!(".{key}`")))
}

/// The 1-based line of a case error, when it names one.
fn case_error_line(error: &CaseError) -> Option<usize> {
    match error {
        CaseError::Parse { message, .. } => toml_line(message),
        CaseError::Invalid { line, .. } => *line,
        _ => None,
    }
}

/// The 1-based line of a spec error, when it names one.
fn spec_error_line(error: &SweepError) -> Option<usize> {
    match error {
        SweepError::Parse { message, .. } => toml_line(message),
        SweepError::Invalid { line, .. } => Some(*line),
        _ => None,
    }
}

/// The line of a toml parse error, from its message (`TOML parse error at line 5, column 1`).
fn toml_line(message: &str) -> Option<usize> {
    let rest = message.split("at line ").nth(1)?;
    rest.split(|c: char| !c.is_ascii_digit()).next()?.parse().ok()
}
