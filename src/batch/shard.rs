//! `--shard I/N`: which jobs one run renders. Job `id` belongs to shard `id mod N` (round robin,
//! so shards of a sweep whose cost grows along it stay balanced); the assignment depends only on
//! the job ids, which are the declaration order of the (deterministic) batch script.

use anyhow::{bail, Result};
use std::fmt;
use std::str::FromStr;

/// One shard of `count`: the jobs whose id is `index` modulo `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard's index, `0 ≤ index < count`.
    pub index: usize,
    /// How many shards the batch is split into.
    pub count: usize,
}

impl Shard {
    /// The whole batch (shard 0 of 1).
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// True when job `id` belongs to this shard.
    pub fn contains(&self, id: usize) -> bool {
        id % self.count == self.index
    }

    /// The shard that job `id` belongs to when the batch is split into `self.count` shards.
    pub fn of(&self, id: usize) -> usize {
        id % self.count
    }

    /// True for the unsharded run.
    pub fn is_all(&self) -> bool {
        self.count == 1
    }
}

impl FromStr for Shard {
    type Err = anyhow::Error;

    /// Parses `I/N` (e.g. `0/4`; the index is 0-based, as `SLURM_ARRAY_TASK_ID` with
    /// `--array=0-3` and Kubernetes' `JOB_COMPLETION_INDEX`).
    fn from_str(s: &str) -> Result<Shard> {
        let Some((i, n)) = s.split_once('/') else {
            bail!(
                "--shard {s}: expected I/N, the 0-based shard index and the shard count (e.g. 0/4)"
            )
        };
        let count: usize = match n.trim().parse() {
            Ok(n) => n,
            Err(_) => bail!("--shard {s}: the shard count {n:?} is not a whole number"),
        };
        if count == 0 {
            bail!("--shard {s}: the shard count must be at least 1");
        }
        let index: usize = match i.trim().parse() {
            Ok(i) => i,
            Err(_) => bail!("--shard {s}: the shard index {i:?} is not a whole number"),
        };
        if index >= count {
            bail!(
                "--shard {s}: the shard index must be in 0..={} (indices start at 0)",
                count - 1
            );
        }
        Ok(Shard { index, count })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_rejects() {
        assert_eq!(
            "2/5".parse::<Shard>().unwrap(),
            Shard { index: 2, count: 5 }
        );
        assert_eq!(" 0 / 1".parse::<Shard>().unwrap(), Shard::ALL);
        for (bad, why) in [
            ("3", "expected I/N"),
            ("4/4", "0..=3"),
            ("0/0", "at least 1"),
            ("-1/4", "not a whole number"),
            ("a/4", "not a whole number"),
            ("1/x", "not a whole number"),
        ] {
            let e = bad.parse::<Shard>().unwrap_err().to_string();
            assert!(e.contains(why) && e.contains(bad), "{bad}: {e}");
        }
    }

    #[test]
    fn shards_partition_the_jobs() {
        for count in 1..7 {
            let mut seen = vec![0; 23];
            for index in 0..count {
                let s = Shard { index, count };
                for (id, n) in seen.iter_mut().enumerate() {
                    if s.contains(id) {
                        *n += 1;
                        assert_eq!(s.of(id), index);
                    }
                }
            }
            assert!(seen.iter().all(|&n| n == 1), "{count}: {seen:?}");
        }
    }
}
