//! The data side of the sweep engine with a fake evaluator: spec validation, design ordering and
//! sampling properties, chunked writing with interrupt/resume, shards and merge, the plot.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

use barchain::sweep::dataset::ABORT_AFTER_CHUNKS_VAR;
use barchain::sweep::manifest::{manifest_path, partial_path, progress_path};
use barchain::sweep::{
    merge, run_sweep, Backend, MergeOptions, BaseValues, DatasetWriter, DesignResult, DesignSet, Designs, Flag,
    Manifest, RunIdentity, RunOptions, Shard, SweepError, SweepSpec,
};

/// Serialises the tests that open writers: one of them sets the abort variable process-wide.
static WRITERS: Mutex<()> = Mutex::new(());

fn writers() -> MutexGuard<'static, ()> {
    WRITERS
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Case values the fake `check` closure knows.
const CASE: [(&str, f64); 4] = [
    ("structure.EI", 9.7722e6),
    ("structure.GJ", 9.876e5),
    ("structure.mass", 35.72),
    ("structure.inertia", 7.452),
];

fn check(path: &str) -> Result<f64, String> {
    CASE.iter()
        .find(|(name, _)| *name == path)
        .map(|(_, value)| *value)
        .ok_or_else(|| format!("the case has no field {path:?}"))
}

const HEAD: &str = "case = \"case.toml\"\naero = \"sst\"\nflow = \"unsteady\"\n\
                    speeds = { from = 50.0, to = 300.0, step = 0.5 }\n";

/// Writes `case.toml` and `spec.toml` (HEAD + `body`) into `dir`; returns the spec path.
fn spec_file(dir: &Path, body: &str) -> PathBuf {
    std::fs::write(dir.join("case.toml"), "name = \"fake\"\n").expect("write case");
    let path = dir.join("spec.toml");
    std::fs::write(&path, format!("{HEAD}{body}")).expect("write spec");
    path
}

fn load(dir: &Path, body: &str) -> Result<SweepSpec, SweepError> {
    SweepSpec::load(&spec_file(dir, body))
}

fn designs(spec: &SweepSpec) -> Designs {
    let base = spec.validate_fields(check).expect("fields");
    Designs::new(spec, &base).expect("designs")
}

const GRID: &str = "sampling = \"grid\"\n\
    [[axis]]\nparam = \"structure.EI\"\nfrom = 0.5\nto = 2.0\ncount = 4\nlog = true\nscale = true\n\
    [[axis]]\nparam = [\"structure.mass\", \"structure.inertia\"]\nvalues = [0.8, 1.0, 1.1, 1.3, 1.7]\nscale = true\n";

/// A deterministic stand-in for the physics: awkward floats, gaps and flags.
fn fake(designs: &Designs) -> impl FnMut(&[usize]) -> Result<Vec<DesignResult>, SweepError> + '_ {
    move |chunk| {
        Ok(chunk
            .iter()
            .map(|&design| {
                let v = designs.values(design).expect("design");
                let flutters = design % 7 != 3;
                let mut flags = Vec::new();
                if design % 5 == 0 {
                    flags.push(Flag::TrackingAmbiguous);
                    flags.push(Flag::Refined);
                }
                DesignResult {
                    design,
                    flutter_speed_m_s: flutters.then(|| 100.0 + v[0] / 3.0e5),
                    flutter_frequency_hz: flutters.then(|| 1.0 / 3.0 + design as f64),
                    flutter_reduced_frequency: flutters.then_some(1e-7 * v[1]),
                    flutter_mode: flutters.then(|| format!("{}B", 1 + design % 3)),
                    crossings: design % 4,
                    first_offset_m_s: None,
                    divergence_speed_m_s: Some(2.0e20 + v[v.len() - 1]),
                    subcritical_damping_ratio: Some(-0.1 * design as f64),
                    flags,
                    backend: if design % 2 == 0 {
                        Backend::Gpu
                    } else {
                        Backend::Cpu
                    },
                    gradients: Vec::new(),
                }
            })
            .collect())
    }
}

