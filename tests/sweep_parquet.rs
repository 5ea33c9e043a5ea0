//! Parquet datasets (`--out NAME.parquet`): typed columns, nulls where the CSV is empty, the
//! manifest in the metadata, the same values as the CSV dataset of the same spec, read back with
//! the `parquet` crate itself; merging any mix of CSV and Parquet parts; resuming a killed run.
#![cfg(feature = "parquet")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use barchain::sweep::dataset::{Table, MANIFEST_KEY};
use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;

/// 24 Sobol designs of Goland's wing over GJ and mass+inertia, with gradient columns; the speed
/// range stops below divergence, so `divergence_speed_m_s` and `first_offset_m_s` are empty.
fn spec(dir: &Path) -> PathBuf {
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/goland.toml");
    let body = format!(
        "case = {case:?}\naero = \"sst\"\nflow = \"unsteady\"\nspeeds = {{ from = 100.0, to = 200.0, step = 2.0 }}\n\
         sampling = \"sobol\"\nsamples = 24\nseed = 7\ngradients = [\"structure.GJ\"]\n\
         [[axis]]\nparam = \"structure.GJ\"\nscale = true\nfrom = 0.7\nto = 1.3\n\
         [[axis]]\nparam = [\"structure.mass\", \"structure.inertia\"]\nscale = true\nfrom = 0.8\nto = 1.2\n"
    );
    let path = dir.join("spec.toml");
    std::fs::write(&path, body).expect("write spec");
    path
}

fn barchain(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_barchain")).current_dir(dir).args(args).output().expect("run barchain")
}

fn sweep(dir: &Path, out: &str, extra: &[&str]) {
    let mut args = vec!["sweep", "spec.toml", "--backend", "cpu", "--quiet", "--no-plot", "--out", out];
    args.extend_from_slice(extra);
    let run = barchain(dir, &args);
    assert!(run.status.success(), "sweep {out}: {}", String::from_utf8_lossy(&run.stderr));
}

/// Header and rows of a dataset of either format as text cells.
fn cells(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let table = Table::open(path).expect("open dataset");
    let rows = table.rows.collect::<Result<Vec<_>, _>>().expect("rows");
    (table.header, rows)
}

#[test]
fn a_parquet_dataset_has_typed_nullable_columns_the_csv_values_and_the_manifest() {
    let dir = tempfile::tempdir().expect("tempdir");
    spec(dir.path());
    sweep(dir.path(), "a.csv", &[]);
    sweep(dir.path(), "b.parquet", &[]);
    let mut csv = csv::Reader::from_path(dir.path().join("a.csv")).expect("csv");
    let header: Vec<String> = csv.headers().expect("header").iter().map(String::from).collect();
    let rows: Vec<csv::StringRecord> = csv.records().collect::<Result<_, _>>().expect("csv rows");

    let reader = SerializedFileReader::new(std::fs::File::open(dir.path().join("b.parquet")).expect("open")).expect("parquet");
    let meta = reader.metadata().file_metadata();
    let columns = meta.schema_descr().columns();
    let names: Vec<&str> = columns.iter().map(|c| c.name()).collect();
    assert_eq!(names, header.iter().map(String::as_str).collect::<Vec<_>>());
    for column in columns {
        let t = column.self_type();
        let (physical, repetition, string) = (t.get_physical_type(), t.get_basic_info().repetition(), t.get_basic_info().logical_type_ref() == Some(&LogicalType::String));
        let want = match column.name() {
            "design" | "crossings" => (Physical::INT64, Repetition::REQUIRED, false),
            "status" | "backend" => (Physical::BYTE_ARRAY, Repetition::REQUIRED, true),
            "flutter_mode" => (Physical::BYTE_ARRAY, Repetition::OPTIONAL, true),
            _ => (Physical::DOUBLE, Repetition::OPTIONAL, false),
        };
        assert_eq!((physical, repetition, string), want, "column {}", column.name());
    }

    let mut nulls = 0;
    let mut parquet_rows = 0;
    for (row, record) in reader.get_row_iter(None).expect("rows").zip(&rows) {
        parquet_rows += 1;
        for ((name, field), text) in row.expect("row").get_column_iter().zip(record.iter()) {
            match field {
                Field::Null => {
                    nulls += 1;
                    assert_eq!(text, "", "{name}: null where the CSV has {text:?}");
                }
                Field::Double(x) => assert_eq!(Some(x.to_bits()), text.parse::<f64>().ok().map(f64::to_bits), "{name}"),
                Field::Long(n) => assert_eq!(n.to_string(), text, "{name}"),
                Field::Str(s) => assert_eq!(s, text, "{name}"),
                other => panic!("{name}: unexpected Parquet value {other:?}"),
            }
        }
    }
    assert_eq!(parquet_rows, rows.len());
    assert!(nulls >= rows.len(), "the empty first_offset_m_s cells are nulls ({nulls})");

    let pairs = meta.key_value_metadata().expect("key-value metadata");
    let embedded = pairs.iter().find(|kv| kv.key == MANIFEST_KEY).and_then(|kv| kv.value.clone()).expect("manifest entry");
    let embedded: serde_json::Value = serde_json::from_str(&embedded).expect("manifest JSON");
    let beside: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("b.parquet.manifest.json")).expect("read")).expect("json");
    assert_eq!(embedded, beside);
    let csv_manifest: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("a.csv.manifest.json")).expect("read")).expect("json");
    assert_eq!(embedded["spec_hash"], csv_manifest["spec_hash"]);
    assert_eq!(embedded["counts"]["designs"], 24);
    assert!(!dir.path().join("b.parquet.partial").exists() && !dir.path().join("b.parquet.tmp").exists());
}

