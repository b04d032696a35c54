//! The hash of the maps' tile keys. The heat and exploration maps look a tile up for every cell they
//! read or paint — the planners, the look-ahead and the sensing do so thousands of times a tick — and
//! the standard map's SipHash, built to resist keys chosen by an attacker, costs more than the lookup.
//! Tile keys are the robot's own cell coordinates, so a multiply-and-mix hash is enough. Nothing
//! depends on the order of the tiles in the table (every export sorts them).

use std::hash::{BuildHasher, Hasher};

/// `HashMap<(i32, i32), _, TileHash>`: the tile tables' hasher.
#[derive(Debug, Clone, Copy, Default)]
pub struct TileHash;

impl BuildHasher for TileHash {
    type Hasher = TileHasher;
    fn build_hasher(&self) -> TileHasher {
        TileHasher(0)
    }
}

/// Folds each integer in with a multiply (Fibonacci hashing), and mixes the high bits down at the end
/// so both the table's bucket bits (low) and its tag bits (high) depend on every input bit.
#[derive(Debug, Clone, Copy, Default)]
pub struct TileHasher(u64);

const K: u64 = 0x9E37_79B9_7F4A_7C15;

impl Hasher for TileHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(8) ^ u64::from(b)).wrapping_mul(K);
        }
    }

    fn write_i32(&mut self, v: i32) {
        self.0 = (self.0.rotate_left(32) ^ u64::from(v as u32)).wrapping_mul(K);
    }

    fn finish(&self) -> u64 {
        // The splitmix64 finaliser.
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::hash::BuildHasher;

    /// Neighbouring tiles (the keys a map really holds) spread over the buckets: in a 64 × 64 block
    /// of keys, the low 12 bits (a 4096-bucket table) take nearly as many values as there are keys,
    /// and so do the top 7 (the table's tags) over their 128 values.
    #[test]
    fn neighbouring_tile_keys_spread_over_buckets_and_tags() {
        let mut low = std::collections::HashSet::new();
        let mut top = std::collections::HashSet::new();
        for c in -32..32 {
            for r in -32..32 {
                let h = TileHash.hash_one((c as i32, r as i32));
                low.insert(h & 0xfff);
                top.insert(h >> 57);
            }
        }
        assert!(low.len() > 2500, "{} distinct low-bit buckets of 4096 keys", low.len());
        assert_eq!(top.len(), 128, "every tag value used");
        assert_ne!(TileHash.hash_one((1i32, 2i32)), TileHash.hash_one((2i32, 1i32)), "the order of the pair counts");
    }
}