/// Runs (or resumes) `shard` of the sweep into `out` with the fake evaluator and publishes it.
fn run(
    spec: &SweepSpec,
    out: &Path,
    shard: Shard,
    chunk_size: usize,
    resume: bool,
    abort: Option<usize>,
) -> Result<Manifest, SweepError> {
    let designs = designs(spec);
    let identity = RunIdentity::of(spec, shard)?;
    let mut writer = DatasetWriter::open(out, &designs, identity, resume)?;
    if let Some(chunks) = abort {
        writer = writer.abort_after_chunks(chunks);
    }
    let options = RunOptions {
        chunk_size,
        quiet: true,
    };
    run_sweep(&mut writer, &options, fake(&designs))?;
    writer.finish(Manifest::new(spec, "cpu", None)?)
}

/// The identity of an unsharded run of `spec`.
fn whole_run(spec: &SweepSpec) -> RunIdentity {
    RunIdentity::of(spec, Shard::WHOLE).expect("identity")
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).expect("read dataset")
}

#[test]
fn resumed_output_is_byte_identical_to_an_uninterrupted_run() {
    let _lock = writers();
    let dir = tempfile::tempdir().expect("tempdir");
    let spec = load(dir.path(), GRID).expect("spec");
    let whole = dir.path().join("whole.csv");
    let reference = run(&spec, &whole, Shard::WHOLE, 3, false, None).expect("uninterrupted");

    let out = dir.path().join("resumed.csv");
    let stopped = run(&spec, &out, Shard::WHOLE, 3, false, Some(2));
    assert!(
        matches!(stopped, Err(SweepError::Interrupted { chunks: 2, .. })),
        "{stopped:?}"
    );
    assert!(!out.exists() && partial_path(&out).exists() && progress_path(&out).exists());

    let designs = designs(&spec);
    let writer = DatasetWriter::open(&out, &designs, whole_run(&spec), true).expect("resume");
    // Two chunks of three were committed; the half-written third chunk is dropped.
    assert_eq!(
        writer.completed_designs().iter().collect::<Vec<_>>(),
        (0..6).collect::<Vec<_>>()
    );
    drop(writer);

    // A different chunk size on resume must not change the bytes.
    let resumed = run(&spec, &out, Shard::WHOLE, 7, true, None).expect("resumed");
    assert_eq!(read(&out), read(&whole));
    assert_eq!(resumed.counts, reference.counts);
    assert_eq!(reference.counts.designs, 20);
    assert!(!partial_path(&out).exists() && !progress_path(&out).exists());
}

#[test]
fn the_abort_variable_interrupts_the_writer() {
    let _lock = writers();
    let dir = tempfile::tempdir().expect("tempdir");
    let spec = load(dir.path(), GRID).expect("spec");
    let run_with = |value: &str, name: &str| {
        std::env::set_var(ABORT_AFTER_CHUNKS_VAR, value);
        run(&spec, &dir.path().join(name), Shard::WHOLE, 4, false, None)
    };
    let stopped = run_with("1", "out.csv");
    let refused = run_with("soon", "bad.csv");
    std::env::remove_var(ABORT_AFTER_CHUNKS_VAR);
    assert!(
        matches!(stopped, Err(SweepError::Interrupted { chunks: 1, .. })),
        "{stopped:?}"
    );
    let message = refused.expect_err("bad value").to_string();
    assert!(
        message.contains(ABORT_AFTER_CHUNKS_VAR) && message.contains("soon"),
        "{message}"
    );
}

#[test]
fn a_partial_dataset_is_only_continued_with_resume_and_the_same_spec() {
    let _lock = writers();
    let dir = tempfile::tempdir().expect("tempdir");
    let spec = load(dir.path(), GRID).expect("spec");
    let out = dir.path().join("out.csv");
    assert!(run(&spec, &out, Shard::WHOLE, 4, false, Some(1)).is_err());

    let fresh = run(&spec, &out, Shard::WHOLE, 4, false, None).expect_err("no --resume");
    assert!(fresh.to_string().contains("--resume"), "{fresh}");

    let other = load(dir.path(), &GRID.replace("count = 4", "count = 3")).expect("other spec");
    let mixed = run(&other, &out, Shard::WHOLE, 4, true, None).expect_err("other spec");
    assert!(mixed.to_string().contains("resume refused"), "{mixed}");

    let shard = run(&spec, &out, Shard { index: 1, count: 2 }, 4, true, None).expect_err("shard");
    assert!(shard.to_string().contains("shard"), "{shard}");
}

