//! Number and table formatting shared by the report's text, its CSV files
//! and the figures' axis labels. Every number in the report passes through
//! here, so a value prints the same wherever it appears. Imports nothing
//! from the rest of the crate.

/// Degrees per radian.
pub const DEG_PER_RAD: f64 = 180.0 / std::f64::consts::PI;

pub use hmauv_plot::sig;

/// The CSV columns of an RMS error per DOF (x y z in m, φ θ ψ in rad).
pub const RMS_COLUMNS: [&str; 6] = [
    "rms_x_m",
    "rms_y_m",
    "rms_z_m",
    "rms_phi_rad",
    "rms_theta_rad",
    "rms_psi_rad",
];

/// `s` with its first letter upper case: a label that starts a sentence.
pub fn sentence_case(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().chain(c).collect())
        .unwrap_or_default()
}

/// A fraction as a percentage to 3 significant figures ("6.32 %").
pub fn pct(x: f64) -> String {
    format!("{} %", sig(100.0 * x, 3))
}

/// [`sig`], with round-off-sized values (|x| < 1e-12) shown as `~0` so
/// that a reordering of floating-point operations does not change the
/// snapshot.
pub fn snap(x: f64, n: usize) -> String {
    if x.abs() < 1e-12 {
        "~0".into()
    } else {
        sig(x, n)
    }
}

/// Escapes `|` for a Markdown table cell.
pub fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// One CSV field, quoted when it holds a comma, a quote or a newline.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

/// One CSV record, newline-terminated.
pub fn csv_line(fields: &[String]) -> String {
    let mut l = fields
        .iter()
        .map(|f| csv_field(f))
        .collect::<Vec<_>>()
        .join(",");
    l.push('\n');
    l
}

/// An angle given in rad, written in degrees to `n` significant figures
/// with its unit ("14.8°"): the report gives every angle in degrees, and
/// angular rates in rad/s.
pub fn deg(rad: f64, n: usize) -> String {
    format!("{}°", sig(rad.to_degrees(), n))
}

/// The spiral's ω as the paper writes it, π/k for a whole k up to 64
/// (π/10, π/16), else in rad/s.
pub fn omega_name(w: f64) -> String {
    let pi = std::f64::consts::PI;
    for d in 1..=64 {
        if (w - pi / f64::from(d)).abs() < 1e-12 {
            return if d == 1 {
                "π".into()
            } else {
                format!("π/{d}")
            };
        }
    }
    format!("{} rad/s", sig(w, 4))
}

/// A unit enum variant's `Debug` name in snake case (the spelling of the
/// scenario files): `AsPublished` → `as_published`.
pub fn snake<T: std::fmt::Debug>(x: &T) -> String {
    let s = format!("{x:?}");
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if c.is_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.extend(c.to_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand-checked renderings of the number format every table uses.
    #[test]
    fn val_sig_formatting() {
        assert_eq!(sig(0.063_24, 3), "0.0632");
        assert_eq!(sig(13.649, 3), "13.6");
        assert_eq!(sig(123_456.0, 3), "1.23e5");
        assert_eq!(sig(-6.36e-15, 3), "-6.36e-15");
        assert_eq!(sig(0.0, 3), "0");
        assert_eq!(sig(f64::NAN, 3), "NaN");
        assert_eq!(pct(0.0632), "6.32 %");
    }

    /// The first letter only is raised, a multi-byte one too; the empty
    /// label stays empty.
    #[test]
    fn val_sentence_case() {
        assert_eq!(sentence_case("tuned PID (Euler)"), "Tuned PID (Euler)");
        assert_eq!(sentence_case("ω = π/16"), "Ω = π/16");
        assert_eq!(sentence_case(""), "");
    }

    /// Pipes inside a cell would split a Markdown table row.
    #[test]
    fn val_cell_escapes_pipes() {
        assert_eq!(cell("max |e|"), "max \\|e\\|");
    }

    /// Quotes, commas and newlines are quoted; quotes doubled.
    #[test]
    fn val_csv_quoting() {
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(csv_line(&["a".into(), "b c".into()]), "a,b c\n");
    }

    /// Variant names as the scenario files spell them.
    #[test]
    fn val_snake_case() {
        #[derive(Debug)]
        enum E {
            AsPublished,
        }
        assert_eq!(snake(&E::AsPublished), "as_published");
    }
}
