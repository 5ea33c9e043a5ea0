//! Property-based hostile input (issue 9): mutated shipped case files, `--set` values and sweep
//! specs run through the real `barchain` binary (`check`, `flutter --json`, `modes --json`,
//! `sweep`), each under a wall-clock limit. Asserted for every input: no panic, no abort or
//! signal, exit code 0, 1 or 2 only, done within [`LIMIT`], and at exit 0 no non-finite number
//! in the output (a `null` only where the contract allows one, every CSV number finite).
//!
//! `BARCHAIN_FUZZ_CASES=N` sets the inputs per property (default 24, a few seconds on the
//! 2-core CI machine); `tests/fuzz/mutate.sh` runs longer random campaigns outside the suite.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use serde_json::Value;

/// The most one command may take before it counts as a hang.
const LIMIT: Duration = Duration::from_secs(20);

fn cases_per_property() -> u32 {
    std::env::var("BARCHAIN_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(24)
}

fn runner() -> TestRunner {
    TestRunner::new(Config {
        cases: cases_per_property(),
        failure_persistence: None,
        max_shrink_iters: 32,
        ..Config::default()
    })
}

fn shipped(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("cases").join(name)).expect("shipped case")
}

/// Runs `barchain args` in `dir`, killing it past [`LIMIT`]; fails on a hang, a signal, a
/// panic or an exit code other than 0, 1, 2.
fn run(dir: &Path, args: &[String]) -> Result<Output, TestCaseError> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_barchain"))
        .args(args)
        .current_dir(dir)
        .env_remove("BARCHAIN_ABORT_AFTER_CHUNKS")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| TestCaseError::fail(format!("spawn: {e}")))?;
    let started = Instant::now();
    while child.try_wait().map_err(|e| TestCaseError::fail(e.to_string()))?.is_none() {
        if started.elapsed() > LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(TestCaseError::fail(format!("{args:?}: still running after {LIMIT:?} (hang)")));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let out = child.wait_with_output().map_err(|e| TestCaseError::fail(e.to_string()))?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(0..=2) if !stderr.contains("panicked") => Ok(out),
        code => Err(TestCaseError::fail(format!("{args:?}: exit {code:?} (signal or panic)\n{stderr}"))),
    }
}

/// JSON keys whose value may be `null` (an absent result, not a NaN written as null).
const NULLABLE: [&str; 3] = ["flutter", "divergence", "subcritical_damping_ratio"];

/// Fails on a `null` outside [`NULLABLE`] (serde_json writes NaN and ∞ as `null`).
fn finite_json(value: &Value, key: &str) -> Result<(), TestCaseError> {
    match value {
        Value::Null if !NULLABLE.contains(&key) => Err(TestCaseError::fail(format!("`{key}` is null (a non-finite number?)"))),
        Value::Array(items) => items.iter().try_for_each(|v| finite_json(v, key)),
        Value::Object(map) => map.iter().try_for_each(|(k, v)| finite_json(v, k)),
        _ => Ok(()),
    }
}

/// At exit 0, stdout must be one JSON value with finite numbers only.
fn check_json_output(out: &Output) -> Result<(), TestCaseError> {
    if out.status.code() != Some(0) {
        return Ok(());
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let value: Value = serde_json::from_str(&text).map_err(|e| TestCaseError::fail(format!("stdout is not JSON ({e}): {text}")))?;
    finite_json(&value, "")
}

/// A replacement for a number in a TOML file: extreme magnitudes, signs, zero, non-numbers.
fn hostile_number() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (-2.0f64..7.0).prop_map(|e| format!("{:e}", 10f64.powf(e))),
        1 => (-320i32..320).prop_map(|e| format!("1e{e}")),
        1 => (-320i32..320, any::<bool>()).prop_map(|(e, neg)| format!("{}2.5e{e}", if neg { "-" } else { "" })),
        1 => Just("0".to_string()),
        1 => Just("0.0".to_string()),
        1 => Just("-1".to_string()),
        1 => Just("nan".to_string()),
        1 => Just("inf".to_string()),
        1 => Just("-inf".to_string()),
        1 => Just("18446744073709551617".to_string()),
        1 => Just("1000000000".to_string()),
        1 => Just("\"text\"".to_string()),
        1 => (0u32..500).prop_map(|n| n.to_string()),
    ]
}