#[test]
fn finishing_with_designs_missing_is_refused() {
    let _lock = writers();
    let dir = tempfile::tempdir().expect("tempdir");
    let spec = load(dir.path(), GRID).expect("spec");
    let designs = designs(&spec);
    let out = dir.path().join("out.csv");
    let mut writer = DatasetWriter::open(&out, &designs, whole_run(&spec), false).expect("open");
    writer
        .write_chunk(&fake(&designs)(&[0, 1, 2]).expect("rows"))
        .expect("chunk");
    let late = writer
        .write_chunk(&fake(&designs)(&[1]).expect("rows"))
        .expect_err("out of order");
    assert!(late.to_string().contains("design 1"), "{late}");
    let manifest = Manifest::new(&spec, "cpu", None).expect("manifest");
    let error = writer.finish(manifest).expect_err("incomplete");
    assert!(error.to_string().contains("3 of the 20 designs"), "{error}");
    assert!(!out.exists());
}

#[test]
fn an_evaluator_answering_other_designs_is_refused() {
    let _lock = writers();
    let dir = tempfile::tempdir().expect("tempdir");
    let spec = load(dir.path(), GRID).expect("spec");
    let designs = designs(&spec);
    let out = dir.path().join("out.csv");
    let mut writer = DatasetWriter::open(&out, &designs, whole_run(&spec), false).expect("open");
    let mut inner = fake(&designs);
    let shifted = |chunk: &[usize]| inner(&chunk.iter().map(|d| d + 1).collect::<Vec<_>>());
    let options = RunOptions {
        chunk_size: 4,
        quiet: true,
    };
    let error = run_sweep(&mut writer, &options, shifted).expect_err("wrong rows");
    assert!(matches!(error, SweepError::Evaluator { .. }), "{error}");
}

#[test]
fn dataset_cells_follow_the_contract() {
    let _lock = writers();
    let dir = tempfile::tempdir().expect("tempdir");
    let spec = load(dir.path(), GRID).expect("spec");
    let out = dir.path().join("out.csv");
    let manifest = run(&spec, &out, Shard::WHOLE, 6, false, None).expect("run");
    let mut reader = csv::Reader::from_path(&out).expect("csv");
    let header: Vec<String> = reader
        .headers()
        .expect("header")
        .iter()
        .map(String::from)
        .collect();
    assert_eq!(
        header.join(","),
        "design,structure.EI,structure.mass,structure.inertia,flutter_speed_m_s,\
         flutter_frequency_hz,flutter_reduced_frequency,flutter_mode,crossings,first_offset_m_s,\
         divergence_speed_m_s,subcritical_damping_ratio,status,backend"
    );
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.expect("row")).collect();
    let designs = designs(&spec);
    let expected = fake(&designs)(&(0..20).collect::<Vec<_>>()).expect("rows");
    for (row, want) in rows.iter().zip(&expected) {
        let cell = |name: &str| &row[header.iter().position(|h| h == name).expect("column")];
        let values = designs.values(want.design).expect("values");
        // Every float reads back to the same bits.
        assert_eq!(
            cell("structure.inertia").parse::<f64>().ok(),
            Some(values[2])
        );
        assert_eq!(
            cell("flutter_frequency_hz").parse::<f64>().ok(),
            want.flutter_frequency_hz
        );
        assert_eq!(
            cell("divergence_speed_m_s").parse::<f64>().ok(),
            want.divergence_speed_m_s
        );
        assert_eq!(cell("first_offset_m_s"), "");
        assert_eq!(
            cell("flutter_mode"),
            want.flutter_mode.as_deref().unwrap_or_default()
        );
        let flags = if want.design % 5 == 0 {
            "refined;tracking_ambiguous"
        } else {
            ""
        };
        assert_eq!(cell("status"), flags);
        assert_eq!(
            cell("backend"),
            if want.design % 2 == 0 { "gpu" } else { "cpu" }
        );
    }
    assert_eq!(&rows[3][4], "", "design 3 does not flutter");
    let written = Manifest::read(&manifest_path(&out)).expect("manifest");
    let json = |m: &Manifest| serde_json::to_string(m).expect("json");
    assert_eq!(json(&written), json(&manifest));
    assert_eq!((written.counts.flagged, written.counts.refined), (4, 4));
    assert_eq!(written.barchain_version, barchain::VERSION);
}

