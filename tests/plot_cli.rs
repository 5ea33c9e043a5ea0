//! `barchain plot` on CSV and Parquet datasets: a well-formed SVG (parsed as XML) or PNG, a
//! legend entry with the right count for every unstable-mode label in the data, factor axes and
//! units, a colour bar titled with its unit, and bad input refused with exit 2; the summary plot
//! of a sweep or merge has the same legend; root-locus figures name their model, have legend
//! entries for the onset and divergence lines and are drawn on a finer grid than their pixels.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn barchain(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_barchain")).current_dir(dir).args(args).output().expect("run barchain")
}

/// A 20-design Sobol sweep of Goland's wing over GJ (scaled), mass+inertia (scaled) and x_cg,
/// written as `out` in `dir`.
fn dataset(dir: &Path, out: &str) -> PathBuf {
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/goland.toml");
    let body = format!(
        "case = {case:?}\naero = \"sst\"\nflow = \"unsteady\"\nspeeds = {{ from = 60.0, to = 200.0, step = 2.0 }}\n\
         sampling = \"sobol\"\nsamples = 20\nseed = 11\n\
         [[axis]]\nparam = \"structure.GJ\"\nscale = true\nfrom = 0.6\nto = 1.4\n\
         [[axis]]\nparam = [\"structure.mass\", \"structure.inertia\"]\nscale = true\nfrom = 0.8\nto = 1.2\n\
         [[axis]]\nparam = \"structure.x_cg\"\nfrom = 0.38\nto = 0.5\n"
    );
    std::fs::write(dir.join("spec.toml"), body).expect("write spec");
    let run = barchain(dir, &["sweep", "spec.toml", "--backend", "cpu", "--quiet", "--no-plot", "--out", out]);
    assert!(run.status.success(), "sweep: {}", String::from_utf8_lossy(&run.stderr));
    dir.join(out)
}

/// Every text of an SVG file, which must parse as XML with an `svg` root.
fn svg_texts(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).expect("read svg");
    let doc = roxmltree::Document::parse(&text).expect("well-formed SVG");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants().filter(|n| n.has_tag_name("text")).filter_map(|n| n.text()).map(|t| t.trim().to_string()).collect()
}

/// Designs per unstable-mode label, counted from the CSV, and those without flutter.
fn mode_counts(csv: &Path) -> (BTreeMap<String, usize>, usize) {
    let mut reader = csv::Reader::from_path(csv).expect("csv");
    let column = reader.headers().expect("header").iter().position(|h| h == "flutter_mode").expect("flutter_mode");
    let mut counts = BTreeMap::new();
    let mut none = 0;
    for record in reader.records() {
        match record.expect("row").get(column).unwrap_or_default() {
            "" => none += 1,
            label => *counts.entry(label.to_string()).or_default() += 1,
        }
    }
    (counts, none)
}

#[test]
fn the_mode_plot_of_csv_and_parquet_datasets_has_a_legend_entry_per_mode_with_its_count() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dataset(dir.path(), "d.csv");
    let (counts, none) = mode_counts(&csv);
    assert!(!counts.is_empty());
    let mut datasets = vec![csv];
    if cfg!(feature = "parquet") {
        datasets.push(dataset(dir.path(), "p.parquet"));
    }
    for data in datasets {
        let run = barchain(dir.path(), &["plot", data.to_str().expect("path")]);
        assert!(run.status.success(), "plot {}: {}", data.display(), String::from_utf8_lossy(&run.stderr));
        let figure = PathBuf::from(String::from_utf8_lossy(&run.stdout).trim());
        assert_eq!(figure, data.with_extension("plot.svg"), "20 points: an SVG beside the dataset");
        let texts = svg_texts(&figure);
        for (label, count) in &counts {
            // One panel per axis, each with its legend.
            assert_eq!(texts.iter().filter(|t| **t == format!("{label} ({count})")).count(), 3, "legend of {label} in {texts:?}");
        }
        if none > 0 {
            assert!(texts.iter().any(|t| t.starts_with("no flutter up to 200 m/s") && t.contains(&format!("({none};"))), "{texts:?}");
        }
        for axis in ["structure.GJ: factor of the case value [–]", "structure.mass, structure.inertia: factor of the case value [–]", "structure.x_cg [chord fraction]"] {
            assert!(texts.iter().any(|t| t == axis), "axis {axis} in {texts:?}");
        }
        assert!(texts.iter().any(|t| t.contains("SST, unsteady flow")), "{texts:?}");
    }
    // The summary plot a merge (or a sweep) draws is the same mode plot, as SVG.
    let merged = barchain(dir.path(), &["merge", "d.csv", "--out", "m.csv"]);
    assert!(merged.status.success(), "{}", String::from_utf8_lossy(&merged.stderr));
    let summary = svg_texts(&dir.path().join("m.svg"));
    for (label, count) in &counts {
        assert!(summary.iter().any(|t| *t == format!("{label} ({count})")), "summary legend of {label} in {summary:?}");
    }
}

