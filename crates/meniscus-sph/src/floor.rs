//! ⌊x⌋ without the libm call that `f32::floor` becomes on the baseline x86-64 target (no SSE4.1 rounding): the
//! grid lookups of the volume maps and the MAC grid call it per sample.

use crate::{Real, Vec3};

/// ⌊v⌋, exact for |v| < 2²³ (every grid index here); 0 for NaN.
#[inline]
pub(crate) fn floor(v: Real) -> Real {
    let t = v as i32 as Real;
    if t > v { t - 1.0 } else { t }
}

/// [`floor`] per component.
#[inline]
pub(crate) fn floor3(v: Vec3) -> Vec3 {
    Vec3::new(floor(v.x), floor(v.y), floor(v.z))
}

#[cfg(test)]
mod tests {
    #[test]
    fn matches_the_library_floor() {
        for v in [-3.5f32, -3.0, -0.25, -0.0, 0.0, 0.25, 1.0, 1.999_999, 2.5, 1.0e6 + 0.5, -1.0e6 - 0.5] {
            assert_eq!(super::floor(v), v.floor(), "{v}");
        }
    }
}