#[test]
fn merged_shards_equal_the_unsharded_dataset() {
    let _lock = writers();
    let dir = tempfile::tempdir().expect("tempdir");
    let spec = load(dir.path(), GRID).expect("spec");
    let whole = dir.path().join("whole.csv");
    let reference = run(&spec, &whole, Shard::WHOLE, 5, false, None).expect("whole");
    let parts: Vec<PathBuf> = (0..3)
        .map(|index| {
            let part = dir.path().join(format!("part{index}.csv"));
            run(&spec, &part, Shard { index, count: 3 }, 2, false, None).expect("shard");
            part
        })
        .collect();
    let merged = dir.path().join("merged.csv");
    let report = merge(
        &[parts[2].clone(), parts[0].clone(), parts[1].clone()],
        &merged,
        MergeOptions::default(),
    )
    .expect("merge");
    assert_eq!(read(&merged), read(&whole));
    assert!(report.missing.is_empty());
    assert_eq!(
        (report.rows, report.manifest.counts),
        (20, reference.counts)
    );
    assert_eq!(report.manifest.shard, Shard::WHOLE);
}

#[test]
fn merge_reports_missing_designs_and_refuses_bad_parts() {
    let _lock = writers();
    let dir = tempfile::tempdir().expect("tempdir");
    let spec = load(dir.path(), GRID).expect("spec");
    let part = |name: &str, spec: &SweepSpec, index: usize| {
        let path = dir.path().join(name);
        run(spec, &path, Shard { index, count: 3 }, 4, false, None).expect("shard");
        path
    };
    let (a, c) = (part("a.csv", &spec, 0), part("c.csv", &spec, 2));
    let strict = merge(&[a.clone(), c.clone()], &dir.path().join("m.csv"), MergeOptions::default())
        .expect_err("a shard is missing");
    assert!(strict.to_string().contains("7 of the sweep's 20 designs are in none of the 2 parts: 1-19 step 3"), "{strict}");
    assert!(!dir.path().join("m.csv").exists() && !partial_path(&dir.path().join("m.csv")).exists());
    let allow = MergeOptions { allow_missing: true, force: false };
    let report = merge(&[a.clone(), c.clone()], &dir.path().join("m.csv"), allow).expect("merge");
    assert_eq!(
        report.to_string(),
        format!("{}: 13 rows of 20 designs from 2 parts (backends cpu, gpu); 7 designs missing: 1-19 step 3", dir.path().join("m.csv").display())
    );
    assert_eq!(
        report.missing,
        Shard { index: 1, count: 3 }
            .indices(20)
            .collect::<DesignSet>()
    );
    assert_eq!(report.missing.to_string(), "1-19 step 3");

    let copy = dir.path().join("copy.csv");
    std::fs::copy(&a, &copy).expect("copy");
    std::fs::copy(manifest_path(&a), manifest_path(&copy)).expect("copy manifest");
    let overlap =
        merge(&[a.clone(), copy.clone()], &dir.path().join("o.csv"), allow).expect_err("overlap");
    assert!(overlap.to_string().contains("overlap"), "{overlap}");
    assert!(!partial_path(&dir.path().join("o.csv")).exists());

    let other_spec = load(dir.path(), &GRID.replace("to = 2.0", "to = 3.0")).expect("other");
    let b = part("b.csv", &other_spec, 1);
    let mixed = merge(&[a.clone(), b], &dir.path().join("x.csv"), allow).expect_err("mixed specs");
    assert!(mixed.to_string().contains("spec hash"), "{mixed}");

    let text = String::from_utf8(read(&copy))
        .expect("utf8")
        .replacen("status", "remarks", 1);
    std::fs::write(&copy, text).expect("rewrite");
    let header = merge(&[c, copy], &dir.path().join("h.csv"), allow).expect_err("header");
    assert!(header.to_string().contains("header"), "{header}");
}

