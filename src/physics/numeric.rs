//! Rounding without a libm call. The crate is built for the x86-64 baseline, which has no
//! rounding instruction (SSE4.1's `roundsd`), so `f64::floor` is a function call; these take a
//! truncating conversion instead, in the few places a hot loop rounds.

/// ⌊x⌋ as an integer (NaN gives 0, ±∞ and values beyond the range saturate).
#[inline(always)]
pub fn floor_i64(x: f64) -> i64 {
    let i = x as i64;
    i - ((i as f64) > x) as i64
}

/// ⌊x⌋, exactly `x.floor()` for every input, NaN and ±∞ included.
#[inline(always)]
pub fn floor(x: f64) -> f64 {
    // From 2^52 on every f64 is an integer already (and ±∞, NaN fail the test and pass).
    if x.abs() < 4_503_599_627_370_496.0 {
        // The sign for −0, whose floor is −0.
        (floor_i64(x) as f64).copysign(x)
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_is_libms_floor() {
        let special = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.0 - f64::EPSILON,
            -1e-300,
            2.5e15,
            -2.5e15,
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            9.1e18,
            -9.3e18,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            f64::MIN,
        ];
        let mut x = -1234.5678f64;
        let sweep = std::iter::from_fn(|| {
            x += 0.173_205_080_756_887_72;
            (x < 1234.0).then_some(x)
        });
        for v in special.into_iter().chain(sweep) {
            assert_eq!(floor(v).to_bits(), v.floor().to_bits(), "{v:e}");
            if v.abs() < 9e18 {
                assert_eq!(floor_i64(v) as f64, v.floor(), "{v:e}");
            }
        }
        assert!(floor(f64::NAN).is_nan());
        assert_eq!(floor_i64(f64::NAN), 0);
    }
}
