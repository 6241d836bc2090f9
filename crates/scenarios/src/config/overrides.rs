//! Changes to a scenario made where it is run, not in its file: the
//! command line's `--vehicle FILE` and `--set table.key=value`.
//!
//! They change the file's TOML document before it is parsed, so a changed
//! scenario is checked by the same code, with the same one-line errors, as
//! one written that way; `summary.json` records them.

use std::path::PathBuf;

use hmauv_model::InputError;
use serde::Serialize;

/// One `--set table.key=value` (or `--set table={…}`, a whole table).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Setting {
    /// The dotted key, `controller.kind`.
    pub key: String,
    /// The value as typed.
    pub value: String,
    /// The value as TOML: the text read as a TOML value (`2.0`, `true`,
    /// `[0.0, 1.0]`, `"pid"`), or, when it is not one, as a string (so
    /// `controller.kind=pid` needs no quotes).
    #[serde(skip)]
    parsed: toml::Value,
}

/// The changes made to a scenario where it is run (none by default).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Overrides {
    /// `--vehicle FILE`: the plant's vehicle file in place of
    /// `scenario.vehicle` (relative to the current folder, as typed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<PathBuf>,
    /// `--set`, in the order given (a later one of the same key wins).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub set: Vec<Setting>,
}

/// The deepest `--set` key accepted: deeper than any table of the input
/// files, so a longer key is a typo, not a table.
const MAX_KEY_DEPTH: usize = 8;

impl Overrides {
    /// The changes of `--vehicle` and of each `--set key=value`; a setting
    /// that is not `table.key=value` is refused in one line naming it.
    pub fn parse(vehicle: Option<PathBuf>, set: &[String]) -> Result<Self, String> {
        let settings = set
            .iter()
            .map(|s| Setting::parse(s))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            vehicle,
            set: settings,
        })
    }

    /// Whether nothing is changed.
    pub fn is_empty(&self) -> bool {
        self.vehicle.is_none() && self.set.is_empty()
    }

    /// One line for a summary or a message: `--vehicle V --set k=v …`.
    pub fn command_text(&self) -> String {
        let mut parts = Vec::new();
        if let Some(v) = &self.vehicle {
            parts.push(format!("--vehicle {}", v.display()));
        }
        for s in &self.set {
            parts.push(format!("--set {}={}", s.key, s.value));
        }
        parts.join(" ")
    }

    /// Applies the changes to a file's document: each `--set` puts its
    /// value at its key (the tables on the way created when missing), and
    /// `--vehicle` sets `scenario.vehicle` to the file's path from the
    /// current folder, absolute so that the scenario's folder does not
    /// move it. `file` names the file in errors.
    pub fn apply(&self, doc: &mut toml::Table, file: &str) -> Result<(), InputError> {
        for s in &self.set {
            s.apply(doc, file)?;
        }
        if let Some(v) = &self.vehicle {
            let path = std::path::absolute(v).map_err(|e| InputError::Invalid {
                file: file.to_owned(),
                field: "scenario.vehicle".into(),
                message: format!("--vehicle {}: {e}", v.display()),
            })?;
            let table = doc
                .entry("scenario")
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            if let toml::Value::Table(t) = table {
                t.insert(
                    "vehicle".into(),
                    toml::Value::String(path.display().to_string()),
                );
            }
        }
        Ok(())
    }

    /// The SHA-256 input of these changes, for a sweep's inputs hash: the
    /// settings as typed, one per line, and the vehicle's path as typed
    /// (its text is hashed as the scenario's vehicle).
    pub(crate) fn hash_text(&self) -> String {
        self.command_text()
    }
}

impl Setting {
    fn parse(text: &str) -> Result<Self, String> {
        let bad = |why: &str| format!("--set {}: {why}", shortened(text));
        let (key, value) = text
            .split_once('=')
            .ok_or_else(|| bad("expected table.key=value"))?;
        let key = key.trim();
        let parts: Vec<&str> = key.split('.').collect();
        let value = value.trim();
        let parsed = toml::from_str::<toml::Table>(&format!("v = {value}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(value.to_owned()));
        // A whole table may be given at once: `controller={kind="pid", …}`.
        let whole_table = parts.len() == 1 && parsed.is_table();
        if (parts.len() < 2 && !whole_table) || parts.iter().any(|p| p.trim().is_empty()) {
            return Err(bad(
                "the key is table.key (a dotted path, such as simulation.dt_s), or a table \
                 given whole as an inline table (controller={kind=\"pid\", …})",
            ));
        }
        if parts.len() > MAX_KEY_DEPTH {
            return Err(bad(&format!(
                "a key of at most {MAX_KEY_DEPTH} parts (no input file nests deeper)"
            )));
        }
        Ok(Self {
            key: key.to_owned(),
            value: value.to_owned(),
            parsed,
        })
    }

    fn apply(&self, doc: &mut toml::Table, file: &str) -> Result<(), InputError> {
        let parts: Vec<&str> = self.key.split('.').map(str::trim).collect();
        let (last, tables) = parts.split_last().expect("a key of one part or more");
        let mut table = doc;
        for (depth, part) in tables.iter().enumerate() {
            let entry = table
                .entry(part.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            table = match entry {
                toml::Value::Table(t) => t,
                _ => {
                    return Err(InputError::Invalid {
                        file: file.to_owned(),
                        field: parts[..=depth].join("."),
                        message: format!(
                            "--set {}: `{}` is a value, not a table",
                            self.key,
                            parts[..=depth].join(".")
                        ),
                    });
                }
            };
        }
        table.insert(last.to_string(), self.parsed.clone());
        Ok(())
    }
}

/// Parses `text` (the file `file`) as `T` after applying `overrides`: with
/// none, exactly [`hmauv_model::parse_toml`] (its messages name the line);
/// with some, the document is changed first and then read as `T`.
pub(crate) fn parse_with<T: serde::de::DeserializeOwned>(
    text: &str,
    file: &str,
    overrides: &Overrides,
) -> Result<T, InputError> {
    if overrides.is_empty() {
        return hmauv_model::parse_toml(text, file);
    }
    let mut doc: toml::Table = hmauv_model::parse_toml(text, file)?;
    overrides.apply(&mut doc, file)?;
    toml::Value::Table(doc)
        .try_into()
        .map_err(|e: toml::de::Error| InputError::Parse {
            file: file.to_owned(),
            message: format!(
                "{} (after {})",
                e.message().trim_end().replace('\n', " "),
                overrides.command_text()
            ),
        })
}

/// `text` for a message: at most 80 characters, with `…` where cut.
fn shortened(text: &str) -> String {
    match text.char_indices().nth(80) {
        Some((at, _)) => format!("{}…", &text[..at]),
        None => text.to_owned(),
    }
}
