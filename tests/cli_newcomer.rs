//! The command line as a newcomer meets it (issue 11): `check` on a sweep spec and every error
//! of a file at once, the lines a sweep prints before and after its run, `merge`'s summary,
//! `section` and MST, units in `--help`, a `BARCHAIN_FONT` that points nowhere.

use std::path::Path;
use std::process::{Command, Output};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn barchain_in(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_barchain")).args(args).envs(env.iter().copied()).current_dir(dir).output().expect("run barchain")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A spec over Goland's wing: a 2 × 3 grid (6 designs), 30 speeds, no modal check; `extra` is
/// appended to its top-level keys.
fn spec(extra: &str) -> String {
    let case = root().join("cases/goland.toml");
    format!(
        "case = {case:?}\naero = \"sst\"\nflow = \"unsteady\"\nspeeds = {{ from = 10.0, to = 300.0, step = 10.0 }}\nsampling = \"grid\"\ncheck_modes = 0\n{extra}\n\
         [[axis]]\nparam = \"structure.EI\"\nscale = true\nvalues = [0.9, 1.1]\n\n\
         [[axis]]\nparam = \"structure.GJ\"\nscale = true\nvalues = [0.9, 1.0, 1.1]\n"
    )
}

fn write(dir: &Path, name: &str, body: &str) -> String {
    std::fs::write(dir.join(name), body).expect("write");
    name.to_string()
}

#[test]
fn check_accepts_a_sweep_spec_and_counts_its_designs() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "spec.toml", &spec(""));
    let out = barchain_in(dir.path(), &["check", &file], &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    // 2 × 3 grid values; 10, 20, …, 300 m/s is 30 speeds.
    assert!(stdout.contains("spec.toml: ok (sweep spec: 6 designs of Goland wing"), "{stdout}");
    assert!(stdout.contains("30 speeds"), "{stdout}");
}

#[test]
fn check_reports_every_unknown_field_of_a_sweep_spec_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "spec.toml", &spec("colour = \"red\"\nsamples_per_axis = 4\nseed = \"lucky\""));
    let out = barchain_in(dir.path(), &["check", &file], &[]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for needle in ["unknown field `colour`", "unknown field `samples_per_axis`", "seed"] {
        assert!(stderr.contains(needle), "stderr does not mention {needle}:\n{stderr}");
    }
    assert_eq!(stderr.matches("error: ").count(), 3, "one error line each:\n{stderr}");
}

#[test]
fn check_stops_at_a_table_missing_a_field_rather_than_report_its_keys_one_table_up() {
    let dir = tempfile::tempdir().unwrap();
    // `field` for `param` in the first axis: unknown there, then `param` missing; commenting
    // out the `[[axis]]` header would move `scale`/`values` into the top level.
    let file = write(dir.path(), "spec.toml", &spec("").replacen("param = \"structure.EI\"", "field = \"structure.EI\"", 1));
    let out = barchain_in(dir.path(), &["check", &file], &[]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("unknown field `field`") && stderr.contains("missing field `param`"), "{stderr}");
    assert!(!stderr.contains("unknown field `values`") && !stderr.contains("unknown field `scale`"), "{stderr}");
    assert_eq!(stderr.matches("error: ").count(), 2, "{stderr}");
}

#[test]
fn check_reports_every_unknown_field_of_a_case_at_once_and_no_follow_on_error() {
    let dir = tempfile::tempdir().unwrap();
    let case = std::fs::read_to_string(root().join("cases/goland.toml")).unwrap();
    let bad = case.replacen("[structure]", "[structure]\nstiffness = 3.0\nweight = 1.0", 1).replacen("x_cg = 0.43", "x_cg = \"aft\"", 1);
    assert_ne!(bad, case);
    let file = write(dir.path(), "wing.toml", &bad);
    let out = barchain_in(dir.path(), &["check", &file], &[]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    for needle in ["unknown field `stiffness`", "unknown field `weight`", "x_cg"] {
        assert!(stderr.contains(needle), "stderr does not mention {needle}:\n{stderr}");
    }
    // Commenting out the ill-typed x_cg to look further must not report it missing as well.
    assert!(!stderr.contains("missing field `x_cg`"), "{stderr}");
    assert_eq!(stderr.matches("error: ").count(), 3, "{stderr}");
}

#[test]
fn a_sweep_says_up_front_what_it_runs_and_where_and_its_last_line_names_the_manifest() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "spec.toml", &spec(""));
    let out = barchain_in(dir.path(), &["sweep", &file, "--backend", "cpu", "--quiet", "--out", "doe.csv"], &[]);
    let stderr = text(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.starts_with("notice:")).collect();
    assert_eq!(lines[0], "sweep spec.toml: 6 designs; screening on cpu", "{stderr}");
    assert_eq!(lines[1], "outputs: dataset doe.csv, manifest doe.csv.manifest.json, plot doe.svg", "{stderr}");
    let last = lines.last().unwrap();
    assert!(last.starts_with("doe.csv: 6 designs (6 this run, 0 resumed)"), "{stderr}");
    assert!(last.ends_with("; manifest doe.csv.manifest.json"), "{stderr}");
    assert!(dir.path().join("doe.csv.manifest.json").exists());
}

