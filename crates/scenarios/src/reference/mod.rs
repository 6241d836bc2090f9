//! What a user may write in each input file: the JSON Schemas generated
//! from the types the loaders read (`hmauv schema`), and the Markdown
//! reference built from them (`docs/reference.md`).
//!
//! The schemas describe the files' keys, types, defaults and the ranges a
//! schema can state; the loaders check more (a positive-definite mass
//! matrix, a transient before the end of the run) and name the field when
//! they refuse one.

use hmauv_control::GainsFile;
use hmauv_model::VehicleParams;
use schemars::generate::SchemaSettings;
use serde_json::Value;

use crate::config::ScenarioFile;
use crate::study::sweep::SweepFile;

mod markdown;
pub use markdown::reference_markdown;

/// The kinds of input file, each with its schema.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputKind {
    /// A vehicle file (`vehicles/`): the rigid body, hydrodynamics and thrusters.
    Vehicle,
    /// A scenario file (`scenarios/`): what to fly, with which controller.
    Scenario,
    /// A sweep file (`sweeps/`): a scenario under drawn uncertainty.
    Sweep,
    /// A gains file (`gains/`): PID gains and how they were made.
    Gains,
}

impl InputKind {
    /// Every kind, in the reference's order.
    pub const ALL: [InputKind; 4] = [
        InputKind::Vehicle,
        InputKind::Scenario,
        InputKind::Sweep,
        InputKind::Gains,
    ];

    /// The kind's name on the command line (`vehicle`, `scenario`, …).
    pub fn name(self) -> &'static str {
        match self {
            InputKind::Vehicle => "vehicle",
            InputKind::Scenario => "scenario",
            InputKind::Sweep => "sweep",
            InputKind::Gains => "gains",
        }
    }

    /// The kind named `name`, if any.
    pub fn from_name(name: &str) -> Option<InputKind> {
        InputKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The schema's file name, e.g. `scenario.schema.json`.
    pub fn file_name(self) -> String {
        format!("{}.schema.json", self.name())
    }

    /// The JSON Schema (draft 2020-12) of this kind of file, with a `title`.
    pub fn schema(self) -> Value {
        let mut generator = SchemaSettings::draft2020_12().into_generator();
        let mut schema = match self {
            InputKind::Vehicle => {
                // The vehicle crate keeps `[thrusters]` opaque; the
                // allocation crate knows its form.
                let thrusters = hmauv_alloc::thrusters_schema(&mut generator);
                let surfaces = hmauv_alloc::surfaces_schema(&mut generator);
                let mut root = generator.into_root_schema_for::<VehicleParams>();
                if let Some(props) = root.get_mut("properties").and_then(|p| p.as_object_mut()) {
                    props.insert("thrusters".into(), thrusters.to_value());
                    props.insert("control_surfaces".into(), surfaces.to_value());
                }
                root
            }
            InputKind::Scenario => generator.into_root_schema_for::<ScenarioFile>(),
            InputKind::Sweep => generator.into_root_schema_for::<SweepFile>(),
            InputKind::Gains => generator.into_root_schema_for::<GainsFile>(),
        }
        .to_value();
        if let Some(obj) = schema.as_object_mut() {
            obj.insert(
                "title".into(),
                Value::String(format!("hmauv {} file", self.name())),
            );
        }
        schema
    }

    /// The schema as the text `hmauv schema` writes: pretty JSON and a
    /// final newline.
    pub fn schema_text(self) -> String {
        let mut text =
            serde_json::to_string_pretty(&self.schema()).expect("a JSON value always serialises");
        text.push('\n');
        text
    }
}

/// Writes every kind's schema as `dir/KIND.schema.json` (creating `dir`),
/// each atomically; returns the paths written. A file already there is
/// replaced only when it is a schema this command wrote (a regular file
/// whose JSON `title` is `hmauv … file`); anything else at that path (a
/// user's file, a link, a fifo) is refused, naming it, before anything is
/// written.
pub fn write_schemas(dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>, String> {
    crate::output::ensure_folder(dir).map_err(|e| e.to_string())?;
    let paths: Vec<_> = InputKind::ALL
        .iter()
        .map(|k| dir.join(k.file_name()))
        .collect();
    for path in &paths {
        if let Some(why) = not_ours(path) {
            return Err(format!("{}: {why}; not replaced", path.display()));
        }
    }
    for (kind, path) in InputKind::ALL.iter().zip(&paths) {
        crate::output::write_atomic(path, kind.schema_text().as_bytes())
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(paths)
}

/// Why `path` may not be replaced by a schema, or `None` when it is absent
/// or a schema written before.
fn not_ours(path: &std::path::Path) -> Option<String> {
    let meta = match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return None,
        Err(e) => return Some(e.to_string()),
        Ok(m) => m,
    };
    if !meta.file_type().is_file() {
        return Some("exists and is not a regular file".into());
    }
    // A schema is a few tens of kilobytes; a larger file is not one.
    if meta.len() > 1 << 20 {
        return Some("exists and is not a schema written by `hmauv schema`".into());
    }
    let ours = std::fs::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .and_then(|v| v.get("title")?.as_str().map(str::to_owned))
        .is_some_and(|t| t.starts_with("hmauv ") && t.ends_with(" file"));
    (!ours).then(|| "exists and is not a schema written by `hmauv schema`".into())
}
