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

/// A number for a message: as Rust writes it (the shortest text that
/// reads back to the same value) when that is short, else in exponent form,
/// so 1e300 is `1e300` and not 301 digits, and 1.5e-7 is `1.5e-7`.
pub fn num(x: f64) -> Num {
    Num(x)
}

/// A number shown by [`num`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        // Between 1e-4 and 1e15 the plain form has at most ~20 characters.
        if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

/// Puts a parser message on one line (TOML messages quote the offending
/// line over several).
fn one_line(message: &str) -> String {
    message.trim_end().replace('\n', " ")
}

/// The most bytes an input file may hold, unless the environment variable
/// [`MAX_INPUT_BYTES_VAR`] says otherwise: 256 MiB, two orders of magnitude
/// above the largest bundled file and room for a trajectory table of about
/// 1.8 million rows (≈ 140 bytes a row), whose parsed form stays near 1 GB.
pub const MAX_INPUT_BYTES: u64 = 256 << 20;

/// The environment variable that raises (or lowers) [`MAX_INPUT_BYTES`], in
/// bytes.
pub const MAX_INPUT_BYTES_VAR: &str = "HMAUV_MAX_INPUT_BYTES";

/// The input cap in force: [`MAX_INPUT_BYTES_VAR`] when it holds a whole
/// number of bytes, else [`MAX_INPUT_BYTES`].
pub fn max_input_bytes() -> u64 {
    std::env::var(MAX_INPUT_BYTES_VAR)
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(MAX_INPUT_BYTES)
}

/// Reads a file to text; `file` is its name in messages (`path` as given).
/// At most [`max_input_bytes`] are read, so a larger file, a fifo or an
/// endless stream is refused at the cap instead of filling the memory.
pub fn read_text(path: &Path) -> Result<(String, String), InputError> {
    read_text_capped(path, max_input_bytes())
}

/// Reads a file's bytes, at most [`max_input_bytes`] of them (as
/// [`read_text`]); with the file's name for messages.
pub fn read_bytes(path: &Path) -> Result<(Vec<u8>, String), InputError> {
    read_bytes_capped(path, max_input_bytes())
}

