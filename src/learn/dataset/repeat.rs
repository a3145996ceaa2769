//! Weighting drives by repetition: the training drives of a rare scene can come several times
//! in every epoch, as if each had been recorded that many times, so that the scene weighs more
//! in the loss (docs/design.md section 3, "Training set weights"). Validation is never
//! repeated: early stopping and the choice of model see the drives as they are.

use super::{DatasetError, SampleSet, Selection};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// `PATTERN=N`: the training drives whose bag's directory name matches the glob PATTERN
/// (`slope_*`) come N times in every epoch, N from 1 to [`MAX_REPEAT`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct RepeatRule {
    pattern: glob::Pattern,
    times: usize,
}

/// The most times a drive may repeat: an epoch's index list grows with it, and a weight past
/// this is a typo, not a weighting.
pub const MAX_REPEAT: usize = 1000;

impl std::str::FromStr for RepeatRule {
    type Err = String;

    fn from_str(text: &str) -> Result<RepeatRule, String> {
        let (pattern, times) = text.rsplit_once('=').ok_or_else(|| format!("repeat {text:?}: expected PATTERN=N (slope_*=3)"))?;
        let pattern = glob::Pattern::new(pattern).map_err(|e| format!("repeat {text:?}: the pattern: {e}"))?;
        match times.parse::<usize>() {
            Ok(times) if (1..=MAX_REPEAT).contains(&times) => Ok(RepeatRule { pattern, times }),
            _ => Err(format!("repeat {text:?}: N must be a whole number of times from 1 to {MAX_REPEAT}")),
        }
    }
}

impl TryFrom<String> for RepeatRule {
    type Error = String;

    fn try_from(text: String) -> Result<RepeatRule, String> {
        text.parse()
    }
}

impl From<RepeatRule> for String {
    fn from(rule: RepeatRule) -> String {
        format!("{}={}", rule.pattern, rule.times)
    }
}

/// How many times each of `bags` comes in an epoch under `rules`: the last rule whose pattern
/// matches the bag's directory name decides (as a later params layer overrides an earlier
/// one); 1 where none does. A rule that matches none of the bags is an error: a misspelt
/// pattern would otherwise weigh nothing without a word.
pub fn repeats(rules: &[RepeatRule], bags: &[PathBuf]) -> Result<Vec<usize>, DatasetError> {
    let name = |bag: &PathBuf| bag.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    if let Some(unmatched) = rules.iter().find(|rule| !bags.iter().any(|bag| rule.pattern.matches(&name(bag)))) {
        return Err(DatasetError::RepeatUnmatched(String::from(unmatched.clone())));
    }
    Ok(bags.iter().map(|bag| rules.iter().rev().find(|rule| rule.pattern.matches(&name(bag))).map_or(1, |rule| rule.times)).collect())
}

impl<'a> Selection<'a> {
    /// `set`, the concatenation of drives of `drive_samples[k]` samples each, with drive k's
    /// samples `repeats[k]` times, each time as itself.
    pub fn repeated(set: &'a dyn SampleSet, drive_samples: &[usize], repeats: &[usize]) -> Selection<'a> {
        debug_assert_eq!(drive_samples.len(), repeats.len());
        debug_assert_eq!(drive_samples.iter().sum::<usize>(), set.len());
        let mut indices = Vec::with_capacity(drive_samples.iter().zip(repeats).map(|(n, r)| n * r).sum());
        let mut start = 0;
        for (&n, &times) in drive_samples.iter().zip(repeats) {
            for _ in 0..times {
                indices.extend(start..start + n);
            }
            start += n;
        }
        Selection { set, indices }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::dataset::Sample;
    use std::borrow::Cow;

    fn rules(texts: &[&str]) -> Vec<RepeatRule> {
        texts.iter().map(|t| t.parse().unwrap()).collect()
    }

    fn bags(names: &[&str]) -> Vec<PathBuf> {
        names.iter().map(|n| PathBuf::from("out/s101/train").join(n)).collect()
    }

    #[test]
    fn the_last_matching_rule_decides_and_other_drives_come_once() {
        let drives = bags(&["slope_s101_d00", "slope_s101_d01", "stairs_s101_d00", "city_s101_d03"]);
        assert_eq!(repeats(&rules(&["slope_*=6"]), &drives).unwrap(), [6, 6, 1, 1]);
        assert_eq!(repeats(&rules(&["s*=2", "slope_*=6"]), &drives).unwrap(), [6, 6, 2, 1]);
        assert_eq!(repeats(&rules(&["slope_*=6", "s*=2"]), &drives).unwrap(), [2, 2, 2, 1]);
        assert_eq!(repeats(&[], &drives).unwrap(), [1, 1, 1, 1]);
    }

    #[test]
    fn a_rule_that_matches_no_drive_or_does_not_parse_is_refused() {
        let err = repeats(&rules(&["slpoe_*=6"]), &bags(&["slope_s101_d00"])).unwrap_err();
        assert_eq!(err.to_string(), "repeat \"slpoe_*=6\" matches none of the training drives' bags");
        for (text, why) in [
            ("slope_*", "expected PATTERN=N"),
            ("slope_*=0", "from 1 to 1000"),
            ("slope_*=1.5", "from 1 to 1000"),
            ("slope_*=1001", "from 1 to 1000"),
            ("slope_[=3", "the pattern"),
        ] {
            let err = text.parse::<RepeatRule>().unwrap_err();
            assert!(err.contains(why), "{text}: {err}");
        }
    }

    #[test]
    fn a_rule_reads_and_writes_as_its_text() {
        let rule: RepeatRule = serde_json::from_str("\"slope_*=6\"").unwrap();
        assert_eq!(serde_json::to_string(&rule).unwrap(), "\"slope_*=6\"");
        assert!(serde_json::from_str::<RepeatRule>("\"slope_*=none\"").is_err());
    }

    /// A set whose sample i has the one-cell demonstration `[i]`.
    struct Numbered(usize);

    impl SampleSet for Numbered {
        fn len(&self) -> usize {
            self.0
        }

        fn get(&self, i: usize) -> Result<Cow<'_, Sample>, DatasetError> {
            let spec = crate::grid::GridSpec { rows: 1, cols: 1, resolution: 1.0 };
            let features = crate::grid::FeatureGrid::empty(Default::default(), spec);
            Ok(Cow::Owned(Sample { features, demo: vec![i], demo_path: Vec::new(), truth: None, corner_cases: None }))
        }
    }

    #[test]
    fn each_drive_comes_as_often_as_its_repeat_and_as_itself() {
        let set = Numbered(5);
        let repeated = Selection::repeated(&set, &[2, 3], &[3, 1]);
        let which: Vec<usize> = (0..repeated.len()).map(|i| repeated.get(i).unwrap().demo[0]).collect();
        assert_eq!(which, [0, 1, 0, 1, 0, 1, 2, 3, 4]);
    }
}
