//! Shards: a deterministic 1/N of a sweep's design indices, from `--shard I/N` or a SLURM array
//! task.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::{setting_error, SweepError};

/// A deterministic 1/N of the designs: the global indices `i` with `i % count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard's number, `0 ≤ index < count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// All designs (shard 0 of 1).
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N` as given to `--shard`.
    pub fn parse(text: &str) -> Result<Shard, SweepError> {
        let refuse = || setting_error("--shard", text, "write I/N with 0 ≤ I < N, e.g. 0/4");
        let (index, count) = text.split_once('/').ok_or_else(refuse)?;
        let index = index.trim().parse().map_err(|_| refuse())?;
        let count = count.trim().parse().map_err(|_| refuse())?;
        Shard::checked(index, count).ok_or_else(refuse)
    }

    /// The shard of a SLURM array task, from `SLURM_ARRAY_TASK_ID` and `SLURM_ARRAY_TASK_COUNT`
    /// (the index counts from `SLURM_ARRAY_TASK_MIN` when that is set, so `--array=1-8` works);
    /// `None` outside an array job.
    pub fn from_env() -> Result<Option<Shard>, SweepError> {
        Shard::from_vars(|name| std::env::var(name).ok())
    }

    /// [`Shard::from_env`] with the variables looked up through `var`.
    pub fn from_vars(var: impl Fn(&str) -> Option<String>) -> Result<Option<Shard>, SweepError> {
        const ID: &str = "SLURM_ARRAY_TASK_ID";
        const COUNT: &str = "SLURM_ARRAY_TASK_COUNT";
        const MIN: &str = "SLURM_ARRAY_TASK_MIN";
        let Some(id_text) = var(ID) else {
            return Ok(None);
        };
        let number = |name: &str, text: &str| {
            text.trim()
                .parse::<usize>()
                .map_err(|_| setting_error(name, text, "must be a non-negative integer"))
        };
        let id = number(ID, &id_text)?;
        let count_text = var(COUNT).ok_or_else(|| {
            setting_error(
                COUNT,
                "(unset)",
                "must be set with SLURM_ARRAY_TASK_ID, or pass --shard I/N",
            )
        })?;
        let count = number(COUNT, &count_text)?;
        let min = match var(MIN) {
            Some(text) => number(MIN, &text)?,
            None => 0,
        };
        id.checked_sub(min)
            .and_then(|index| Shard::checked(index, count))
            .map(Some)
            .ok_or_else(|| {
                setting_error(
                    ID,
                    &id_text,
                    &format!(
                        "task {id} − SLURM_ARRAY_TASK_MIN ({min}) must lie in 0..{count}: use a contiguous --array, or pass --shard I/N"
                    ),
                )
            })
    }

    fn checked(index: usize, count: usize) -> Option<Shard> {
        (count > 0 && index < count).then_some(Shard { index, count })
    }

    /// Whether global design `design` belongs to this shard.
    pub fn contains(&self, design: usize) -> bool {
        design % self.count == self.index
    }

    /// The global indices of this shard among `total` designs, ascending.
    pub fn indices(&self, total: usize) -> impl Iterator<Item = usize> {
        (self.index..total).step_by(self.count)
    }

    /// How many of `total` designs belong to this shard.
    pub fn len_of(&self, total: usize) -> usize {
        total.saturating_sub(self.index).div_ceil(self.count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}
