//! Which objects one worker labels: shard `I` of `N` holds the objects whose position `k` in
//! the batch's object list has `k mod N = I`, so shards stay balanced whatever the list's order
//! of sizes, and a shard's objects do not depend on how many other shards run.

use crate::DatasetError;

/// Shard `index` of `count` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Shard {
    index: usize,
    count: usize,
}

impl Shard {
    /// Shard `index` of `count`.
    ///
    /// # Errors
    /// [`DatasetError::Invalid`] unless `count >= 1` and `index < count`.
    pub fn new(index: usize, count: usize) -> Result<Self, DatasetError> {
        if count == 0 || index >= count {
            return Err(DatasetError::Invalid {
                field: "shard",
                expected: "I/N with N >= 1 and 0 <= I < N",
                got: format!("{index}/{count}"),
            });
        }
        Ok(Self { index, count })
    }

    /// The whole batch as one shard (0 of 1).
    pub fn whole() -> Self {
        Self { index: 0, count: 1 }
    }

    /// Parses `I/N` (0-based `I`).
    ///
    /// ```
    /// use grasp_dataset::Shard;
    /// let s = Shard::parse("2/4")?;
    /// assert_eq!((s.index(), s.count()), (2, 4));
    /// assert!(Shard::parse("4/4").is_err());
    /// # Ok::<(), grasp_dataset::DatasetError>(())
    /// ```
    ///
    /// # Errors
    /// [`DatasetError::Invalid`] for anything else, or an index out of range.
    pub fn parse(text: &str) -> Result<Self, DatasetError> {
        let bad = || DatasetError::Invalid {
            field: "shard",
            expected: "I/N with N >= 1 and 0 <= I < N (e.g. 0/4)",
            got: format!("{text:?}"),
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let i: usize = i.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        Self::new(i, n)
    }

    /// The shard an array job's environment names, read through `var` (e.g.
    /// `|k| std::env::var(k).ok()`): Slurm's `SLURM_ARRAY_TASK_ID` and
    /// `SLURM_ARRAY_TASK_COUNT` (the index taken from `SLURM_ARRAY_TASK_MIN`, so `--array=1-4`
    /// is shards 0-3 of 4), else a Kubernetes Indexed Job's `JOB_COMPLETION_INDEX` with
    /// `count` (the Job's `completions`, which the pod's environment does not carry). `None`
    /// when neither engine's variables are set.
    ///
    /// ```
    /// use grasp_dataset::Shard;
    /// let env = |k: &str| match k {
    ///     "SLURM_ARRAY_TASK_ID" => Some("3".to_string()),
    ///     "SLURM_ARRAY_TASK_MIN" => Some("1".to_string()),
    ///     "SLURM_ARRAY_TASK_COUNT" => Some("4".to_string()),
    ///     _ => None,
    /// };
    /// assert_eq!(Shard::from_env(env, None)?, Some(Shard::new(2, 4)?));
    /// let k8s = |k: &str| (k == "JOB_COMPLETION_INDEX").then(|| "1".to_string());
    /// assert_eq!(Shard::from_env(k8s, Some(8))?, Some(Shard::new(1, 8)?));
    /// assert!(Shard::from_env(k8s, None).is_err()); // the count must be given
    /// # Ok::<(), grasp_dataset::DatasetError>(())
    /// ```
    ///
    /// # Errors
    /// [`DatasetError::Invalid`] for a variable that is not a number, an index out of range,
    /// or `JOB_COMPLETION_INDEX` without `count`.
    pub fn from_env(
        var: impl Fn(&str) -> Option<String>,
        count: Option<usize>,
    ) -> Result<Option<Self>, DatasetError> {
        let number = |name: &'static str| -> Result<Option<usize>, DatasetError> {
            match var(name) {
                None => Ok(None),
                Some(v) => v
                    .trim()
                    .parse()
                    .map(Some)
                    .map_err(|_| DatasetError::Invalid {
                        field: name,
                        expected: "a non-negative integer",
                        got: format!("{v:?}"),
                    }),
            }
        };
        if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
            let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let n = match number("SLURM_ARRAY_TASK_COUNT")? {
                Some(n) => n,
                None => count.ok_or(DatasetError::Invalid {
                    field: "SLURM_ARRAY_TASK_COUNT",
                    expected: "set beside SLURM_ARRAY_TASK_ID, or the shard count given",
                    got: "unset".into(),
                })?,
            };
            let index = id.checked_sub(min).ok_or(DatasetError::Invalid {
                field: "SLURM_ARRAY_TASK_ID",
                expected: "at least SLURM_ARRAY_TASK_MIN",
                got: format!("{id} < {min}"),
            })?;
            return Self::new(index, n).map(Some);
        }
        if let Some(index) = number("JOB_COMPLETION_INDEX")? {
            let n = count.ok_or(DatasetError::Invalid {
                field: "shard count",
                expected: "given with JOB_COMPLETION_INDEX (the Indexed Job's completions)",
                got: "none".into(),
            })?;
            return Self::new(index, n).map(Some);
        }
        Ok(None)
    }

    /// The shard's index `I`.
    pub fn index(self) -> usize {
        self.index
    }

    /// The number of shards `N`.
    pub fn count(self) -> usize {
        self.count
    }

    /// Whether the object at position `k` of the batch's list is this shard's.
    pub fn holds(self, k: usize) -> bool {
        k % self.count == self.index
    }

    /// The shard's file stem, `shard-IIIII-of-NNNNN`.
    pub fn file_stem(self) -> String {
        format!("shard-{:05}-of-{:05}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_objects() {
        for n in 1..6 {
            for k in 0..40 {
                let owners = (0..n)
                    .filter(|&i| Shard::new(i, n).unwrap().holds(k))
                    .count();
                assert_eq!(owners, 1);
            }
        }
        assert_eq!(
            Shard::new(2, 4).unwrap().file_stem(),
            "shard-00002-of-00004"
        );
    }

    #[test]
    fn bad_shards_are_named() {
        for bad in ["", "3", "a/4", "4/4", "1/0", "-1/3"] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(e.to_string().starts_with("shard must be I/N"), "{bad}: {e}");
        }
        let env = |k: &str| (k == "SLURM_ARRAY_TASK_ID").then(|| "x".to_string());
        let e = Shard::from_env(env, None).unwrap_err();
        assert!(e.to_string().contains("SLURM_ARRAY_TASK_ID"), "{e}");
        assert_eq!(Shard::from_env(|_| None, Some(3)).unwrap(), None);
    }
}
