//! Mass classes and the per-class majorants.

/// Masses 1..=`EXACT` have their own class; above, factor-2 classes.
pub const EXACT: u64 = 16;

/// The class layout: index of a mass and the mass range of a class.
#[derive(Debug, Clone, Copy, Default)]
pub struct MassClasses;

impl MassClasses {
    /// Class of an integer mass m ≥ 1.
    #[inline]
    pub fn of(m: u64) -> usize {
        if m <= EXACT {
            (m - 1) as usize
        } else {
            // (16·2^g, 16·2^{g+1}]  →  EXACT + g
            let q = (m - 1) / EXACT; // ≥ 1
            EXACT as usize + (63 - q.leading_zeros()) as usize
        }
    }

    /// The inclusive mass range `[lo, hi]` of class `c`.
    pub fn range(c: usize) -> (f64, f64) {
        if c < EXACT as usize {
            let m = (c + 1) as f64;
            (m, m)
        } else {
            let g = (c - EXACT as usize) as i32;
            let lo = EXACT as f64 * 2f64.powi(g) + 1.0;
            let hi = EXACT as f64 * 2f64.powi(g + 1);
            (lo, hi)
        }
    }

    /// Number of classes needed for masses up to `max_mass`.
    pub fn count_for(max_mass: u64) -> usize {
        Self::of(max_mass.max(1)) + 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_mass_lies_in_its_class_range() {
        for m in 1..5000u64 {
            let (lo, hi) = MassClasses::range(MassClasses::of(m));
            assert!(lo <= m as f64 && m as f64 <= hi, "m = {m}");
        }
        assert_eq!(MassClasses::of(16), 15);
        assert_eq!(MassClasses::of(17), 16);
        assert_eq!(MassClasses::of(32), 16);
        assert_eq!(MassClasses::of(33), 17);
    }
}
