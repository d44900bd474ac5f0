//! The seed mix the fit crate's test binaries share (included by `#[path]`).

/// `seed` unchanged for `offset` 0, else splitmix64 of `seed` and
/// splitmix64 of `offset`: distinct (seed, offset) pairs give unrelated
/// seeds.
pub fn mix_seed(seed: u64, offset: u64) -> u64 {
    fn splitmix64(x: u64) -> u64 {
        let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    if offset == 0 {
        seed
    } else {
        splitmix64(seed ^ splitmix64(offset))
    }
}
