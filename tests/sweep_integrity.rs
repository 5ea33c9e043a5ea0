//! Dataset integrity through the real `barchain sweep` / `merge` binary (issue 9): one writer per
//! output (an OS lock naming the holder's pid), resume identity by the contents of the spec and
//! the case, per-chunk checksums of the partial file, no overwrite of an existing dataset
//! without `--force` and of an input ever, output checks before any computing.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use barchain::sweep::dataset::{lock_path, OutputLock, ABORT_AFTER_CHUNKS_VAR};
use barchain::sweep::manifest::{manifest_path, partial_path, progress_path};
use barchain::sweep::Manifest;

const DESIGNS: usize = 48;

/// The Goland case with a coarse chain (a design takes milliseconds).
fn case_text() -> String {
    let base = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/goland.toml")).expect("goland");
    assert_eq!(base.matches("segments = 200").count(), 1);
    base.replacen("segments = 200", "segments = 16", 1)
}

/// A 48-design grid over EI and GJ (6 × 8) of `case.toml`, SST unsteady, 100 speeds.
const SPEC: &str = "case = \"case.toml\"\naero = \"sst\"\nflow = \"unsteady\"\n\
    speeds = { from = 4.0, to = 400.0, step = 4.0 }\nsampling = \"grid\"\n\
    [[axis]]\nparam = \"structure.EI\"\nfrom = 0.7\nto = 1.3\ncount = 6\nscale = true\n\
    [[axis]]\nparam = \"structure.GJ\"\nfrom = 0.7\nto = 1.3\ncount = 8\nscale = true\n";

/// A folder with `case.toml` and `spec.toml`.
fn sweep_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::write(dir.path().join("case.toml"), case_text()).expect("case");
    std::fs::write(dir.path().join("spec.toml"), SPEC).expect("spec");
    dir
}

fn command(dir: &Path, args: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_barchain"));
    command.args(args).current_dir(dir).env_remove(ABORT_AFTER_CHUNKS_VAR);
    command.env_remove("SLURM_ARRAY_TASK_ID").env_remove("SLURM_ARRAY_TASK_COUNT");
    command
}

fn run(dir: &Path, args: &[&str]) -> Output {
    command(dir, args).output().expect("run barchain")
}

fn sweep(dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["sweep", "spec.toml", "--backend", "cpu", "--quiet", "--out", "out.csv", "--chunk", "4"];
    args.extend_from_slice(extra);
    run(dir, &args)
}