/// One edit of a case file's lines: a number scaled or replaced, a line deleted or duplicated.
#[derive(Debug, Clone)]
enum Edit {
    Scale(usize, f64),
    Replace(usize, String),
    Delete(usize),
    Duplicate(usize),
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    let edit = prop_oneof![
        6 => (any::<usize>(), -3.0f64..3.0).prop_map(|(k, e)| Edit::Scale(k, 10f64.powf(e))),
        3 => (any::<usize>(), hostile_number()).prop_map(|(k, v)| Edit::Replace(k, v)),
        1 => any::<usize>().prop_map(Edit::Delete),
        1 => any::<usize>().prop_map(Edit::Duplicate),
    ];
    proptest::collection::vec(edit, 0..4)
}

/// `text` with `edits` applied to its `key = value` lines (indices taken modulo their count).
fn mutate(text: &str, edits: &[Edit]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for edit in edits {
        let assignments: Vec<usize> = (0..lines.len()).filter(|&i| lines[i].contains('=') && !lines[i].trim_start().starts_with('#')).collect();
        if assignments.is_empty() {
            break;
        }
        let pick = |k: usize| assignments[k % assignments.len()];
        match edit {
            Edit::Scale(k, factor) => {
                let i = pick(*k);
                lines[i] = scaled(&lines[i], *factor);
            }
            Edit::Replace(k, value) => {
                let i = pick(*k);
                let key = lines[i].split('=').next().unwrap_or_default().to_string();
                lines[i] = format!("{key}= {value}");
            }
            Edit::Delete(k) => {
                lines.remove(pick(*k));
            }
            Edit::Duplicate(k) => {
                let i = pick(*k);
                let copy = lines[i].clone();
                lines.insert(i, copy);
            }
        }
    }
    lines.join("\n") + "\n"
}

/// `line` with its first number multiplied by `factor` (an integer stays an integer).
fn scaled(line: &str, factor: f64) -> String {
    let Some((key, value)) = line.split_once('=') else { return line.to_string() };
    let number = |c: char| c.is_ascii_digit() || "+-.eE".contains(c);
    let Some(start) = value.find(|c: char| c.is_ascii_digit()) else { return line.to_string() };
    let end = value[start..].find(|c: char| !number(c)).map_or(value.len(), |n| start + n);
    let token = &value[start..end];
    let Ok(x) = token.parse::<f64>() else { return line.to_string() };
    let new = if token.contains(['.', 'e', 'E']) { format!("{:e}", x * factor) } else { format!("{}", (x * factor).round() as i64) };
    format!("{key}={}{new}{}", &value[..start], &value[end..])
}

/// Numeric fields a `--set` may address.
const FIELDS: [&str; 16] = [
    "density", "wing.semi_span", "wing.chord", "wing.sweep_deg", "wing.edge_velocity_factor", "wing.lift_slope",
    "structure.mass", "structure.inertia", "structure.x_cg", "structure.x_ea", "structure.EI", "structure.GJ",
    "analysis.segments", "analysis.modes", "structure.point_mass.0.mass", "aero.deficiency_b",
];

fn overrides() -> impl Strategy<Value = Vec<String>> {
    proptest::collection::vec(
        (proptest::sample::select(FIELDS.to_vec()), hostile_number()).prop_map(|(f, v)| format!("{f}={}", v.trim_matches('"'))),
        0..2,
    )
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write");
    path
}

fn with_sets(mut args: Vec<String>, sets: &[String]) -> Vec<String> {
    for set in sets {
        args.push("--set".into());
        args.push(set.clone());
    }
    args
}

