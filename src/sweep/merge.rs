//! Merging shard parts into one dataset, sorted by design index.
//!
//! The parts must come from the same spec (spec hash in each manifest), the same case (case
//! hash), the same barchain version and have identical headers; a design present in two parts
//! is refused. Designs in no part are refused too, unless [`MergeOptions::allow_missing`], so an
//! incomplete set of shards can still be inspected on request. Rows are copied byte for byte:
//! merging the shards of a sweep gives the same CSV as running it unsharded. Parts may be CSV or
//! Parquet in any mix (read as the same text cells, [`super::dataset::Table`]); the output's
//! format follows its extension (`.parquet`, else CSV), so CSV shards merge into Parquet. The output is
//! locked and checked as a sweep's is ([`super::dataset`]): never a part, and an existing file
//! only with [`MergeOptions::force`].

use std::cmp::Reverse;
use std::fmt;
use std::collections::{BTreeMap, BTreeSet, BinaryHeap};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::dataset::{check_output_location, publish, refuse_existing_outputs, OutputLock, Table};
use super::design_set::DesignSet;
use super::shard::Shard;
use super::manifest::{io, manifest_path, partial_path, Counts, Manifest};
use super::SweepError;

/// How a merge treats gaps and an existing output.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MergeOptions {
    /// Write the merged dataset even when designs of the sweep are in no part.
    pub allow_missing: bool,
    /// Replace an existing dataset or manifest at the output.
    pub force: bool,
}

/// What a merge produced.
#[derive(Debug, Clone)]
pub struct MergeReport {
    /// The merged dataset.
    pub out: PathBuf,
    /// Parts merged.
    pub parts: usize,
    /// Rows written.
    pub rows: usize,
    /// Designs of the sweep found in no part.
    pub missing: DesignSet,
    /// The merged dataset's manifest (also written to `OUT.manifest.json`).
    pub manifest: Manifest,
}

impl fmt::Display for MergeReport {
    /// One line: `OUT: R rows of T designs from P parts (backends …); missing designs …`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} rows of {} designs from {} parts (backends {})",
            self.out.display(),
            self.rows,
            self.manifest.counts.designs_total,
            self.parts,
            self.manifest.backends.join(", ")
        )?;
        if self.missing.is_empty() {
            write!(f, "; no design missing")
        } else {
            write!(f, "; {} designs missing: {}", self.missing.len(), self.missing)
        }
    }
}

/// One part being read (CSV or Parquet).
struct Part {
    path: PathBuf,
    manifest: Manifest,
    table: Table,
    rows: usize,
}

impl Part {
    fn open(path: &Path) -> Result<Part, SweepError> {
        let manifest = Manifest::read(&manifest_path(path))?;
        Ok(Part {
            path: path.to_path_buf(),
            manifest,
            table: Table::open(path)?,
            rows: 0,
        })
    }

    /// The next row and its design index.
    fn next(&mut self) -> Result<Option<(usize, Vec<String>)>, SweepError> {
        let Some(record) = self.table.rows.next().transpose()? else {
            return Ok(None);
        };
        let design = record
            .first()
            .and_then(|text| text.parse::<usize>().ok())
            .ok_or_else(|| {
                dataset_error(
                    &self.path,
                    format!(
                        "row {} has no design index in its first cell",
                        self.rows + 1
                    ),
                )
            })?;
        self.rows += 1;
        Ok(Some((design, record)))
    }
}

fn dataset_error(path: &Path, message: String) -> SweepError {
    SweepError::Dataset {
        path: path.to_path_buf(),
        message,
    }
}

