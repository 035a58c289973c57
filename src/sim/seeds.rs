//! Scenario seeds. Training data and closed-loop evaluation draw from disjoint streams, so an
//! evaluation scenario is never one the models were trained on.

/// What a scenario seed is for; each purpose is its own stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeedPurpose {
    Dataset = 1,
    Evaluation = 2,
}

/// SplitMix64 finaliser: a cheap, well-mixed 64-bit hash.
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of scenario `index` of class `class` (target or obstacle type) drawn from `base`.
pub fn scenario_seed(purpose: SeedPurpose, base: u64, class: usize, index: usize) -> u64 {
    mix64(mix64(mix64(base ^ ((purpose as u64) << 56)) ^ class as u64) ^ index as u64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn streams_do_not_overlap() {
        let train: HashSet<u64> = (0..2000).map(|i| scenario_seed(SeedPurpose::Dataset, 1, i % 7, i)).collect();
        let eval: HashSet<u64> = (0..2000).map(|i| scenario_seed(SeedPurpose::Evaluation, 1, i % 7, i)).collect();
        assert_eq!(train.len(), 2000);
        assert!(train.is_disjoint(&eval));
    }
}