#[test]
fn a_shard_says_how_many_of_the_designs_it_runs() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "spec.toml", &spec(""));
    let out = barchain_in(dir.path(), &["sweep", &file, "--backend", "cpu", "--quiet", "--no-plot", "--shard", "1/4", "--out", "p.csv"], &[]);
    let stderr = text(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    // Designs 1 and 5 of 0..6 have i % 4 == 1.
    assert!(stderr.contains("sweep spec.toml: 6 designs, shard 1/4: 2 of them; screening on cpu\n"), "{stderr}");
    assert!(stderr.contains("outputs: dataset p.csv, manifest p.csv.manifest.json\n"), "no plot with --no-plot:\n{stderr}");
}

#[test]
fn merge_prints_a_summary_with_counts_and_files() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "spec.toml", &spec(""));
    for (shard, out) in [("0/2", "a.csv"), ("1/2", "b.csv")] {
        let run = barchain_in(dir.path(), &["sweep", &file, "--backend", "cpu", "--quiet", "--no-plot", "--shard", shard, "--out", out], &[]);
        assert!(run.status.success(), "{}", text(&run.stderr));
    }
    let merged = barchain_in(dir.path(), &["merge", "a.csv", "b.csv", "--out", "all.csv"], &[]);
    let stdout = text(&merged.stdout);
    assert!(merged.status.success(), "{}", text(&merged.stderr));
    let manifest: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("all.csv.manifest.json")).unwrap()).unwrap();
    let counts = &manifest["counts"];
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines[0], "all.csv: 6 rows of 6 designs from 2 parts (backends cpu); no design missing; plot all.svg", "{stdout}");
    assert_eq!(lines[1], format!("  {} flagged, {} refined, 0 re-run with twice the modes (0 moved)", counts["flagged"], counts["refined"]), "{stdout}");
    assert_eq!(&lines[2..], ["  dataset all.csv", "  manifest all.csv.manifest.json"], "{stdout}");
    assert!(!stdout.contains("MergeReport") && !stdout.contains('{'), "a Debug dump:\n{stdout}");
}

#[test]
fn section_help_lists_only_the_strip_theories_it_accepts() {
    let help = text(&barchain_in(root(), &["section", "--help"], &[]).stdout);
    let aero = help.split("--aero").nth(1).and_then(|rest| rest.split("--flow").next()).expect("an --aero entry");
    assert!(aero.contains("sst") && aero.contains("tst"), "{aero}");
    assert!(!aero.contains("- mst"), "section --help offers mst:\n{aero}");
    // flutter keeps all three.
    let flutter = text(&barchain_in(root(), &["flutter", "--help"], &[]).stdout);
    assert!(flutter.contains("- mst"), "{flutter}");
}

#[test]
fn section_refuses_mst_as_bad_input_naming_what_it_accepts() {
    let out = barchain_in(root(), &["section", "cases/goland.toml", "--aero", "mst"], &[]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("mst") && stderr.contains("sst, tst"), "{stderr}");
}

#[test]
fn help_gives_the_units_of_case_fields_and_speeds() {
    let check = text(&barchain_in(root(), &["check", "--help"], &[]).stdout);
    for needle in ["inertia [kg·m², about its own CG]", "x [chord fraction]", "inertia [kg·m, per unit span, about the CG]", "speeds = {from, to, step} [m/s]"] {
        assert!(check.contains(needle), "check --help lacks {needle}:\n{check}");
    }
    for command in ["flutter", "section", "static"] {
        let help = text(&barchain_in(root(), &[command, "--help"], &[]).stdout);
        assert!(help.contains("FROM:TO:STEP [m/s]"), "{command} --help gives no speed unit:\n{help}");
    }
}

#[test]
fn a_font_path_that_points_nowhere_is_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let nowhere = dir.path().join("no-such-font.ttf");
    let nowhere = nowhere.to_str().unwrap();
    let case = root().join("cases/goland.toml");
    let args = ["flutter", case.to_str().unwrap(), "--speeds", "100:200:50", "--plot", "locus.svg"];
    let out = barchain_in(dir.path(), &args, &[("BARCHAIN_FONT", nowhere)]);
    let stderr = text(&out.stderr);
    assert!(stderr.contains(&format!("warning: BARCHAIN_FONT={nowhere} is not a readable TrueType font")), "{stderr}");
    // With a system font the plot is drawn anyway; without one the run fails saying so.
    if out.status.success() {
        assert!(dir.path().join("locus.svg").exists());
    } else {
        assert!(stderr.contains("TrueType font"), "{stderr}");
    }
}

#[test]
fn check_stops_at_a_bad_value_that_spans_lines_rather_than_report_its_remains() {
    let dir = tempfile::tempdir().unwrap();
    let body = spec("").replacen("values = [0.9, 1.1]", "values = [\"x\",\n  1.1,\n]", 1);
    let file = write(dir.path(), "spec.toml", &body);
    let out = barchain_in(dir.path(), &["check", &file], &[]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.matches("error: ").count(), 1, "only the bad value, not the lines after it:\n{stderr}");
}
