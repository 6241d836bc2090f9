//! Reading, parsing and range-checking input files (TOML), for every input
//! file of the workspace.
//!
//! One way in for every file: [`read_toml`] reads and parses a file,
//! [`parse_toml`] parses text already in hand, [`parse_value`] parses a
//! sub-table, and [`Field`] checks one named field's value. Every error is an
//! [`InputError`] whose message is one line naming the file (and the field,
//! where there is one), so that a user can find what to fix.
//!
//! This module is generic: it knows TOML and numbers, not what the files
//! describe. The crates that own a schema layer their own errors on top of
//! [`InputError`].

use std::path::Path;

use serde::de::DeserializeOwned;

/// Why an input file was refused.
///
/// `Clone` and `PartialEq` so that errors can be stored and compared in
/// tests; an I/O error is therefore kept as its kind and message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InputError {
    /// The file could not be read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// File path as given.
        file: String,
        /// The OS error's kind.
        kind: std::io::ErrorKind,
        /// The OS error's message.
        message: String,
    },
    /// TOML syntax, an unknown or missing key, or a wrong type.
    #[error("{file}: {message}")]
    Parse {
        /// File path as given (or a placeholder such as `<string>`).
        file: String,
        /// The TOML parser's message, which names the key and line, on one
        /// line.
        message: String,
    },
    /// A named field was refused: its value is out of range, or (for a
    /// sub-table parsed on its own) it is missing, unknown or of the wrong
    /// type.
    #[error("{file}: {field}: {message}")]
    Invalid {
        /// File path as given (or a placeholder such as `<string>`).
        file: String,
        /// Dotted path of the offending field, e.g. `simulation.dt_s`.
        field: String,
        /// What is wrong, with the value.
        message: String,
    },
}

/// Puts a parser message on one line (TOML messages quote the offending
/// line over several).
fn one_line(message: &str) -> String {
    message.trim_end().replace('\n', " ")
}

/// Reads a file to text; `file` is its name in messages (`path` as given).
pub fn read_text(path: &Path) -> Result<(String, String), InputError> {
    let file = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(text) => Ok((text, file)),
        Err(e) => Err(InputError::Io {
            file,
            kind: e.kind(),
            message: e.to_string(),
        }),
    }
}

/// Parses TOML text into `T`; `file` names the source in errors.
pub fn parse_toml<T: DeserializeOwned>(text: &str, file: &str) -> Result<T, InputError> {
    toml::from_str(text).map_err(|e| InputError::Parse {
        file: file.to_owned(),
        message: one_line(&e.to_string()),
    })
}

/// Reads and parses a TOML file into `T`; returns the value and the file's
/// name for later messages.
pub fn read_toml<T: DeserializeOwned>(path: &Path) -> Result<(T, String), InputError> {
    let (text, file) = read_text(path)?;
    let value = parse_toml(&text, &file)?;
    Ok((value, file))
}

/// Parses one sub-table (or value) of an already parsed document into `T`;
/// an error names `field`, the sub-table's dotted path.
pub fn parse_value<T: DeserializeOwned>(
    value: toml::Value,
    file: &str,
    field: &str,
) -> Result<T, InputError> {
    value
        .try_into()
        .map_err(|e: toml::de::Error| InputError::Invalid {
            file: file.to_owned(),
            field: field.to_owned(),
            message: one_line(e.message()),
        })
}

/// One named field of one file, for range checks: each check returns the
/// value when it passes and an [`InputError::Invalid`] naming the file and
/// the field when it does not.
///
/// ```
/// use hmauv_model::Field;
/// let dt = Field::new("s.toml", "simulation.dt_s").positive(0.001).unwrap();
/// assert_eq!(dt, 0.001);
/// let e = Field::new("s.toml", "simulation.dt_s").positive(-1.0).unwrap_err();
/// assert_eq!(e.to_string(), "s.toml: simulation.dt_s: must be finite and positive, got -1");
/// ```
#[derive(Debug, Clone)]
pub struct Field<'a> {
    file: &'a str,
    name: String,
    note: Option<&'a str>,
    infinite_ok: bool,
}

impl<'a> Field<'a> {
    /// The field `name` (a dotted path, e.g. `rigid_body.mass_kg`) of `file`.
    pub fn new(file: &'a str, name: impl Into<String>) -> Self {
        Self {
            file,
            name: name.into(),
            note: None,
            infinite_ok: false,
        }
    }