#[test]
fn the_speed_map_has_a_titled_colour_bar_and_png_output_is_a_png() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dataset(dir.path(), "d.csv");
    let run = barchain(dir.path(), &["plot", "d.csv", "--color", "speed", "--x", "structure.inertia", "--out", "map.svg"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let texts = svg_texts(&dir.path().join("map.svg"));
    assert!(texts.iter().any(|t| t == "flutter speed [m/s]"), "colour bar title in {texts:?}");
    assert!(texts.iter().any(|t| t == "structure.mass, structure.inertia: factor of the case value [–]"));
    let run = barchain(dir.path(), &["plot", csv.to_str().expect("path"), "--x", "structure.GJ", "--out", "one.png"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let png = std::fs::read(dir.path().join("one.png")).expect("read png");
    assert_eq!(png[..8], *b"\x89PNG\r\n\x1a\n");
}

#[test]
fn bad_plot_requests_are_refused_with_exit_2_naming_what_is_allowed() {
    let dir = tempfile::tempdir().expect("tempdir");
    dataset(dir.path(), "d.csv");
    let run = barchain(dir.path(), &["plot", "d.csv", "--x", "structure.EI"]);
    assert_eq!(run.status.code(), Some(2));
    let message = String::from_utf8_lossy(&run.stderr);
    for needle in ["structure.EI", "structure.GJ, structure.mass, structure.inertia, structure.x_cg"] {
        assert!(message.contains(needle), "{needle} in {message}");
    }
    let twice = || barchain(dir.path(), &["plot", "d.csv", "--out", "f.svg"]);
    assert!(twice().status.success());
    let again = twice();
    assert_eq!(again.status.code(), Some(2), "an existing figure is kept without --force");
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    for (args, needle) in [(vec!["plot", "d.csv", "--out", "f.pdf"], ".pdf"), (vec!["plot", "d.csv", "--out", "d.csv"], "d.csv"), (vec!["plot", "missing.csv"], "missing.csv")] {
        let run = barchain(dir.path(), &args);
        assert_eq!(run.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&run.stderr).contains(needle), "{args:?}: {}", String::from_utf8_lossy(&run.stderr));
    }
}

#[test]
fn the_root_locus_names_its_model_has_a_legend_for_the_lines_and_is_drawn_on_a_fine_grid() {
    let dir = tempfile::tempdir().expect("tempdir");
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/goland.toml");
    let run = barchain(dir.path(), &["flutter", case.to_str().expect("path"), "--speeds", "1:300:1", "--plot", "locus.svg"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let path = dir.path().join("locus.svg");
    let texts = svg_texts(&path);
    assert!(texts.iter().any(|t| t == "Goland wing — sst, unsteady flow, pk method"), "{texts:?}");
    for entry in ["1B", "1T", "flutter onset", "divergence"] {
        assert_eq!(texts.iter().filter(|t| *t == entry).count(), 2, "{entry}: one legend entry per panel in {texts:?}");
    }
    // Whole backend pixels on a 4× grid: quarter-pixel steps at the figure's nominal size.
    let text = std::fs::read_to_string(&path).expect("read");
    let doc = roxmltree::Document::parse(&text).expect("svg");
    let svg = doc.root_element();
    assert_eq!((svg.attribute("width"), svg.attribute("height"), svg.attribute("viewBox")), (Some("900"), Some("800"), Some("0 0 3600 3200")));
    // The curves use the finer grid: heights off the whole nominal pixels (multiples of 4).
    let heights: Vec<i64> = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("points").is_some_and(|p| p.split_whitespace().count() > 100))
        .flat_map(|n| n.attribute("points").unwrap_or_default().split_whitespace().filter_map(|xy| xy.split(',').nth(1)?.parse().ok()).collect::<Vec<i64>>())
        .collect();
    let off_grid = heights.iter().filter(|y| *y % 4 != 0).count();
    assert!(heights.len() > 1000 && off_grid > heights.len() / 2, "{off_grid} of {} heights between nominal pixels", heights.len());
}
