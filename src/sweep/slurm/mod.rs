//! A sweep as SLURM jobs: the batch scripts of `barchain sweep SPEC --slurm N` and their
//! submission through `sbatch`.
//!
//! The plan is an array job of N tasks, task I running shard `I/N` of the sweep with `--resume`
//! into `OUT.part-I-of-N`, and a merge job that depends on it (`--dependency=afterok`) and joins
//! the parts into `OUT`. The scripts go to `OUT.slurm/` (`sweep.sbatch`, `merge.sbatch`, and the
//! job logs in `logs/`); they are written to be read and submitted by hand as well.
//!
//! Faults: every task is idempotent (it resumes from its committed chunks, and a task whose part
//! is complete succeeds at once), `--requeue` lets SLURM requeue a task after a node failure,
//! and near its time limit SLURM signals the script (`--signal=B:USR1@120`), which requeues its
//! own task. A task that fails or is cancelled leaves the merge job pending for ever (afterok);
//! the merge script also refuses while any part is missing.

use std::path::{Path, PathBuf};
use std::process::Command;

mod scripts;

use super::setting_error;
use super::manifest::io;
use super::SweepError;

/// Options that the generated scripts set themselves, refused in `--slurm-opt`.
const OWN_OPTIONS: [&str; 6] = [
    "array",
    "dependency",
    "output",
    "error",
    "open-mode",
    "parsable",
];

/// The `--slurm-opt KEY=VALUE` settings: sbatch long options (`time=02:00:00`,
/// `partition=short`, `account=proj`, `mem=2G`, a bare `KEY` for a flag) and `throttle=K`, at most
/// K array tasks running at once (the array's `%K`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SlurmOptions {
    sbatch: Vec<(String, Option<String>)>,
    throttle: Option<usize>,
}

impl SlurmOptions {
    /// Parses `KEY=VALUE` (or `KEY`) settings; a later setting of a key replaces an earlier one.
    pub fn parse(settings: &[String]) -> Result<SlurmOptions, SweepError> {
        let mut options = SlurmOptions::default();
        for setting in settings {
            let refuse = |allowed: &str| setting_error("--slurm-opt", setting, allowed);
            let (key, value) = match setting.split_once('=') {
                Some((key, value)) => (key.trim_start_matches('-'), Some(value.to_string())),
                None => (setting.trim_start_matches('-'), None),
            };
            let well_formed = key.starts_with(|c: char| c.is_ascii_lowercase())
                && key
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-');
            if !well_formed {
                return Err(refuse("expected KEY=VALUE with KEY an sbatch long option (e.g. time=02:00:00, partition=short) or throttle=K"));
            }
            if value.as_deref().is_some_and(|v| v.contains(['\n', '\r'])) {
                return Err(refuse("the value must be on one line"));
            }
            if OWN_OPTIONS.contains(&key) {
                return Err(refuse(&format!("barchain sets --{key} itself (allowed: any other sbatch option, or throttle=K)")));
            }
            if key == "throttle" {
                let k = value
                    .as_deref()
                    .and_then(|v| v.parse::<usize>().ok())
                    .filter(|&k| k > 0);
                options.throttle = Some(k.ok_or_else(|| {
                    refuse("throttle=K needs a whole number K ≥ 1 (tasks running at once)")
                })?);
            } else {
                options.sbatch.retain(|(k, _)| k != key);
                options.sbatch.push((key.to_string(), value));
            }
        }
        Ok(options)
    }

    fn value(&self, key: &str) -> Option<&str> {
        self.sbatch
            .iter()
            .find(|(k, _)| k == key)
            .and_then(|(_, v)| v.as_deref())
    }
}

/// Everything the scripts need; paths absolute, so the jobs run from any folder.
#[derive(Debug, Clone)]
pub struct SlurmPlan {
    /// The barchain binary the jobs run.
    pub barchain: PathBuf,
    /// The sweep spec.
    pub spec: PathBuf,
    /// The merged dataset.
    pub out: PathBuf,
    /// Array tasks (shards), ≥ 1.
    pub tasks: usize,
    /// Further `barchain sweep` arguments for every task (`--backend cpu`, `--chunk 64` …).
    pub sweep_args: Vec<String>,
    /// The `--slurm-opt` settings.
    pub options: SlurmOptions,
}

/// Where [`SlurmPlan::write`] put the scripts.
#[derive(Debug, Clone, PartialEq)]
pub struct Scripts {
    /// The array job script.
    pub array: PathBuf,
    /// The merge job script.
    pub merge: PathBuf,
    /// The folder of the job logs.
    pub logs: PathBuf,
}

/// The job ids [`submit`] got from sbatch.
#[derive(Debug, Clone, PartialEq)]
pub struct Submitted {
    /// The array job.
    pub array: String,
    /// The merge job.
    pub merge: String,
}

impl SlurmPlan {
    /// The part task `index` writes: `OUT.part-I-of-N`.
    pub fn part(&self, index: usize) -> PathBuf {
        let mut name = self.out.clone().into_os_string();
        name.push(format!(".part-{index}-of-{}", self.tasks));
        PathBuf::from(name)
    }

    /// The folder of the scripts and logs: `OUT.slurm`.
    pub fn folder(&self) -> PathBuf {
        let mut name = self.out.clone().into_os_string();
        name.push(".slurm");
        PathBuf::from(name)
    }

