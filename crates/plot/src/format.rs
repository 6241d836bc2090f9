//! The one number formatter of every figure's text and of the report.

/// `x` to `n` significant figures, fixed notation for 1e-3 ≤ |x| < 1e5,
/// else scientific; "NaN", "inf" spelled out.
pub fn sig(x: f64, n: usize) -> String {
    debug_assert!(n >= 1);
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 {
            "inf".into()
        } else {
            "−inf".into()
        };
    }
    if x == 0.0 {
        return "0".into();
    }
    let e = x.abs().log10().floor() as i32;
    if !(-3..5).contains(&e) {
        format!("{:.*e}", n.saturating_sub(1), x)
    } else {
        let d = (n as i32 - 1 - e).max(0) as usize;
        format!("{x:.d$}")
    }
}

/// An axis tick: [`sig`] to 4 figures with trailing zeros dropped ("40",
/// "2.5", "0.05"), and "0" for |v| < 1e-9 (a tick at zero that the axis
/// computed as a rounding residue, such as 2e-17).
pub fn tick(v: f64) -> String {
    if v.abs() < 1e-9 {
        return "0".into();
    }
    let s = sig(v, 4);
    let trim = |m: &str| {
        if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            m.to_owned()
        }
    };
    match s.split_once('e') {
        Some((mantissa, exponent)) => format!("{}e{exponent}", trim(mantissa)),
        None => trim(&s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ticks print as a reader writes them; a formatter that kept the
    /// trailing zeros ("40.00") or printed a residue ("2.0e-17") fails.
    #[test]
    fn val_ticks_are_short() {
        for (v, s) in [
            (40.0, "40"),
            (2.5, "2.5"),
            (0.05, "0.05"),
            (-6.0, "-6"),
            (2e-17, "0"),
            (1000.0, "1000"),
            (123456.0, "1.235e5"),
            (1e-4, "1e-4"),
            (2.5e6, "2.5e6"),
        ] {
            assert_eq!(tick(v), s, "{v}");
        }
    }
}
