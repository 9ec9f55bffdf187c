//! Deterministic k-fold assignment.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};

/// Fold of each of `n` demos: a seeded shuffle, then position mod `k`, so fold sizes
/// differ by at most one. Needs `n ≥ k` and at least 2 training demos per fold.
pub fn assign_folds(n: usize, k: usize, seed: u64) -> Result<Vec<usize>> {
    if k < 2 {
        return Err(Error::arg(
            "--folds",
            format!("must be at least 2, got {k}"),
        ));
    }
    if n < k || n - n.div_ceil(k) < 2 {
        return Err(Error::arg(
            "--folds",
            format!("{k} folds need more kept demos than {n} (each fold trains on at least 2)"),
        ));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(super::derive_seed(seed, super::STREAM_FOLDS, 0));
    let mut order: Vec<usize> = (0..n).collect();
    // Fisher-Yates with an explicit bounded draw (independent of rand's shuffle internals).
    for i in (1..n).rev() {
        let j = (rand::Rng::next_u64(&mut rng) % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    let mut fold = vec![0; n];
    for (pos, &d) in order.iter().enumerate() {
        fold[d] = pos % k;
    }
    Ok(fold)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folds_partition_evenly_and_depend_only_on_seed() {
        let f = assign_folds(23, 5, 9).unwrap();
        let mut sizes = [0; 5];
        for &x in &f {
            sizes[x] += 1;
        }
        assert_eq!(sizes.iter().sum::<usize>(), 23);
        assert!(sizes.iter().all(|&s| s == 4 || s == 5), "{sizes:?}");
        assert_eq!(f, assign_folds(23, 5, 9).unwrap());
        assert_ne!(f, assign_folds(23, 5, 10).unwrap());
        assert!(assign_folds(3, 5, 0).is_err());
        assert!(assign_folds(3, 2, 0).is_err());
        assert!(assign_folds(4, 2, 0).is_ok());
    }
}
