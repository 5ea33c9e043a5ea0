//! `--resume` on a dataset that is already complete: a no-op success when `OUT` holds this very
//! run (same spec hash, same shard, every design), so a requeued or rerun SLURM task that had
//! finished succeeds at once; refused, never overwritten, when `OUT` holds something else.

use std::path::Path;

use super::dataset::RunIdentity;
use super::manifest::{manifest_path, partial_path, Manifest};
use super::SweepError;

/// The manifest of `out` when it is the complete dataset of `identity`; `None` when there is
/// no `OUT`, or an `OUT.partial` to continue.
///
/// Refuses an `OUT` without a manifest, or whose manifest names another spec, another shard or
/// fewer designs than the shard has.
pub fn finished_dataset(
    out: &Path,
    identity: &RunIdentity,
) -> Result<Option<Manifest>, SweepError> {
    if !out.exists() || partial_path(out).exists() {
        return Ok(None);
    }
    let refuse = |what: String| {
        SweepError::Dataset {
        path: out.to_path_buf(),
        message: format!("exists and {what}: not overwriting it; choose another --out, or delete it to run again"),
    }
    };
    let path = manifest_path(out);
    if !path.exists() {
        return Err(refuse(format!("has no manifest ({})", path.display())));
    }
    let manifest = Manifest::read(&path)?;
    let expected = identity.shard.len_of(manifest.counts.designs_total);
    if manifest.spec_hash != identity.spec_hash {
        Err(refuse(format!(
            "belongs to spec hash {} (this spec has {})",
            manifest.spec_hash, identity.spec_hash
        )))
    } else if manifest.shard != identity.shard {
        Err(refuse(format!(
            "holds shard {} (this run is shard {})",
            manifest.shard, identity.shard
        )))
    } else if manifest.counts.designs != expected {
        Err(refuse(format!(
            "holds {} of the shard's {expected} designs",
            manifest.counts.designs
        )))
    } else {
        Ok(Some(manifest))
    }
}
