//! Exact `floor` / `ceil` without the libm call: the baseline x86-64
//! target has no SSE4.1 `roundsd`, so `f64::floor` is a function call in
//! the encoder's hot loop (≈ 6 % of a fast-forwarded run). These give the
//! same results bit for bit:
//!
//! ```text
//!  floor_i64(x) == x.floor() as i64   every f64 (NaN → 0, saturating)
//!  ceil_f64(x)  == x.ceil()           every f64 except −0.0 results (+0.0; equal under ==)
//! ```
//!
//! Rule: below 2⁵² in magnitude truncation toward zero (`as i64`) is
//! exact and differs from the floor (ceil) by one for negative (positive)
//! non-integers; at or above 2⁵² every f64 is an integer already.

/// 2⁵²: every f64 at least this large in magnitude is an integer.
const INTEGRAL: f64 = 4_503_599_627_370_496.0;

/// `x.floor() as i64`, without the libm call.
#[inline]
pub(crate) fn floor_i64(x: f64) -> i64 {
    let i = x as i64;
    if (i as f64) > x {
        i.saturating_sub(1)
    } else {
        i
    }
}

/// `x.ceil()`, without the libm call (a result of −0.0 comes out +0.0).
#[inline]
pub(crate) fn ceil_f64(x: f64) -> f64 {
    if x.abs() < INTEGRAL {
        let t = (x as i64) as f64;
        if t < x {
            t + 1.0
        } else {
            t
        }
    } else {
        x // NaN, ±inf, and integers
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the standard library over special values, integers and
    /// their neighbours, and a pseudo-random sweep of magnitudes.
    #[test]
    fn floor_and_ceil_match_the_standard_library() {
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            INTEGRAL,
            -INTEGRAL,
            INTEGRAL - 0.5,
            -(INTEGRAL - 0.5),
            9.3e18,
            -9.3e18,
            i64::MAX as f64,
            i64::MIN as f64,
            (i64::MIN as f64).next_down(),
            1e300,
            -1e300,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        let mut rng = fastrand::Rng::with_seed(0x9E37_79B9_7F4A_7C15);
        for _ in 0..200_000 {
            let s = rng.u64(..);
            let mag = 10f64.powi((s % 40) as i32 - 10);
            let frac = (s >> 11) as f64 / (1u64 << 53) as f64;
            let x = (frac - 0.5) * 2.0 * mag;
            xs.extend([x, x.floor(), x.floor().next_up(), x.floor().next_down()]);
        }
        for x in xs {
            assert_eq!(floor_i64(x), x.floor() as i64, "floor of {x:e}");
            let (c, r) = (ceil_f64(x), x.ceil());
            assert!(
                c == r || (c.is_nan() && r.is_nan()),
                "ceil of {x:e}: {c:e} vs {r:e}"
            );
        }
    }
}
