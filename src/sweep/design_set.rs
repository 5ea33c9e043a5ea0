//! Compact ascending sets of design indices (a shard's, the completed ones of a resumable
//! dataset, the missing ones of a merge), stored as arithmetic runs.

use std::fmt;

use serde::{Deserialize, Serialize};

/// An arithmetic run `first, first + step, …, last` of design indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
struct Run(usize, usize, usize);

/// An ascending set of design indices, stored as arithmetic runs (a shard's indices, or a whole
/// range, take one run). Serialised as `[[first, last, step], …]`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "Vec<Run>", into = "Vec<Run>")]
pub struct DesignSet {
    runs: Vec<Run>,
}

impl DesignSet {
    /// Adds `design`, which must be greater than every member; returns false (and adds nothing)
    /// otherwise.
    pub fn push(&mut self, design: usize) -> bool {
        if let Some(run) = self.runs.last_mut() {
            if design <= run.1 {
                return false;
            }
            if run.0 == run.1 {
                *run = Run(run.0, design, design - run.0);
                return true;
            }
            if design - run.1 == run.2 {
                run.1 = design;
                return true;
            }
        }
        self.runs.push(Run(design, design, 1));
        true
    }

    /// Whether `design` is a member.
    pub fn contains(&self, design: usize) -> bool {
        let k = self.runs.partition_point(|run| run.1 < design);
        self.runs.get(k).is_some_and(|&Run(first, _, step)| {
            design >= first && (design - first).is_multiple_of(step)
        })
    }

    /// Number of members.
    pub fn len(&self) -> usize {
        self.runs
            .iter()
            .map(|&Run(first, last, step)| (last - first) / step + 1)
            .sum()
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// The greatest member.
    pub fn last(&self) -> Option<usize> {
        self.runs.last().map(|run| run.1)
    }

    /// The members, ascending.
    pub fn iter(&self) -> impl Iterator<Item = usize> + '_ {
        self.runs
            .iter()
            .flat_map(|&Run(first, last, step)| (first..=last).step_by(step))
    }
}

impl FromIterator<usize> for DesignSet {
    /// Collects ascending indices (any index not above the previous one is skipped).
    fn from_iter<I: IntoIterator<Item = usize>>(iter: I) -> Self {
        let mut set = DesignSet::default();
        for design in iter {
            set.push(design);
        }
        set
    }
}

impl TryFrom<Vec<Run>> for DesignSet {
    type Error = String;

    fn try_from(runs: Vec<Run>) -> Result<Self, String> {
        let mut previous: Option<usize> = None;
        for &Run(first, last, step) in &runs {
            if step == 0 || last < first || (last - first) % step != 0 {
                return Err(format!("malformed run [{first}, {last}, {step}]"));
            }
            if previous.is_some_and(|p| first <= p) {
                return Err(format!(
                    "run [{first}, {last}, {step}] is not above the previous run"
                ));
            }
            previous = Some(last);
        }
        Ok(DesignSet { runs })
    }
}

impl From<DesignSet> for Vec<Run> {
    fn from(set: DesignSet) -> Self {
        set.runs
    }
}

impl fmt::Display for DesignSet {
    /// Lists the runs, e.g. `0-9, 12, 15-27 step 3` (the first 20 runs, then a count).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const SHOWN: usize = 20;
        let mut parts: Vec<String> = self
            .runs
            .iter()
            .take(SHOWN)
            .map(|&Run(first, last, step)| match (last - first, step) {
                (0, _) => first.to_string(),
                (_, 1) => format!("{first}-{last}"),
                _ => format!("{first}-{last} step {step}"),
            })
            .collect();
        if self.runs.len() > SHOWN {
            parts.push(format!("… ({} runs in all)", self.runs.len()));
        }
        f.write_str(&parts.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::Shard;

    #[test]
    fn a_shard_is_stored_as_one_run_and_answers_membership() {
        let set: DesignSet = Shard { index: 2, count: 5 }.indices(1000).collect();
        assert_eq!(
            serde_json::to_string(&set).ok().as_deref(),
            Some("[[2,997,5]]")
        );
        assert_eq!(set.len(), 200);
        assert!(set.contains(997) && set.contains(2) && !set.contains(3) && !set.contains(1002));
        assert_eq!(set.iter().nth(3), Some(17));
    }

    #[test]
    fn design_sets_refuse_descending_pushes_and_malformed_runs() {
        let mut set = DesignSet::default();
        assert!(set.push(4) && set.push(9) && !set.push(9) && !set.push(1));
        assert_eq!(set.iter().collect::<Vec<_>>(), [4, 9]);
        for bad in ["[[5,3,1]]", "[[0,4,3]]", "[[0,4,0]]", "[[0,4,2],[3,3,1]]"] {
            assert!(serde_json::from_str::<DesignSet>(bad).is_err(), "{bad}");
        }
    }
}