#[test]
fn mutated_cases_and_overrides_never_panic_hang_or_print_non_finite_numbers() {
    let dir = tempfile::tempdir().expect("tempdir");
    let shipped = [shipped("goland.toml"), shipped("loring.toml"), shipped("pazy.toml")];
    let strategy = (0..shipped.len(), edits(), overrides(), 0..3usize);
    let counts = std::cell::RefCell::new([0usize; 3]);
    runner()
        .run(&strategy, |(which, edits, sets, aero)| {
            let case = write(dir.path(), "case.toml", &mutate(&shipped[which], &edits));
            let case = case.to_string_lossy().to_string();
            let check = run(dir.path(), &with_sets(vec!["check".into(), case.clone()], &sets))?;
            counts.borrow_mut()[check.status.code().unwrap_or(1) as usize] += 1;
            let aero = ["sst", "tst", "mst"][aero];
            let flutter = with_sets(vec!["flutter".into(), case.clone(), "--json".into(), "--aero".into(), aero.into()], &sets);
            check_json_output(&run(dir.path(), &flutter)?)?;
            check_json_output(&run(dir.path(), &with_sets(vec!["modes".into(), case, "--json".into()], &sets))?)
        })
        .unwrap_or_else(|e| panic!("{e}"));
    let counts = counts.into_inner();
    eprintln!("fuzzed {} mutated cases (check, flutter --json, modes --json each): check exit 0/1/2 = {counts:?}", counts.iter().sum::<usize>());
}

/// A small sweep spec of `case.toml` whose numbers the fuzzer replaces.
const SPEC: &str = "case = \"case.toml\"\naero = \"sst\"\nflow = \"unsteady\"\n\
    speeds = { from = 4.0, to = 300.0, step = 8.0 }\nsampling = \"lhs\"\nsamples = 6\nseed = 3\n\
    [[axis]]\nparam = \"structure.EI\"\nfrom = 0.7\nto = 1.3\nscale = true\n\
    [[axis]]\nparam = \"structure.x_ea\"\nfrom = 0.30\nto = 0.36\n";

/// Every number of a dataset CSV is finite (empty cells are absent results).
fn finite_csv(path: &Path) -> Result<(), TestCaseError> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| TestCaseError::fail(e.to_string()))?;
    for record in reader.records() {
        let record = record.map_err(|e| TestCaseError::fail(e.to_string()))?;
        for cell in record.iter() {
            if let Ok(x) = cell.parse::<f64>() {
                prop_assert!(x.is_finite(), "{}: non-finite cell {cell:?}", path.display());
            }
        }
    }
    Ok(())
}

#[test]
fn mutated_sweep_specs_never_panic_hang_or_write_non_finite_numbers() {
    let dir = tempfile::tempdir().expect("tempdir");
    let case = shipped("goland.toml").replacen("segments = 200", "segments = 12", 1);
    write(dir.path(), "case.toml", &case);
    let counts = std::cell::RefCell::new([0usize; 3]);
    let strategy = (edits(), proptest::sample::select(vec!["grid", "lhs", "sobol"]), 0..4usize);
    runner()
        .run(&strategy, |(edits, sampling, shard)| {
            let spec = mutate(&SPEC.replace("\"lhs\"", &format!("\"{sampling}\"")), &edits);
            write(dir.path(), "spec.toml", &spec);
            let args: Vec<String> = ["sweep", "spec.toml", "--backend", "cpu", "--quiet", "--force", "--out", "out.csv", "--shard"]
                .iter()
                .map(|s| s.to_string())
                .chain([format!("{shard}/4")])
                .collect();
            let out = run(dir.path(), &args)?;
            counts.borrow_mut()[out.status.code().unwrap_or(1) as usize] += 1;
            if out.status.code() == Some(0) {
                finite_csv(&dir.path().join("out.csv"))?;
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    let counts = counts.into_inner();
    eprintln!("fuzzed {} mutated sweep specs: exit 0/1/2 = {counts:?}", counts.iter().sum::<usize>());
}