#[test]
fn grid_designs_vary_the_last_axis_fastest_and_scale_the_case_values() {
    let dir = tempfile::tempdir().expect("tempdir");
    let spec = load(dir.path(), GRID).expect("spec");
    let designs = designs(&spec);
    assert_eq!(
        designs.columns(),
        ["structure.EI", "structure.mass", "structure.inertia"]
    );
    assert_eq!(designs.len(), 20);
    let ei = [
        0.5,
        0.5 * 4f64.powf(1.0 / 3.0),
        0.5 * 4f64.powf(2.0 / 3.0),
        2.0,
    ];
    let factors = [0.8, 1.0, 1.1, 1.3, 1.7];
    for index in 0..20 {
        let (i, j) = (index / 5, index % 5);
        let v = designs.values(index).expect("values");
        assert!(
            (v[0] / 9.7722e6 - ei[i]).abs() < 1e-14,
            "design {index}: {v:?}"
        );
        assert_eq!([v[1], v[2]], [factors[j] * 35.72, factors[j] * 7.452]);
    }
    assert!(designs.values(20).is_err());
    let overrides = designs.overrides(7).expect("overrides");
    assert_eq!(overrides[1], ("structure.mass".to_string(), 1.1 * 35.72));
}

#[test]
fn latin_hypercube_puts_one_design_in_each_stratum_of_every_axis() {
    let dir = tempfile::tempdir().expect("tempdir");
    let body = "sampling = \"lhs\"\nsamples = 64\nseed = 11\n\
        [[axis]]\nparam = \"structure.GJ\"\nfrom = 100.0\nto = 900.0\n\
        [[axis]]\nparam = \"structure.EI\"\nfrom = 0.1\nto = 10.0\nlog = true\nscale = true\n";
    let spec = load(dir.path(), body).expect("spec");
    let designs = designs(&spec);
    let strata = |axis: usize, to_unit: &dyn Fn(f64) -> f64| {
        let set: BTreeSet<usize> = (0..64)
            .map(|i| (to_unit(designs.values(i).expect("values")[axis]) * 64.0).floor() as usize)
            .collect();
        assert_eq!(set, (0..64).collect::<BTreeSet<_>>(), "axis {axis}");
    };
    strata(0, &|v| (v - 100.0) / 800.0);
    // The log axis is stratified in ln(factor), factor = value / case value.
    strata(1, &|v| {
        ((v / 9.7722e6).ln() - 0.1f64.ln()) / (10f64.ln() - 0.1f64.ln())
    });
    let again = designs_of(dir.path(), body);
    let reseeded = designs_of(dir.path(), &body.replace("seed = 11", "seed = 12"));
    assert_eq!(again.values(17).ok(), designs.values(17).ok());
    assert_ne!(reseeded.values(17).ok(), designs.values(17).ok());
}

fn designs_of(dir: &Path, body: &str) -> Designs {
    designs(&load(dir, body).expect("spec"))
}

