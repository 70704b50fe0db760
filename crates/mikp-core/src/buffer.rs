//! Buffers whose size comes from the caller (a sample count, the rows of a batch).
//!
//! Every such buffer is sized here: the byte count is computed without overflow and the memory
//! is reserved fallibly (`try_reserve_exact`) before anything is written, so an absurd count is
//! an [`Error::Allocation`] that names the argument and the bytes it would need, never an
//! abort of the process.

use crate::error::{Error, Result};

/// An empty vector with room for `count` values of `T`; `what` names the caller's argument in
/// the error when `count` values do not fit in memory.
pub fn with_capacity<T>(what: &str, count: u128) -> Result<Vec<T>> {
    let bytes = count.saturating_mul(std::mem::size_of::<T>() as u128);
    let refused = || Error::Allocation { what: what.to_string(), bytes };
    let count = usize::try_from(count).map_err(|_| refused())?;
    if bytes > isize::MAX as u128 {
        return Err(refused());
    }
    let mut v = Vec::new();
    v.try_reserve_exact(count).map_err(|_| refused())?;
    Ok(v)
}

/// `count` copies of `value`, allocated as by [`with_capacity`].
pub fn filled<T: Clone>(what: &str, count: u128, value: T) -> Result<Vec<T>> {
    let mut v = with_capacity(what, count)?;
    v.resize(count as usize, value); // fits: `with_capacity` reserved it
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absurd_counts_are_errors_with_the_bytes() {
        match with_capacity::<f64>("qs", 10u128.pow(13) * 23) {
            Err(Error::Allocation { what, bytes }) => {
                assert_eq!(what, "qs");
                assert_eq!(bytes, 10u128.pow(13) * 23 * 8);
            }
            other => panic!("expected an allocation error, got {other:?}"),
        }
        assert!(matches!(filled("m", u128::MAX, 0.0), Err(Error::Allocation { .. })));
        assert_eq!(filled("m", 3, 1.5).unwrap(), vec![1.5; 3]);
    }
}