/// Joins the shard `parts` (each with its `.manifest.json`) into the dataset `out` and its
/// manifest, rows sorted by design index. Refuses designs in no part unless
/// `options.allow_missing`, an existing output unless `options.force`, and a part as output.
pub fn merge(parts: &[PathBuf], out: &Path, options: MergeOptions) -> Result<MergeReport, SweepError> {
    if parts.is_empty() {
        return Err(dataset_error(
            out,
            "merge needs at least one part".to_string(),
        ));
    };
    let inputs: Vec<PathBuf> = parts.iter().flat_map(|p| [p.clone(), manifest_path(p)]).collect();
    check_output_location(out, &inputs)?;
    let _lock = OutputLock::acquire(out)?;
    refuse_existing_outputs(out, options.force)?;
    let mut readers = parts
        .iter()
        .map(|p| Part::open(p))
        .collect::<Result<Vec<_>, _>>()?;
    let header = readers[0].table.header.clone();
    let reference = readers[0].manifest.clone();
    for part in &readers {
        check_compatible(&reference, &header, part)?;
    }
    let total = readers[0].manifest.counts.designs_total;
    let partial = partial_path(out);
    let written = write_sorted(&mut readers, &header, total, &partial);
    let refused = |missing: &DesignSet| {
        dataset_error(
            out,
            format!(
                "{} of the sweep's {total} designs are in none of the {} parts: {missing}; add the missing shards, or pass --allow-missing to merge anyway",
                missing.len(),
                parts.len()
            ),
        )
    };
    let (rows, missing) = match written {
        Ok((_, missing)) if !missing.is_empty() && !options.allow_missing => {
            let _ = std::fs::remove_file(&partial);
            return Err(refused(&missing));
        }
        Ok(done) => done,
        Err(error) => {
            // Best effort: the error being reported matters more than a leftover partial file.
            let _ = std::fs::remove_file(&partial);
            return Err(error);
        }
    };
    let manifest = merged_manifest(&readers, rows);
    manifest.write(&manifest_path(out))?;
    publish(&partial, out, &manifest)?;
    Ok(MergeReport {
        out: out.to_path_buf(),
        parts: parts.len(),
        rows,
        missing,
        manifest,
    })
}

/// Writes the header and the parts' rows in design order to `partial`; returns the rows written
/// and the designs below `total` found in no part.
fn write_sorted(
    readers: &mut [Part],
    header: &[String],
    total: usize,
    partial: &Path,
) -> Result<(usize, DesignSet), SweepError> {
    let file = File::create(partial).map_err(io(partial, "create"))?;
    let mut writer = csv::Writer::from_writer(BufWriter::new(file));
    let write_error = |e: csv::Error| dataset_error(partial, format!("cannot write: {e}"));
    writer.write_record(header).map_err(write_error)?;

    let mut current: Vec<Option<Vec<String>>> = Vec::with_capacity(readers.len());
    let mut queue = BinaryHeap::new();
    for (k, part) in readers.iter_mut().enumerate() {
        let next = part.next()?;
        if let Some((design, _)) = &next {
            queue.push(Reverse((*design, k)));
        }
        current.push(next.map(|(_, record)| record));
    }
    let mut missing = DesignSet::default();
    let mut next_expected = 0usize;
    let mut last: Option<(usize, usize)> = None;
    let mut rows = 0usize;
    while let Some(Reverse((design, k))) = queue.pop() {
        if let Some((previous, from)) = last {
            if previous == design {
                return Err(dataset_error(
                    &readers[k].path,
                    format!(
                        "design {design} is also in {}: parts overlap",
                        readers[from].path.display()
                    ),
                ));
            }
        }
        if design >= total {
            return Err(dataset_error(
                &readers[k].path,
                format!("design {design} is beyond the sweep's {total} designs"),
            ));
        }
        for absent in next_expected..design {
            missing.push(absent);
        }
        next_expected = design + 1;
        if let Some(record) = current[k].take() {
            writer.write_record(&record).map_err(write_error)?;
        }
        rows += 1;
        last = Some((design, k));
        if let Some((following, record)) = readers[k].next()? {
            if following <= design {
                return Err(dataset_error(
                    &readers[k].path,
                    format!("design {following} follows design {design}: a part must be sorted, each design once"),
                ));
            }
            queue.push(Reverse((following, k)));
            current[k] = Some(record);
        }
    }
    for absent in next_expected..total {
        missing.push(absent);
    }
    let mut buffered = writer
        .into_inner()
        .map_err(|e| dataset_error(partial, format!("cannot write: {e}")))?;
    buffered.flush().map_err(io(partial, "write"))?;
    let file = buffered
        .into_inner()
        .map_err(|e| dataset_error(partial, format!("cannot write: {e}")))?;
    file.sync_all().map_err(io(partial, "sync"))?;
    for part in readers.iter() {
        if part.rows != part.manifest.counts.designs {
            return Err(dataset_error(
                &part.path,
                format!(
                    "holds {} rows but its manifest counts {}: the part is damaged",
                    part.rows, part.manifest.counts.designs
                ),
            ));
        }
    }
    Ok((rows, missing))
}