#[test]
fn sobol_designs_are_balanced_deterministic_and_scrambled_by_the_seed() {
    let dir = tempfile::tempdir().expect("tempdir");
    let body = |seed: &str| {
        format!(
            "sampling = \"sobol\"\nsamples = 32\n{seed}\n\
             [[axis]]\nparam = \"structure.GJ\"\nfrom = 0.0\nto = 1.0\n\
             [[axis]]\nparam = \"structure.EI\"\nfrom = 0.0\nto = 1.0\n\
             [[axis]]\nparam = \"structure.mass\"\nfrom = 0.0\nto = 1.0\n"
        )
    };
    for seed in ["", "seed = 5"] {
        let designs = designs_of(dir.path(), &body(seed));
        for axis in 0..3 {
            // The first 2^5 Sobol points fall one in each of 32 equal strata, scrambled or not.
            let strata: BTreeSet<usize> = (0..32)
                .map(|i| (designs.values(i).expect("values")[axis] * 32.0).floor() as usize)
                .collect();
            assert_eq!(strata.len(), 32, "seed {seed:?}, axis {axis}");
        }
    }
    let plain = designs_of(dir.path(), &body(""));
    assert_eq!(
        plain.values(0).ok(),
        Some(vec![0.0; 3]),
        "the plain sequence starts at 0"
    );
    assert_eq!(plain.values(1).ok(), Some(vec![0.5; 3]));
    let (a, b) = (
        designs_of(dir.path(), &body("seed = 5")),
        designs_of(dir.path(), &body("seed = 6")),
    );
    assert_eq!(
        designs_of(dir.path(), &body("seed = 5")).values(9).ok(),
        a.values(9).ok()
    );
    assert_ne!(a.values(9).ok(), b.values(9).ok());
}

#[test]
fn shards_partition_the_design_indices() {
    let mut seen = Vec::new();
    for index in 0..3 {
        let shard = Shard::parse(&format!("{index}/3")).expect("shard");
        assert_eq!(shard.indices(20).count(), shard.len_of(20));
        seen.extend(shard.indices(20).inspect(|d| assert!(shard.contains(*d))));
    }
    seen.sort_unstable();
    assert_eq!(seen, (0..20).collect::<Vec<_>>());
    for bad in ["3/3", "1", "a/2", "0/0"] {
        assert!(Shard::parse(bad).is_err(), "{bad}");
    }
    let vars = |id: &'static str, min: Option<&'static str>| {
        move |name: &str| match name {
            "SLURM_ARRAY_TASK_ID" => Some(id.to_string()),
            "SLURM_ARRAY_TASK_COUNT" => Some("4".to_string()),
            "SLURM_ARRAY_TASK_MIN" => min.map(String::from),
            _ => None,
        }
    };
    assert_eq!(
        Shard::from_vars(vars("2", None)).ok(),
        Some(Some(Shard { index: 2, count: 4 }))
    );
    assert_eq!(
        Shard::from_vars(vars("4", Some("1"))).ok(),
        Some(Some(Shard { index: 3, count: 4 }))
    );
    assert!(Shard::from_vars(vars("4", None)).is_err());
    assert_eq!(Shard::from_vars(|_| None).ok(), Some(None));
}

/// Asserts that `body` is refused and that the message names all of `needles`.
fn refused(body: &str, needles: &[&str]) {
    let dir = tempfile::tempdir().expect("tempdir");
    let error = load(dir.path(), body)
        .expect_err("must be refused")
        .to_string();
    assert!(error.contains("spec.toml"), "{error}");
    for needle in needles {
        assert!(error.contains(needle), "{needle:?} not in: {error}");
    }
}

#[test]
fn spec_errors_name_the_file_the_line_the_field_and_the_value() {
    refused(
        &format!("{GRID}colour = \"red\"\n"),
        &["colour", "unknown field", "line 17"],
    );
    refused(
        &format!("{GRID}[[axis]]\nparam = \"structure.GJ\"\nvalues = []\n"),
        &["spec.toml:19", "axis[2].values", "at least one value"],
    );
    refused(
        &GRID.replace("count = 4", "count = 1"),
        &["axis[0].count = 1", "≥ 2"],
    );
    refused(
        &GRID.replace("sampling = \"grid\"", "sampling = \"lhs\""),
        &["samples", "(missing)"],
    );
    refused(
        &GRID.replace("structure.mass\"", "structure.EI\""),
        &["axis[1].param", "already swept"],
    );
    refused("sampling = \"grid\"\n", &["axis", "at least one [[axis]]"]);
}

