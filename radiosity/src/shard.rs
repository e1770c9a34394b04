//! Part `K` of `N`: a split of a list of work (a render's VPL list, a study's work units) into
//! disjoint parts, for batch schedulers (Slurm arrays, Kubernetes indexed jobs, `xargs -P`).

use crate::error::{Error, Result};
use std::fmt;
use std::str::FromStr;

/// Part `index + 1` of `count` (written `K/N` with `K = index + 1`).
///
/// ```
/// use radiosity::shard::Shard;
/// let s: Shard = "2/3".parse().unwrap();
/// assert_eq!((s.number(), s.count()), (2, 3));
/// assert_eq!((0..7).filter(|&i| s.contains(i)).collect::<Vec<_>>(), vec![1, 4]);
/// assert!("0/3".parse::<Shard>().is_err() && "4/3".parse::<Shard>().is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Shard {
    index: u32,
    count: u32,
}

impl Shard {
    /// The whole work list: part 1 of 1.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Part `number` of `count`; an error unless `1 ≤ number ≤ count`.
    pub fn new(number: u32, count: u32) -> Result<Shard> {
        if number == 0 || number > count {
            return Err(Error::InvalidSetting {
                name: "shard",
                reason: format!("need K/N with 1 ≤ K ≤ N (got {number}/{count})"),
            });
        }
        Ok(Shard {
            index: number - 1,
            count,
        })
    }

    /// `K`: the part's number, from 1.
    pub fn number(self) -> u32 {
        self.index + 1
    }

    /// `N`: the number of parts.
    pub fn count(self) -> u32 {
        self.count
    }

    /// The part's range of `len` items cut into `N` contiguous ranges of equal length (±1):
    /// the ranges of parts `1…N` tile `0..len` in order.
    ///
    /// ```
    /// use radiosity::shard::Shard;
    /// let r: Vec<_> = (1..=3).map(|k| Shard::new(k, 3).unwrap().range(10)).collect();
    /// assert_eq!(r, vec![0..3, 3..6, 6..10]);
    /// ```
    pub fn range(self, len: usize) -> std::ops::Range<usize> {
        // In u128: `len × N` overflows u64 for lists near u64::MAX.
        let at = |k: u32| (len as u128 * u128::from(k) / u128::from(self.count)) as usize;
        at(self.index)..at(self.index + 1)
    }

    /// Whether work unit `unit` (its index in the study's list) belongs to this part.
    pub fn contains(self, unit: usize) -> bool {
        unit % self.count as usize == self.index as usize
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.number(), self.count)
    }
}

impl FromStr for Shard {
    type Err = Error;

    /// `K/N` in decimal digits only (no sign, no spaces), `1 ≤ K ≤ N`.
    fn from_str(s: &str) -> Result<Shard> {
        let bad = || Error::InvalidSetting {
            name: "shard",
            reason: format!("'{s}' is not K/N with 1 ≤ K ≤ N (e.g. 2/8)"),
        };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let digits = |t: &str| !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit());
        if !digits(k) || !digits(n) {
            return Err(bad());
        }
        let k: u32 = k.parse().map_err(|_| bad())?;
        let n: u32 = n.parse().map_err(|_| bad())?;
        Shard::new(k, n).map_err(|_| bad())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_are_disjoint_and_cover_every_unit() {
        for n in 1..=9u32 {
            let parts: Vec<Shard> = (1..=n).map(|k| Shard::new(k, n).unwrap()).collect();
            for unit in 0..50 {
                assert_eq!(parts.iter().filter(|p| p.contains(unit)).count(), 1);
            }
        }
    }

    #[test]
    fn ranges_tile_the_list() {
        for len in [0usize, 1, 7, 1000, usize::MAX] {
            for n in [1u32, 2, 3, 4, 7, 64] {
                let mut end = 0;
                for k in 1..=n {
                    let r = Shard::new(k, n).unwrap().range(len);
                    assert_eq!(r.start, end);
                    assert!(r.len() as u128 * u128::from(n) <= len as u128 + u128::from(n));
                    end = r.end;
                }
                assert_eq!(end, len);
            }
        }
    }

    #[test]
    fn parsing_is_strict() {
        for bad in [
            "",
            "1",
            "/3",
            "1/",
            "0/3",
            "4/3",
            "1/0",
            "-1/3",
            "+1/3",
            " 1/3",
            "1/3 ",
            "1.0/3",
            "1/3/4",
            "a/b",
            "99999999999/99999999999",
        ] {
            assert!(bad.parse::<Shard>().is_err(), "{bad:?} accepted");
        }
        assert_eq!("3/3".parse::<Shard>().unwrap().to_string(), "3/3");
        assert_eq!("1/1".parse::<Shard>().unwrap(), Shard::WHOLE);
    }
}