/// Refuses a part whose spec, case, version or header differs from the reference.
fn check_compatible(reference: &Manifest, header: &[String], part: &Part) -> Result<(), SweepError> {
    let m = &part.manifest;
    let mismatch = if m.spec_hash != reference.spec_hash {
        Some(format!(
            "spec hash {} (the first part has {}): parts of different specs cannot be merged",
            m.spec_hash, reference.spec_hash
        ))
    } else if m.case_sha256 != reference.case_sha256 {
        Some(format!(
            "case hash {} (the first part has {}): the case file changed between parts",
            m.case_sha256, reference.case_sha256
        ))
    } else if m.barchain_version != reference.barchain_version {
        Some(format!(
            "barchain {} (the first part has {}): rerun the parts with one version",
            m.barchain_version, reference.barchain_version
        ))
    } else if part.table.header != header {
        Some(format!("header {:?} differs from the first part's {:?}", part.table.header.join(","), header.join(",")))
    } else {
        None
    };
    match mismatch {
        Some(message) => Err(dataset_error(&part.path, message)),
        None => Ok(()),
    }
}

/// The merged manifest: the first part's, for the whole sweep, with counts and timings summed
/// over the parts (timings are then machine time, not wall time) and backends and adapters
/// joined when they differ.
fn merged_manifest(parts: &[Part], rows: usize) -> Manifest {
    let mut manifest = parts[0].manifest.clone();
    let backends: BTreeSet<&str> = parts.iter().map(|p| p.manifest.backend.as_str()).collect();
    let adapters: BTreeSet<&str> = parts
        .iter()
        .filter_map(|p| p.manifest.adapter.as_deref())
        .collect();
    let mut timings: BTreeMap<String, f64> = BTreeMap::new();
    for part in parts {
        for (phase, seconds) in &part.manifest.timings_s {
            *timings.entry(phase.clone()).or_default() += seconds;
        }
    }
    manifest.backend = backends.into_iter().collect::<Vec<_>>().join("+");
    // A part written before manifests listed `backends` names its backend only.
    manifest.add_backends(parts.iter().flat_map(|p| match p.manifest.backends.is_empty() {
        true => vec![p.manifest.backend.clone()],
        false => p.manifest.backends.clone(),
    }));
    manifest.adapter =
        (!adapters.is_empty()).then(|| adapters.into_iter().collect::<Vec<_>>().join("; "));
    manifest.shard = Shard::WHOLE;
    manifest.counts = Counts {
        designs_total: manifest.counts.designs_total,
        designs: rows,
        flagged: parts.iter().map(|p| p.manifest.counts.flagged).sum(),
        refined: parts.iter().map(|p| p.manifest.counts.refined).sum(),
        modes_checked: parts.iter().map(|p| p.manifest.counts.modes_checked).sum(),
        modes_unconverged: parts.iter().map(|p| p.manifest.counts.modes_unconverged).sum(),
    };
    // Rates over the summed evaluation time of the parts (machine time, like the timings).
    let evaluate = timings.get("evaluate").copied().unwrap_or(0.0).max(f64::MIN_POSITIVE);
    manifest.throughput = BTreeMap::from([("designs_per_s".to_string(), rows as f64 / evaluate)]);
    manifest.timings_s = timings;
    manifest
}