#[test]
fn bad_speeds_are_refused() {
    let with =
        |speeds: &str| HEAD.lines().take(3).collect::<Vec<_>>().join("\n") + "\n" + speeds + "\n";
    for (speeds, needles) in [
        (
            "speeds = { from = 50.0, to = 300.0, step = 0.0 }",
            ["speeds.step = 0", "> 0"],
        ),
        (
            "speeds = { from = 300.0, to = 50.0, step = 1.0 }",
            ["speeds.to = 50", "greater than"],
        ),
        (
            "speeds = { from = 0.0, to = 1e6, step = 1.0 }",
            ["speeds.step = 1", "at most 100000"],
        ),
        (
            "speeds = { from = 0.0, to = nan, step = 1.0 }",
            ["speeds.to = NaN", "finite"],
        ),
    ] {
        let dir = tempfile::tempdir().expect("tempdir");
        std::fs::write(dir.path().join("case.toml"), "").expect("case");
        let path = dir.path().join("spec.toml");
        std::fs::write(&path, format!("{}{GRID}", with(speeds))).expect("spec");
        let error = SweepSpec::load(&path).expect_err(speeds).to_string();
        assert!(error.contains("spec.toml:4:"), "{error}");
        assert!(
            needles.iter().all(|n| error.contains(n)),
            "{needles:?} not in: {error}"
        );
    }
}

#[test]
fn unknown_case_fields_and_missing_cases_are_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let spec = load(
        dir.path(),
        &GRID.replace("structure.inertia", "structure.wingspan"),
    )
    .expect("spec");
    let error = spec
        .validate_fields(check)
        .expect_err("unknown field")
        .to_string();
    assert!(
        error.contains("spec.toml:14: axis[1].param = \"structure.wingspan\""),
        "{error}"
    );
    assert!(error.contains("the case has no field"), "{error}");
    assert!(
        Designs::new(&spec, &BaseValues::default()).is_err(),
        "scale needs base values"
    );

    let moved = spec_file(dir.path(), GRID);
    std::fs::remove_file(dir.path().join("case.toml")).expect("remove case");
    let missing = SweepSpec::load(&moved).expect_err("no case").to_string();
    assert!(
        missing.contains("spec.toml:1: case = \"case.toml\"") && missing.contains("no such file"),
        "{missing}"
    );
}

#[test]
fn the_spec_hash_ignores_layout_but_not_content() {
    let dir = tempfile::tempdir().expect("tempdir");
    let spec = load(dir.path(), GRID).expect("spec");
    let relaid = load(
        dir.path(),
        &format!("# a comment\n{}", GRID.replace(" = ", "=")),
    )
    .expect("spec");
    let changed = load(dir.path(), &GRID.replace("1.7", "1.75")).expect("spec");
    assert_eq!(spec.spec_hash().ok(), relaid.spec_hash().ok());
    assert_ne!(spec.spec_hash().ok(), changed.spec_hash().ok());
}

#[test]
fn the_summary_plot_is_a_heat_map_for_two_grid_axes_and_panels_otherwise() {
    let _lock = writers();
    let dir = tempfile::tempdir().expect("tempdir");
    let lhs = "sampling = \"lhs\"\nsamples = 30\n\
        [[axis]]\nparam = \"structure.EI\"\nfrom = 0.5\nto = 2.0\nlog = true\nscale = true\n\
        [[axis]]\nparam = \"structure.GJ\"\nfrom = 1e5\nto = 2e6\n";
    for (name, body, rectangles) in [("grid", GRID, true), ("lhs", lhs, false)] {
        let spec = load(dir.path(), body).expect("spec");
        let out = dir.path().join(format!("{name}.csv"));
        run(&spec, &out, Shard::WHOLE, 8, false, None).expect("run");
        let svg = barchain::report::sweep::write_summary_plot(&out, &spec).expect("plot");
        assert_eq!(svg, dir.path().join(format!("{name}.svg")));
        let text = std::fs::read_to_string(&svg).expect("svg");
        assert!(
            text.starts_with("<svg") && text.contains("flutter speed"),
            "{name}"
        );
        // The heat map has one filled cell per design plus the colour bar.
        assert_eq!(text.matches("<rect").count() > 20, rectangles, "{name}");
    }
}
