//! Measured numbers in messages: a value to stated significant figures.

use core::fmt;

/// A value printed to `digits` significant figures, trailing zeros
/// dropped: `49.568999999999996` → `49.569`, `-1.5700191812834654` →
/// `-1.57002` at six. How errors print what a run measured (the time of a
/// step, a pitch angle), so that neither they nor the reports quoting them
/// print a float raw. Values a user gave are echoed as given instead.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sig {
    /// The value.
    pub value: f64,
    /// Significant figures, ≥ 1.
    pub digits: u8,
}

/// Six significant figures: a time to the microsecond below 10 s and to
/// the millisecond below 1000 s, an angle to about 10 µrad.
pub fn sig6(value: &f64) -> Sig {
    Sig {
        value: *value,
        digits: 6,
    }
}

impl fmt::Display for Sig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.value;
        if !x.is_finite() || x == 0.0 {
            return write!(f, "{}", if x == 0.0 { 0.0 } else { x });
        }
        let digits = i32::from(self.digits.max(1));
        let magnitude = x.abs().log10().floor() as i32;
        let decimals = digits - 1 - magnitude;
        if decimals <= 0 {
            // Round to the stated figures left of the point.
            let unit = 10f64.powi(-decimals);
            return write!(f, "{:.0}", (x / unit).round() * unit);
        }
        let text = format!("{x:.prec$}", prec = decimals as usize);
        f.write_str(text.trim_end_matches('0').trim_end_matches('.'))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cases the messages meet: step times with binary noise, pitch
    /// angles, large and small magnitudes, rounding that adds a digit,
    /// zero, and the non-finite values (printed as Rust does).
    #[test]
    fn val_sig_rounds_to_stated_figures() {
        let cases = [
            (49.568999999999996, "49.569"),
            (9.123999999999999, "9.124"),
            (32.9945, "32.9945"),
            (-1.5700191812834654, "-1.57002"),
            (1.5704700237021478, "1.57047"),
            (0.001, "0.001"),
            (1.0e-3 * 1.000_000_4, "0.001"),
            (1234567.0, "1234570"),
            (9.9999996, "10"),
            (80.0, "80"),
            (0.0, "0"),
            (-0.0, "0"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        for (x, text) in cases {
            assert_eq!(sig6(&x).to_string(), text, "{x:?}");
        }
        let two = Sig {
            value: 0.012345,
            digits: 2,
        };
        assert_eq!(two.to_string(), "0.012");
    }
}