#[test]
fn csv_and_parquet_shards_merge_in_any_mix_into_either_format() {
    let dir = tempfile::tempdir().expect("tempdir");
    spec(dir.path());
    sweep(dir.path(), "whole.csv", &[]);
    sweep(dir.path(), "s0.parquet", &["--shard", "0/2"]);
    sweep(dir.path(), "s1.csv", &["--shard", "1/2"]);
    for out in ["m.csv", "n.parquet"] {
        let run = barchain(dir.path(), &["merge", "s0.parquet", "s1.csv", "--out", out]);
        assert!(run.status.success(), "merge {out}: {}", String::from_utf8_lossy(&run.stderr));
    }
    let whole = std::fs::read(dir.path().join("whole.csv")).expect("read");
    assert_eq!(std::fs::read(dir.path().join("m.csv")).expect("read"), whole, "merged CSV is byte-identical");
    assert_eq!(cells(&dir.path().join("n.parquet")), cells(&dir.path().join("whole.csv")));
}

#[test]
fn a_killed_parquet_sweep_keeps_its_rows_and_resumes_to_the_same_dataset() {
    let dir = tempfile::tempdir().expect("tempdir");
    spec(dir.path());
    sweep(dir.path(), "whole.csv", &[]);
    let args = ["sweep", "spec.toml", "--backend", "cpu", "--quiet", "--no-plot", "--chunk", "5", "--out", "r.parquet"];
    let killed = Command::new(env!("CARGO_BIN_EXE_barchain")).current_dir(dir.path()).args(args).env("BARCHAIN_ABORT_AFTER_CHUNKS", "2").output().expect("run");
    assert!(!killed.status.success());
    assert!(!dir.path().join("r.parquet").exists());
    let kept: Vec<Vec<String>> = Table::open(&dir.path().join("r.parquet.partial")).expect("open").rows.take(10).collect::<Result<_, _>>().expect("rows");
    assert_eq!(kept, cells(&dir.path().join("whole.csv")).1[..10], "the two committed chunks are on disk (the CSV working file)");
    let resumed = barchain(dir.path(), &[&args[..], &["--resume"]].concat());
    assert!(resumed.status.success(), "{}", String::from_utf8_lossy(&resumed.stderr));
    assert!(!dir.path().join("r.parquet.partial").exists());
    assert_eq!(cells(&dir.path().join("r.parquet")), cells(&dir.path().join("whole.csv")));
}

#[test]
fn format_picks_the_default_name_and_must_agree_with_out() {
    let dir = tempfile::tempdir().expect("tempdir");
    spec(dir.path());
    let run = barchain(dir.path(), &["sweep", "spec.toml", "--backend", "cpu", "--quiet", "--no-plot", "--format", "parquet"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert_eq!(std::fs::read(dir.path().join("spec.parquet")).expect("read")[..4], *b"PAR1");
    let clash = barchain(dir.path(), &["sweep", "spec.toml", "--format", "parquet", "--out", "x.csv"]);
    assert_eq!(clash.status.code(), Some(2));
    let message = String::from_utf8_lossy(&clash.stderr);
    assert!(message.contains("--format parquet") && message.contains("x.csv"), "{message}");
}