    /// Adds a note to the requirement in messages, e.g. `0: ideal thruster`
    /// gives `must be finite and ≥ 0 (0: ideal thruster), got …`.
    pub fn note(mut self, note: &'a str) -> Self {
        self.note = Some(note);
        self
    }

    /// Accepts +∞ in [`Self::positive`] and [`Self::non_negative`] (a limit
    /// that may be absent); NaN and −∞ are still refused.
    pub fn or_infinite(mut self) -> Self {
        self.infinite_ok = true;
        self
    }

    /// The field's dotted path.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The error for this field with `message`.
    pub fn invalid(&self, message: impl Into<String>) -> InputError {
        InputError::Invalid {
            file: self.file.to_owned(),
            field: self.name.clone(),
            message: message.into(),
        }
    }

    /// Passes when `ok`; otherwise the error with `message()`.
    pub fn require(&self, ok: bool, message: impl FnOnce() -> String) -> Result<(), InputError> {
        if ok {
            Ok(())
        } else {
            Err(self.invalid(message()))
        }
    }

    /// `must be {requirement}[ ({note})], got {x}` unless `ok`.
    fn check(&self, ok: bool, requirement: &str, x: f64) -> Result<f64, InputError> {
        self.require(ok, || match self.note {
            Some(note) => format!("must be {requirement} ({note}), got {x}"),
            None => format!("must be {requirement}, got {x}"),
        })?;
        Ok(x)
    }

    /// Whether `x` is finite, or +∞ where [`Self::or_infinite`] allows it.
    fn finite_enough(&self, x: f64) -> bool {
        x.is_finite() || (self.infinite_ok && x == f64::INFINITY)
    }

    /// `x` is finite (not NaN or ±∞).
    pub fn finite(&self, x: f64) -> Result<f64, InputError> {
        self.check(x.is_finite(), "finite", x)
    }

    /// `x` is finite and > 0 (or +∞ with [`Self::or_infinite`]).
    pub fn positive(&self, x: f64) -> Result<f64, InputError> {
        let requirement = if self.infinite_ok {
            "positive"
        } else {
            "finite and positive"
        };
        self.check(self.finite_enough(x) && x > 0.0, requirement, x)
    }

    /// `x` is finite and ≥ 0 (or +∞ with [`Self::or_infinite`]).
    pub fn non_negative(&self, x: f64) -> Result<f64, InputError> {
        let requirement = if self.infinite_ok {
            "≥ 0"
        } else {
            "finite and ≥ 0"
        };
        self.check(self.finite_enough(x) && x >= 0.0, requirement, x)
    }

    /// `x` is finite and ≤ 0.
    pub fn non_positive(&self, x: f64) -> Result<f64, InputError> {
        self.check(x.is_finite() && x <= 0.0, "finite and ≤ 0", x)
    }

    /// `x` is finite and lo ≤ x ≤ hi.
    pub fn in_range(&self, x: f64, lo: f64, hi: f64) -> Result<f64, InputError> {
        self.check(
            x.is_finite() && (lo..=hi).contains(&x),
            &format!("in [{lo}, {hi}]"),
            x,
        )
    }

    /// `r = [lo, hi]` is a finite range with lo ≤ hi.
    pub fn finite_range(&self, r: [f64; 2]) -> Result<[f64; 2], InputError> {
        self.require(r[0].is_finite() && r[1].is_finite() && r[0] <= r[1], || {
            format!("must be a finite range [lo, hi] with lo ≤ hi, got {r:?}")
        })?;
        Ok(r)
    }

    /// Every element of `xs` is finite; an error names the element
    /// (`field[i]`).
    pub fn all_finite(&self, xs: &[f64]) -> Result<(), InputError> {
        for (i, &x) in xs.iter().enumerate() {
            self.element(i).finite(x)?;
        }
        Ok(())
    }

    /// The element `i` of this (array) field, `field[i]`, with the same note
    /// and infinity rule.
    pub fn element(&self, i: usize) -> Self {
        Self {
            file: self.file,
            name: format!("{}[{i}]", self.name),
            note: self.note,
            infinite_ok: self.infinite_ok,
        }
    }
}