/// Interrupts a sweep of `dir` after `chunks` committed chunks (the kill-simulation hook).
fn interrupted(dir: &Path, chunks: usize) {
    let out = command(dir, &["sweep", "spec.toml", "--backend", "cpu", "--quiet", "--out", "out.csv", "--chunk", "4"])
        .env(ABORT_AFTER_CHUNKS_VAR, chunks.to_string())
        .output()
        .expect("run barchain");
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(dir.join("out.csv.partial").exists());
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Exit code 2 with every needle in the message.
fn refused(out: &Output, needles: &[&str]) -> String {
    let message = stderr(out);
    assert_eq!(out.status.code(), Some(2), "{message}");
    for needle in needles {
        assert!(message.contains(needle), "`{needle}` not in: {message}");
    }
    assert!(!message.contains("panicked"), "{message}");
    message
}

/// The design ids of a dataset, asserting each appears once and the rows parse.
fn design_ids(path: &Path) -> Vec<usize> {
    let mut reader = csv::Reader::from_path(path).expect("dataset");
    let ids: Vec<usize> = reader
        .records()
        .map(|r| r.expect("row")[0].parse().expect("design id"))
        .collect();
    assert_eq!(ids.iter().collect::<BTreeSet<_>>().len(), ids.len(), "duplicated ids in {}", path.display());
    ids
}

#[test]
fn two_concurrent_resumes_one_proceeds_the_other_is_refused_naming_its_pid() {
    let dir = sweep_dir();
    interrupted(dir.path(), 2);
    let partial = std::fs::read(dir.path().join("out.csv.partial")).expect("partial");

    // Held by this process: a writer is refused at once and touches nothing.
    let held = OutputLock::acquire(&dir.path().join("out.csv")).expect("lock");
    let blocked = sweep(dir.path(), &["--resume"]);
    refused(&blocked, &["locked", &format!("pid {}", std::process::id()), "out.csv.lock"]);
    assert_eq!(std::fs::read(dir.path().join("out.csv.partial")).expect("partial"), partial);
    drop(held);
    // A lock file left by a killed run (its pid inside, no lock held) blocks nothing.
    std::fs::write(lock_path(&dir.path().join("out.csv")), "999999\n").expect("stale lock");

    // Two at once: the lock decides; the loser names the winner.
    let spawn = || {
        command(dir.path(), &["sweep", "spec.toml", "--backend", "cpu", "--quiet", "--out", "out.csv", "--chunk", "1", "--resume"])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn")
    };
    let (first, second) = (spawn(), spawn());
    let pids = [first.id(), second.id()];
    let outputs = [first.wait_with_output().expect("wait"), second.wait_with_output().expect("wait")];
    let codes: Vec<_> = outputs.iter().map(|o| o.status.code()).collect();
    let winner = codes.iter().position(|c| *c == Some(0)).unwrap_or_else(|| panic!("no run succeeded: {codes:?}\n{}\n{}", stderr(&outputs[0]), stderr(&outputs[1])));
    let loser = 1 - winner;
    let message = stderr(&outputs[loser]);
    // The loser either met the lock (exit 2, the winner's pid) or came after the winner was
    // done (exit 0, "already complete"): never both writing.
    eprintln!("loser exit {:?}: {message}", codes[loser]);
    match codes[loser] {
        Some(2) => assert!(message.contains(&format!("pid {}", pids[winner])), "{message}"),
        Some(0) => assert!(message.contains("already complete"), "{message}"),
        other => panic!("loser exit {other:?}: {message}"),
    }
    let ids = design_ids(&dir.path().join("out.csv"));
    assert_eq!(ids, (0..DESIGNS).collect::<Vec<_>>());
    assert!(!lock_path(&dir.path().join("out.csv")).exists(), "the lock file is removed at the end");
    let manifest = Manifest::read(&manifest_path(&dir.path().join("out.csv"))).expect("manifest");
    assert_eq!((manifest.counts.designs, manifest.backends.clone()), (DESIGNS, vec!["cpu".to_string()]));
}

#[test]
fn a_resume_after_the_case_file_changed_is_refused() {
    let dir = sweep_dir();
    interrupted(dir.path(), 2);
    std::fs::write(dir.path().join("case.toml"), case_text().replace("density = 1.225", "density = 1.2")).expect("edit");
    refused(&sweep(dir.path(), &["--resume"]), &["resume refused", "case file was edited", "out.csv.partial"]);
    let spec_edit = SPEC.replace("to = 400.0", "to = 396.0");
    std::fs::write(dir.path().join("case.toml"), case_text()).expect("restore");
    std::fs::write(dir.path().join("spec.toml"), spec_edit).expect("edit spec");
    refused(&sweep(dir.path(), &["--resume"]), &["resume refused", "spec file was edited"]);
}

#[test]
fn the_same_content_moved_to_another_folder_resumes_to_the_uninterrupted_bytes() {
    let reference = sweep_dir();
    assert_eq!(sweep(reference.path(), &[]).status.code(), Some(0));
    let dir = sweep_dir();
    interrupted(dir.path(), 3);
    let moved = tempfile::tempdir().expect("tempdir");
    let target = moved.path().join("elsewhere");
    std::fs::rename(dir.path(), &target).expect("move the folder");
    let out = sweep(&target, &["--resume"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(std::fs::read(target.join("out.csv")).ok(), std::fs::read(reference.path().join("out.csv")).ok());
}

/// Interrupts, damages the partial file with `damage`, and expects the resume refused naming
/// chunk `chunk`.
fn damaged_resume_is_refused(damage: impl Fn(&str) -> String, chunk: &str) {
    let dir = sweep_dir();
    interrupted(dir.path(), 3);
    let partial = dir.path().join("out.csv.partial");
    let text = std::fs::read_to_string(&partial).expect("partial");
    let damaged = damage(&text);
    assert_ne!(damaged, text, "the damage must change the file");
    std::fs::write(&partial, damaged).expect("damage");
    refused(&sweep(dir.path(), &["--resume"]), &[chunk, "checksum", "out.csv.partial"]);
}

#[test]
fn a_deleted_line_or_a_flipped_digit_in_the_partial_file_is_refused_naming_the_chunk() {
    // Line 0 is the header; chunk k (1-based) holds lines 4k-3 ..= 4k.
    let lines = |text: &str| text.lines().map(str::to_string).collect::<Vec<_>>();
    damaged_resume_is_refused(
        |text| {
            let mut rows = lines(text);
            rows.remove(6);
            rows.join("\n") + "\n"
        },
        "chunk 2 of 3 (designs 4–7",
    );
    damaged_resume_is_refused(
        |text| {
            let mut rows = lines(text);
            let digit = rows[10].find(|c: char| c.is_ascii_digit() && c != '9').expect("a digit");
            let flipped = ((rows[10].as_bytes()[digit] - b'0' + 1) % 10 + b'0') as char;
            rows[10].replace_range(digit..digit + 1, &flipped.to_string());
            rows.join("\n") + "\n"
        },
        "chunk 3 of 3 (designs 8–11",
    );
    damaged_resume_is_refused(|text| text.replacen("\n0,", "\n1,", 1), "chunk 1 of 3 (designs 0–3");
}

#[test]
fn an_existing_dataset_is_replaced_only_with_force_and_an_input_never() {
    let dir = sweep_dir();
    let out = dir.path().join("out.csv");
    assert_eq!(sweep(dir.path(), &[]).status.code(), Some(0));
    let before = std::fs::read(&out).expect("dataset");

    let again = sweep(dir.path(), &[]);
    refused(&again, &["out.csv", "exists already", "--force"]);
    let resumed = sweep(dir.path(), &["--resume"]);
    assert_eq!(resumed.status.code(), Some(0), "{}", stderr(&resumed));
    assert!(stderr(&resumed).contains("already complete"), "{}", stderr(&resumed));
    assert_eq!(std::fs::read(&out).ok(), Some(before.clone()));
    let forced = sweep(dir.path(), &["--force"]);
    assert_eq!(forced.status.code(), Some(0), "{}", stderr(&forced));
    assert_eq!(std::fs::read(&out).ok(), Some(before));

    std::fs::write(dir.path().join("notes.txt"), "mine").expect("notes");
    refused(&run(dir.path(), &["sweep", "spec.toml", "--backend", "cpu", "--out", "notes.txt"]), &["notes.txt", "exists already"]);
    assert_eq!(std::fs::read_to_string(dir.path().join("notes.txt")).ok().as_deref(), Some("mine"));
    for input in ["spec.toml", "case.toml"] {
        let before = std::fs::read(dir.path().join(input)).expect("input");
        let args = ["sweep", "spec.toml", "--backend", "cpu", "--out", input, "--force"];
        refused(&run(dir.path(), &args), &[input, "is an input of this run"]);
        assert_eq!(std::fs::read(dir.path().join(input)).ok(), Some(before));
    }
    // `--out x.svg`: the plot goes beside it, not over it.
    let svg = run(dir.path(), &["sweep", "spec.toml", "--backend", "cpu", "--quiet", "--out", "data.svg"]);
    assert_eq!(svg.status.code(), Some(0), "{}", stderr(&svg));
    assert_eq!(design_ids(&dir.path().join("data.svg")).len(), DESIGNS);
    assert!(std::fs::read_to_string(dir.path().join("data.svg.plot.svg")).expect("plot").contains("<svg"));
}

#[test]
fn a_bad_output_location_is_refused_before_anything_is_computed_or_created() {
    let dir = sweep_dir();
    std::fs::create_dir(dir.path().join("folder")).expect("folder");
    refused(&run(dir.path(), &["sweep", "spec.toml", "--out", "folder"]), &["folder", "is a folder"]);
    refused(&run(dir.path(), &["sweep", "spec.toml", "--out", "missing/out.csv"]), &["missing", "does not exist"]);
    let created: Vec<PathBuf> = std::fs::read_dir(dir.path()).expect("list").map(|e| e.expect("entry").path()).collect();
    assert_eq!(created.len(), 3, "only case.toml, spec.toml and folder/: {created:?}");
}

#[test]
fn a_config_error_leaves_no_partial_files_behind() {
    let dir = sweep_dir();
    std::fs::write(dir.path().join("case.toml"), case_text().replace("edge_velocity_factor = 1.088 ", "")).expect("case");
    std::fs::write(dir.path().join("spec.toml"), SPEC.replace("aero = \"sst\"", "aero = \"tst\"")).expect("spec");
    let out = dir.path().join("out.csv");
    refused(&sweep(dir.path(), &[]), &["edge_velocity_factor"]);
    for leftover in [partial_path(&out), progress_path(&out), lock_path(&out), out.clone()] {
        assert!(!leftover.exists(), "{} left behind", leftover.display());
    }
}

#[test]
fn an_axis_value_that_makes_an_invalid_design_names_the_spec_line_and_axis() {
    let dir = sweep_dir();
    let spec = SPEC.replace("param = \"structure.GJ\"\nfrom = 0.7", "param = \"structure.GJ\"\nfrom = -0.7");
    std::fs::write(dir.path().join("spec.toml"), spec).expect("spec");
    refused(&sweep(dir.path(), &[]), &["spec.toml:13", "axis[1]", "structure.GJ = -", "must be a finite number > 0"]);
    assert!(!dir.path().join("out.csv.partial").exists());
}

#[test]
fn an_empty_shard_publishes_an_empty_dataset_and_plot() {
    let dir = sweep_dir();
    let spec = SPEC.replace("count = 6", "count = 1").replace("count = 8", "count = 3").replace("from = 0.7\nto = 1.3\ncount = 1", "values = [1.0]");
    std::fs::write(dir.path().join("spec.toml"), spec).expect("spec");
    let out = sweep(dir.path(), &["--shard", "3/4"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(design_ids(&dir.path().join("out.csv")).is_empty());
    assert!(dir.path().join("out.svg").exists());
}

#[test]
fn merge_refuses_a_missing_shard_unless_allowed_and_prints_a_summary() {
    let dir = sweep_dir();
    for index in [0, 2] {
        let shard = format!("{index}/3");
        let out = format!("part{index}.csv");
        let done = run(dir.path(), &["sweep", "spec.toml", "--backend", "cpu", "--quiet", "--out", &out, "--shard", &shard]);
        assert_eq!(done.status.code(), Some(0), "{}", stderr(&done));
    }
    let strict = run(dir.path(), &["merge", "part0.csv", "part2.csv", "--out", "all.csv"]);
    refused(&strict, &["16 of the sweep's 48 designs", "1-46 step 3", "--allow-missing"]);
    assert!(!dir.path().join("all.csv").exists());
    let allowed = run(dir.path(), &["merge", "part0.csv", "part2.csv", "--out", "all.csv", "--allow-missing"]);
    assert_eq!(allowed.status.code(), Some(0), "{}", stderr(&allowed));
    let summary = String::from_utf8_lossy(&allowed.stdout);
    let first = summary.lines().next().unwrap_or_default();
    assert_eq!(first, "all.csv: 32 rows of 48 designs from 2 parts (backends cpu); 16 designs missing: 1-46 step 3; plot all.svg");
    assert!(summary.contains("manifest all.csv.manifest.json"), "{summary}");
    refused(&run(dir.path(), &["merge", "part0.csv", "part2.csv", "--out", "part0.csv", "--allow-missing", "--force"]), &["is an input of this run"]);
}

/// The 2-design spec with GJ set to `gj` (an axis line) and EI at its case value.
fn gj_spec(gj: &str) -> String {
    SPEC.replace("from = 0.7\nto = 1.3\ncount = 6", "values = [1.0]").replace("from = 0.7\nto = 1.3\ncount = 8\nscale = true", gj)
}

#[test]
fn an_unscaled_axis_far_below_the_case_value_warns_on_stderr_and_in_the_manifest() {
    // Goland's GJ is 987 600 N·m²; absolute values of 5 000–8 000 N·m² are < 1/100 of it.
    let dir = sweep_dir();
    std::fs::write(dir.path().join("spec.toml"), gj_spec("values = [5000.0, 8000.0]")).expect("spec");
    let out = sweep(dir.path(), &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let message = stderr(&out);
    for needle in ["warning: ", "spec.toml line 11", "axis[1]", "structure.GJ", "8e-3 times its case value 987600", "add scale = true"] {
        assert!(message.contains(needle), "`{needle}` not in: {message}");
    }
    let manifest = Manifest::read(&manifest_path(&dir.path().join("out.csv"))).expect("manifest");
    assert_eq!(manifest.warnings.len(), 1, "{:?}", manifest.warnings);
    assert!(message.contains(&manifest.warnings[0]), "{message}");
}

#[test]
fn a_scaled_axis_or_absolute_values_near_the_case_value_draw_no_warning() {
    let dir = sweep_dir();
    for (k, gj) in ["values = [0.9, 1.1]\nscale = true", "values = [9.0e5, 1.1e6]", "values = [1.0e3, 1.0e6]"].into_iter().enumerate() {
        std::fs::write(dir.path().join("spec.toml"), gj_spec(gj)).expect("spec");
        let out_name = format!("out{k}.csv");
        let out = run(dir.path(), &["sweep", "spec.toml", "--backend", "cpu", "--quiet", "--out", &out_name, "--no-plot"]);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        assert!(!stderr(&out).contains("warning"), "{gj}: {}", stderr(&out));
        let manifest = Manifest::read(&manifest_path(&dir.path().join(&out_name))).expect("manifest");
        assert!(manifest.warnings.is_empty(), "{gj}: {:?}", manifest.warnings);
    }
}

#[test]
fn an_unscaled_axis_warns_beyond_a_factor_of_100_either_way_and_not_within_it() {
    let dir = sweep_dir();
    let base: barchain::sweep::BaseValues = [("structure.EI", 9_772_200.0), ("structure.GJ", 987_600.0)].into_iter().collect();
    // Above: 1.0e8 is 101 times GJ (warns), 9.8e7 is 99 times (does not).
    for (gj, warns) in [("values = [1.0e8]", true), ("values = [9.8e7]", false), ("from = 1.0e8\nto = 2.0e8\ncount = 2", true), ("values = [1.0e4]", false)] {
        std::fs::write(dir.path().join("spec.toml"), gj_spec(gj)).expect("spec");
        let spec = barchain::sweep::SweepSpec::load(&dir.path().join("spec.toml")).expect("spec");
        let warnings = spec.unscaled_axis_warnings(&base);
        assert_eq!(warnings.len(), usize::from(warns), "{gj}: {warnings:?}");
    }
}