/// [`read_bytes`] with the cap `cap`, bytes.
fn read_bytes_capped(path: &Path, cap: u64) -> Result<(Vec<u8>, String), InputError> {
    use std::io::Read as _;
    let file = path.display().to_string();
    let io = |e: std::io::Error| InputError::Io {
        file: file.clone(),
        kind: e.kind(),
        message: e.to_string(),
    };
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .map_err(io)?
        .take(cap.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > cap {
        return Err(InputError::Io {
            file,
            kind: std::io::ErrorKind::FileTooLarge,
            message: format!(
                "more than {cap} bytes, the input cap (set {MAX_INPUT_BYTES_VAR} to raise it)"
            ),
        });
    }
    Ok((bytes, file))
}

/// [`read_text`] with the cap `cap`, bytes.
fn read_text_capped(path: &Path, cap: u64) -> Result<(String, String), InputError> {
    let (bytes, file) = read_bytes_capped(path, cap)?;
    let text = String::from_utf8(bytes).map_err(|e| InputError::Io {
        file: file.clone(),
        kind: std::io::ErrorKind::InvalidData,
        message: format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
    })?;
    Ok((text, file))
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
            Some(note) => format!("must be {requirement} ({note}), got {}", num(x)),
            None => format!("must be {requirement}, got {}", num(x)),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Short numbers as Rust writes them, extreme ones in exponent form: a
    /// message once printed 1e300 as 301 digits.
    #[test]
    fn val_num_is_short() {
        for (x, text) in [
            (1e300, "1e300"),
            (-1e-300, "-1e-300"),
            (1e15, "1e15"),
            (123456789012345.0, "123456789012345"),
            (0.001, "0.001"),
            (1.5e-7, "1.5e-7"),
            (0.0, "0"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(num(x).to_string(), text);
        }
    }

    /// A file over the cap, and a fifo fed without end, are refused at the
    /// cap with the variable that raises it; the cap is read from the
    /// environment in the process, so this uses a small one.
    #[test]
    fn val_read_text_stops_at_the_cap() {
        let dir = std::env::temp_dir().join(format!("hmauv-input-cap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let big = dir.join("big.toml");
        std::fs::write(&big, vec![b'#'; 1000]).unwrap();
        assert!(
            read_text(&big).is_ok(),
            "1000 bytes are under the default cap"
        );
        let e = read_text_capped(&big, 999).unwrap_err().to_string();
        assert!(
            e.contains("more than 999 bytes") && e.contains(MAX_INPUT_BYTES_VAR),
            "{e}"
        );
        let fifo = dir.join("fifo");
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(made.success());
        let writer = {
            let fifo = fifo.clone();
            std::thread::spawn(move || {
                use std::io::Write as _;
                let mut f = std::fs::OpenOptions::new().write(true).open(fifo).unwrap();
                // Endless until the reader closes its end.
                while f.write_all(&[b'#'; 4096]).is_ok() {}
            })
        };
        let e = read_text_capped(&fifo, 1 << 20).unwrap_err().to_string();
        assert!(e.contains("more than 1048576 bytes"), "{e}");
        writer.join().unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// Where input files are read from: the disk, with texts held in memory
/// in front of it (a notebook's vehicle, scenario and tables, built
/// without writing a file). A path held here is read from here; any other
/// from the disk by [`read_text`], so a scenario built in memory and the
/// same files on disk go through the same parsing and checks.
///
/// Paths are compared after dropping `.` components (`./a/b.toml` is
/// `a/b.toml`); nothing else is normalised, so a scenario's relative path
/// joined to its folder names the file it was registered under.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Files {
    held: std::sync::Arc<std::collections::BTreeMap<std::path::PathBuf, String>>,
}

impl Files {
    /// No file held: every path is read from the disk.
    pub fn disk() -> Self {
        Self::default()
    }

    fn key(path: &Path) -> std::path::PathBuf {
        path.components()
            .filter(|c| !matches!(c, std::path::Component::CurDir))
            .collect()
    }

    /// Holds `text` as the file at `path` (replacing one held there).
    pub fn insert(&mut self, path: &Path, text: String) {
        std::sync::Arc::make_mut(&mut self.held).insert(Self::key(path), text);
    }

    /// The text held at `path`, if any.
    pub fn get(&self, path: &Path) -> Option<&str> {
        self.held.get(&Self::key(path)).map(String::as_str)
    }

    /// Every file held, by path.
    pub fn iter(&self) -> impl Iterator<Item = (&Path, &str)> {
        self.held.iter().map(|(p, t)| (p.as_path(), t.as_str()))
    }

    /// Whether no file is held.
    pub fn is_empty(&self) -> bool {
        self.held.is_empty()
    }

    /// [`read_text`], from memory when the path is held. A held text obeys
    /// the same cap as a file.
    pub fn read_text(&self, path: &Path) -> Result<(String, String), InputError> {
        let file = path.display().to_string();
        match self.get(path) {
            Some(text) if text.len() as u64 > max_input_bytes() => Err(InputError::Io {
                file,
                kind: std::io::ErrorKind::FileTooLarge,
                message: format!(
                    "more than {} bytes, the input cap (set {MAX_INPUT_BYTES_VAR} to raise it)",
                    max_input_bytes()
                ),
            }),
            Some(text) => Ok((text.to_owned(), file)),
            None => read_text(path),
        }
    }

    /// [`read_toml`], from memory when the path is held.
    pub fn read_toml<T: DeserializeOwned>(&self, path: &Path) -> Result<(T, String), InputError> {
        let (text, file) = self.read_text(path)?;
        let value = parse_toml(&text, &file)?;
        Ok((value, file))
    }
}