    /// Writes both scripts (executable) and creates the log folder. A script already there is
    /// kept when it is identical (a rerun of the same plan) and refused otherwise: a script a user
    /// edited is never overwritten.
    pub fn write(&self) -> Result<Scripts, SweepError> {
        let folder = self.folder();
        let logs = folder.join("logs");
        if logs.to_string_lossy().contains(char::is_whitespace) {
            return Err(setting_error("--out", &self.out.to_string_lossy(), "the SLURM log paths (#SBATCH --output) cannot contain spaces: choose an --out without them"));
        }
        std::fs::create_dir_all(&logs).map_err(io(&logs, "create the folder"))?;
        let scripts = Scripts {
            array: folder.join("sweep.sbatch"),
            merge: folder.join("merge.sbatch"),
            logs,
        };
        for (path, text) in [
            (&scripts.array, self.array_script()),
            (&scripts.merge, self.merge_script()),
        ] {
            write_script(path, &text)?;
        }
        Ok(scripts)
    }
}

fn write_script(path: &Path, text: &str) -> Result<(), SweepError> {
    match std::fs::read_to_string(path) {
        Ok(existing) if existing == text => return Ok(()),
        Ok(_) => return Err(SweepError::Dataset {
            path: path.to_path_buf(),
            message: "exists and differs from the script this plan needs: move it away (or choose another --out) to write a new one".into(),
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(io(path, "read")(e)),
    }
    std::fs::write(path, text).map_err(io(path, "write"))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755))
            .map_err(io(path, "make executable"))?;
    }
    Ok(())
}

/// Submits the array job, then the merge job with `--dependency=afterok` on it; returns the
/// job ids.
pub fn submit(scripts: &Scripts) -> Result<Submitted, SweepError> {
    let array = sbatch(&scripts.array, &[], "")?;
    let dependency = format!("--dependency=afterok:{array}");
    let by_hand = format!(
        " (array job {array} is submitted: run `sbatch {dependency} {}` once this is fixed)",
        scripts.merge.display()
    );
    let merge = sbatch(&scripts.merge, &[dependency], &by_hand)?;
    Ok(Submitted { array, merge })
}

/// Runs `sbatch --parsable [ARGS] SCRIPT` and returns the job id it prints (`ID` or `ID;CLUSTER`);
/// `context` is appended to a failure's message.
fn sbatch(script: &Path, args: &[String], context: &str) -> Result<String, SweepError> {
    let output = Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .arg(script)
        .output()
        .map_err(|e| {
            let why = format!(
                "sbatch could not be started ({e}): is SLURM installed and on PATH?{context}"
            );
            io(script, "submit")(std::io::Error::other(why))
        })?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    let id = stdout
        .trim()
        .split(';')
        .next()
        .unwrap_or_default()
        .to_string();
    if !output.status.success() || id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        let why = format!(
            "sbatch {}: {}{}{context}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim(),
            stdout.trim()
        );
        return Err(io(script, "submit")(std::io::Error::other(why)));
    }
    Ok(id)
}

/// `text` as one shell word: as is when it is plainly safe, else in single quotes.
fn quote(text: &str) -> String {
    let safe = !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-+:=,@%".contains(c));
    if safe {
        text.to_string()
    } else {
        format!("'{}'", text.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::scripts::tests::plan;
    use super::*;

    #[test]
    fn bad_slurm_options_are_refused_with_what_is_allowed() {
        for bad in [
            "array=0-9",
            "dependency=afterok:1",
            "output=x",
            "throttle=0",
            "throttle=two",
            "Time=1",
            "=3",
            "time=1\n#SBATCH --x",
        ] {
            match SlurmOptions::parse(&[bad.to_string()]) {
                Err(SweepError::Setting {
                    source_name, value, ..
                }) => assert_eq!((source_name.as_str(), value.as_str()), ("--slurm-opt", bad)),
                other => panic!("{bad:?} gave {other:?}"),
            }
        }
        let later_wins = SlurmOptions::parse(&["time=1".into(), "--time=2".into()]).expect("parse");
        assert_eq!(later_wins.value("time"), Some("2"));
    }

    #[test]
    fn words_are_quoted_only_when_needed() {
        assert_eq!(quote("/a/b-c_d.csv"), "/a/b-c_d.csv");
        assert_eq!(quote("it's here"), "'it'\\''s here'");
        assert_eq!(quote(""), "''");
    }

    #[test]
    fn an_edited_script_is_never_overwritten() {
        let dir = tempfile::tempdir().expect("tempdir");
        let mut plan = plan(&[]);
        plan.out = dir.path().join("out.csv");
        let scripts = plan.write().expect("first write");
        assert_eq!(plan.write().expect("same plan again"), scripts);
        assert!(scripts.logs.is_dir());
        std::fs::write(&scripts.merge, "#!/bin/bash\n# edited\n").expect("edit");
        assert!(
            matches!(plan.write(), Err(SweepError::Dataset { path, .. }) if path == scripts.merge)
        );
        assert_eq!(
            std::fs::read_to_string(&scripts.merge).expect("read"),
            "#!/bin/bash\n# edited\n"
        );
    }
}
