//! The `[thrusters]` table of a vehicle file, and the rewrite of its first
//! form into the list.
//!
//! ## The list (`[[thrusters.thruster]]`, one entry per thruster)
//!
//! ```toml
//! [[thrusters.thruster]]
//! name = "t1"                        # unique; used in errors and outputs
//! kind = "fixed"
//! position_m = [0.156, 0.111, 0.085] # body frame, about CO, m
//! direction = [1.0, -1.0, 0.0]       # the force of positive thrust (normalised here)
//! thrust_max_n = 50.0                # forward limit, > 0
//! thrust_min_n = -40.0               # reverse limit, <= 0 (0: not reversible)
//! thrust_time_constant_s = 0.03      # >= 0; 0 = ideal
//!
//! [[thrusters.thruster]]
//! name = "tail"
//! kind = "tilting"
//! position_m = [-0.45, 0.0, 0.0]
//! tilt_axis = [1.0, 0.0, 0.0]        # the servo's axis (normalised here)
//! zero_direction = [0.0, 1.0, 0.0]   # the force direction at tilt 0, ⟂ tilt_axis
//! tilt_rate_max_rad_s = 6.283185307179586   # > 0; inf = ideal servo
//! # tilt_range_rad = [-2.0, 2.0]     # optional; absent = continuous 360°
//! thrust_max_n = 40.0
//! thrust_min_n = -40.0
//! thrust_time_constant_s = 0.1
//! ```
//!
//! ## The named tables (read, not written)
//!
//! The first vehicle files gave exactly three tilting thrusters as
//! `[thrusters.right]`, `[thrusters.left]`, `[thrusters.tail]`, each with
//! `tilt_axis = "x" | "y" | "z"` and the list's other tilting keys but no
//! `name`, `kind` or `zero_direction`. Each axis stands for one
//! (`tilt_axis`, `zero_direction`) pair of the list:
//!
//! | named | `tilt_axis` | `zero_direction` | force at tilt 0, +π/2 |
//! |---|---|---|---|
//! | `"x"` | [1, 0, 0] | [0, 1, 0] | +y, +z |
//! | `"y"` | [0, −1, 0] | [1, 0, 0] | +x, +z |
//! | `"z"` | [0, 0, 1] | [1, 0, 0] | +x, +y |
//!
//! so both forms give the same thrusters, bit for bit.
//! [`migrate_named_tables`] rewrites a file from the one to the other.
//!
//! Unknown keys are refused naming the full path (e.g.
//! `thrusters.thruster[3].thrust_mx_n`, `thrusters.tail.foo`); mixing the
//! two forms is refused.

use hmauv_model::{Field, InputError, parse_toml, parse_value};
use serde::Deserialize;

use super::thruster::{FixedSpec, ThrustLimits, Thruster, TiltingSpec};
use super::{Layout, LayoutError};

/// Names of the three named tables, in the paper's index order i = 1, 2, 3.
const NAMED: [&str; 3] = ["right", "left", "tail"];

/// Keys of a named table.
const NAMED_KEYS: [&str; 7] = [
    "position_m",
    "tilt_axis",
    "thrust_max_n",
    "thrust_min_n",
    "tilt_range_rad",
    "tilt_rate_max_rad_s",
    "thrust_time_constant_s",
];

/// Keys of a `kind = "fixed"` entry.
const FIXED_KEYS: [&str; 7] = [
    "name",
    "kind",
    "position_m",
    "direction",
    "thrust_max_n",
    "thrust_min_n",
    "thrust_time_constant_s",
];

/// Keys of a `kind = "tilting"` entry.
const TILTING_KEYS: [&str; 10] = [
    "name",
    "kind",
    "position_m",
    "tilt_axis",
    "zero_direction",
    "tilt_range_rad",
    "tilt_rate_max_rad_s",
    "thrust_max_n",
    "thrust_min_n",
    "thrust_time_constant_s",
];

/// The body axis a named table's servo turns about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
enum NamedAxis {
    X,
    Y,
    Z,
}

impl NamedAxis {
    /// (`tilt_axis`, `zero_direction`) of the list form (module table).
    fn vectors(self) -> ([f64; 3], [f64; 3]) {
        match self {
            NamedAxis::X => ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            NamedAxis::Y => ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0]),
            NamedAxis::Z => ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
        }
    }

    /// The list's two lines for this axis.
    fn list_lines(self) -> [String; 2] {
        let (k, e) = self.vectors();
        let f = |v: [f64; 3]| format!("[{:?}, {:?}, {:?}]", v[0], v[1], v[2]);
        [
            format!("tilt_axis = {}", f(k)),
            format!("zero_direction = {}", f(e)),
        ]
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NamedEntry {
    position_m: [f64; 3],
    tilt_axis: NamedAxis,
    thrust_max_n: f64,
    thrust_min_n: f64,
    #[serde(default)]
    tilt_range_rad: Option<[f64; 2]>,
    tilt_rate_max_rad_s: f64,
    thrust_time_constant_s: f64,
}

/// One `[[thrusters.thruster]]` entry, as the JSON Schema of a vehicle file
/// describes it; entries are read by kind ([`FixedEntry`],
/// [`TiltingEntry`]) so that errors name the full path.
#[derive(schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "lowercase")]
#[allow(dead_code)]
enum ThrusterEntry {
    /// A thruster whose force keeps one body-frame direction.
    Fixed(FixedEntry),
    /// A thruster on a servo that turns its force about `tilt_axis`.
    Tilting(TiltingEntry),
}

/// The list form of `[thrusters]`.
#[derive(schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
struct ThrusterList {
    /// One `[[thrusters.thruster]]` table per thruster, in index order (at
    /// most `MAX_THRUSTERS`).
    thruster: Vec<ThrusterEntry>,
}

/// The JSON Schema of a vehicle file's `[thrusters]` table, list form (the
/// named tables are read but not described: they are written by no tool).
pub fn thrusters_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
    generator.subschema_for::<ThrusterList>()
}

#[derive(Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
struct FixedEntry {
    /// Unique name, used in errors and outputs.
    name: String,
    #[allow(dead_code)]
    #[schemars(skip)]
    kind: String,
    /// Position of the thruster in the body frame, about CO, m.
    position_m: [f64; 3],
    /// Body-frame direction of the force of positive thrust (normalised
    /// when read; not zero).
    direction: [f64; 3],
    /// Forward thrust limit, N (> 0).
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    thrust_max_n: f64,
    /// Reverse thrust limit, N (≤ 0; 0: the thruster cannot reverse).
    #[schemars(range(max = 0.0))]
    thrust_min_n: f64,
    /// First-order lag of the thrust, s (≥ 0; 0: ideal).
    #[schemars(range(min = 0.0))]
    thrust_time_constant_s: f64,
}

#[derive(Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
struct TiltingEntry {
    /// Unique name, used in errors and outputs.
    name: String,
    #[allow(dead_code)]
    #[schemars(skip)]
    kind: String,
    /// Position of the thruster in the body frame, about CO, m.
    position_m: [f64; 3],
    /// The servo's axis in the body frame (normalised when read).
    tilt_axis: [f64; 3],
    /// Body-frame force direction at tilt 0, perpendicular to `tilt_axis`.
    zero_direction: [f64; 3],
    /// Servo travel [min, max], rad (min < max); absent: continuous 360°.
    #[serde(default)]
    tilt_range_rad: Option<[f64; 2]>,
    /// Servo slew-rate limit, rad/s (> 0; `inf`: an ideal servo).
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    tilt_rate_max_rad_s: f64,
    /// Forward thrust limit, N (> 0).
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    thrust_max_n: f64,
    /// Reverse thrust limit, N (≤ 0; 0: the thruster cannot reverse).
    #[schemars(range(max = 0.0))]
    thrust_min_n: f64,
    /// First-order lag of the thrust, s (≥ 0; 0: ideal).
    #[schemars(range(min = 0.0))]
    thrust_time_constant_s: f64,
}

/// Every key of `table` is one of `allowed`, or the error names it.
fn known_keys(
    table: &toml::Table,
    allowed: &[&str],
    file: &str,
    prefix: &str,
    what: &str,
) -> Result<(), InputError> {
    for key in table.keys() {
        Field::new(file, format!("{prefix}.{key}")).require(
            allowed.contains(&key.as_str()),
            || {
                format!(
                    "unknown field `{key}`{what}, expected one of {}",
                    allowed.join(", ")
                )
            },
        )?;
    }
    Ok(())
}

/// `value` as a table, or the error naming `prefix`.
fn as_table<'v>(
    value: &'v toml::Value,
    file: &str,
    prefix: &str,
) -> Result<&'v toml::Table, InputError> {
    value.as_table().ok_or_else(|| {
        Field::new(file, prefix).invalid(format!("must be a table, got {}", value.type_str()))
    })
}

/// A vehicle file's `[thrusters]` table, either form (module docs).
pub(super) fn parse_thrusters(table: &toml::Table, file: &str) -> Result<Layout, LayoutError> {
    let Some(list) = table.get("thruster") else {
        return parse_named(table, file);
    };
    if let Some(other) = table.keys().find(|k| k.as_str() != "thruster") {
        return Err(Field::new(file, format!("thrusters.{other}"))
            .invalid(
                "a [[thrusters.thruster]] list cannot be mixed with other thruster tables \
                 (`right`, `left`, `tail`); list every thruster in it",
            )
            .into());
    }
    let entries = list.as_array().ok_or_else(|| {
        Field::new(file, "thrusters.thruster").invalid(format!(
            "must be an array of tables ([[thrusters.thruster]]), got {}",
            list.type_str()
        ))
    })?;
    let thrusters = entries
        .iter()
        .enumerate()
        .map(|(i, v)| parse_entry(v, file, &format!("thrusters.thruster[{i}]")))
        .collect::<Result<Vec<_>, _>>()?;
    Layout::new(thrusters, file)
}

/// The three named tables (module docs).
fn parse_named(table: &toml::Table, file: &str) -> Result<Layout, LayoutError> {
    for key in table.keys() {
        Field::new(file, format!("thrusters.{key}")).require(
            NAMED.contains(&key.as_str()),
            || {
                format!(
                    "unknown thruster `{key}`, expected a [[thrusters.thruster]] list \
                 (or the named tables `right`, `left`, `tail`)"
                )
            },
        )?;
    }
    let mut thrusters = Vec::with_capacity(3);
    for name in NAMED {
        let prefix = format!("thrusters.{name}");
        let value = table
            .get(name)
            .ok_or_else(|| Field::new(file, prefix.as_str()).invalid("missing thruster table"))?;
        known_keys(
            as_table(value, file, &prefix)?,
            &NAMED_KEYS,
            file,
            &prefix,
            "",
        )?;
        let e: NamedEntry = parse_value(value.clone(), file, &prefix)?;
        let (tilt_axis, zero_direction) = e.tilt_axis.vectors();
        let spec = TiltingSpec {
            position_m: e.position_m,
            tilt_axis,
            zero_direction,
            tilt_range_rad: e.tilt_range_rad,
            tilt_rate_max_rad_s: e.tilt_rate_max_rad_s,
            limits: ThrustLimits {
                thrust_max_n: e.thrust_max_n,
                thrust_min_n: e.thrust_min_n,
                thrust_time_constant_s: e.thrust_time_constant_s,
            },
        };
        thrusters.push(Thruster::tilting(name, &spec, file, &prefix)?);
    }
    let mut layout = Layout::new(thrusters, file)?;
    layout.named_tables = true;
    Ok(layout)
}

/// One `[[thrusters.thruster]]` entry; `prefix` is e.g.
/// `thrusters.thruster[3]`. Unknown keys and a missing or unknown `kind`
/// are refused naming the full path.
fn parse_entry(value: &toml::Value, file: &str, prefix: &str) -> Result<Thruster, InputError> {
    let table = as_table(value, file, prefix)?;
    let kind_field = Field::new(file, format!("{prefix}.kind"));
    let kind = match table.get("kind") {
        None => return Err(kind_field.invalid("missing; expected \"fixed\" or \"tilting\"")),
        Some(toml::Value::String(s)) => s.as_str(),
        Some(v) => {
            return Err(kind_field.invalid(format!("must be a string, got {}", v.type_str())));
        }
    };
    let keys: &[&str] = match kind {
        "fixed" => &FIXED_KEYS,
        "tilting" => &TILTING_KEYS,
        other => {
            return Err(kind_field.invalid(format!(
                "unknown kind `{other}`, expected \"fixed\" or \"tilting\""
            )));
        }
    };
    known_keys(
        table,
        keys,
        file,
        prefix,
        &format!(" for a {kind} thruster"),
    )?;
    if kind == "fixed" {
        let r: FixedEntry = parse_value(value.clone(), file, prefix)?;
        let spec = FixedSpec {
            position_m: r.position_m,
            direction: r.direction,
            limits: ThrustLimits {
                thrust_max_n: r.thrust_max_n,
                thrust_min_n: r.thrust_min_n,
                thrust_time_constant_s: r.thrust_time_constant_s,
            },
        };
        Thruster::fixed(&r.name, &spec, file, prefix)
    } else {
        let r: TiltingEntry = parse_value(value.clone(), file, prefix)?;
        let spec = TiltingSpec {
            position_m: r.position_m,
            tilt_axis: r.tilt_axis,
            zero_direction: r.zero_direction,
            tilt_range_rad: r.tilt_range_rad,
            tilt_rate_max_rad_s: r.tilt_rate_max_rad_s,
            limits: ThrustLimits {
                thrust_max_n: r.thrust_max_n,
                thrust_min_n: r.thrust_min_n,
                thrust_time_constant_s: r.thrust_time_constant_s,
            },
        };
        Thruster::tilting(&r.name, &spec, file, prefix)
    }
}

/// The named table a header line opens (`[thrusters.right]`, spaces and a
/// trailing comment allowed), if it opens one.
fn named_header(line: &str) -> Option<&'static str> {
    let head = line.split('#').next()?.trim();
    let inner = head.strip_prefix('[')?.strip_suffix(']')?;
    if inner.starts_with('[') {
        return None;
    }
    let key: String = inner.chars().filter(|c| !c.is_whitespace()).collect();
    NAMED.into_iter().find(|n| key == format!("thrusters.{n}"))
}

/// The text of a vehicle file with the three named thruster tables
/// rewritten as `[[thrusters.thruster]]` entries (module docs), every other
/// line, comments included, as it was. The three sections are written in
/// the paper's order (right, left, tail) where the first of them stood,
/// each with the lines that followed its header. The result is checked:
/// it must give the same thrusters, bit for bit, and the same other
/// tables; otherwise (e.g. the tables were written inline, as
/// `right = { … }`) it is refused with a one-line error. A file already in
/// the list form is refused too.
pub fn migrate_named_tables(text: &str, file: &str) -> Result<String, LayoutError> {
    let before = Layout::from_toml_str(text, file)?;
    let refuse = |why: &str| -> LayoutError {
        Field::new(file, "thrusters")
            .invalid(format!("cannot migrate: {why}"))
            .into()
    };
    if !before.uses_named_tables() {
        return Err(refuse(
            "the thrusters are already a [[thrusters.thruster]] list",
        ));
    }
    // Sections: each header line with the lines up to the next header.
    let lines: Vec<&str> = text.lines().collect();
    let is_header = |l: &str| l.trim_start().starts_with('[');
    let mut named: [Option<Vec<String>>; 3] = [None, None, None];
    let mut out: Vec<String> = Vec::with_capacity(lines.len() + 9);
    let mut insert_at = None;
    let mut i = 0;
    while i < lines.len() {
        let Some(name) = named_header(lines[i]) else {
            out.push(lines[i].to_owned());
            i += 1;
            continue;
        };
        let slot = NAMED
            .iter()
            .position(|n| *n == name)
            .expect("a named table");
        let mut section = vec![
            "[[thrusters.thruster]]".to_owned(),
            format!("name = \"{name}\""),
            "kind = \"tilting\"".to_owned(),
        ];
        i += 1;
        while i < lines.len() && !is_header(lines[i]) {
            section.extend(rewrite_axis_line(lines[i]));
            i += 1;
        }
        if named[slot].replace(section).is_some() {
            return Err(refuse(&format!("[thrusters.{name}] appears twice")));
        }
        insert_at.get_or_insert(out.len());
    }
    let (Some(at), [Some(r), Some(l), Some(t)]) = (insert_at, named) else {
        return Err(refuse(
            "the named tables are not all written as [thrusters.right], [thrusters.left] and \
             [thrusters.tail] sections; rewrite them by hand",
        ));
    };
    let sections: Vec<String> = [r, l, t].into_iter().flatten().collect();
    out.splice(at..at, sections);
    let mut migrated = out.join("\n");
    if text.ends_with('\n') {
        migrated.push('\n');
    }
    let after = Layout::from_toml_str(&migrated, file).map_err(|e| refuse(&e.to_string()))?;
    let rest = |t: &str| -> Result<toml::Table, InputError> {
        let mut doc: toml::Table = parse_toml(t, file)?;
        doc.remove("thrusters");
        Ok(doc)
    };
    if after.uses_named_tables()
        || after.thrusters() != before.thrusters()
        || rest(text)? != rest(&migrated)?
    {
        return Err(refuse(
            "the rewritten file would not give the same vehicle; rewrite the thruster tables \
             by hand",
        ));
    }
    Ok(migrated)
}

/// A named table's body line: `tilt_axis = "y"` becomes the list's two
/// lines (a trailing comment kept on the first); every other line is kept.
fn rewrite_axis_line(line: &str) -> Vec<String> {
    let (code, comment) = match line.find('#') {
        Some(p) => (&line[..p], Some(&line[p..])),
        None => (line, None),
    };
    let Some((key, value)) = code.split_once('=') else {
        return vec![line.to_owned()];
    };
    if key.trim() != "tilt_axis" {
        return vec![line.to_owned()];
    }
    let axis = match value.trim() {
        "\"x\"" | "'x'" => NamedAxis::X,
        "\"y\"" | "'y'" => NamedAxis::Y,
        "\"z\"" | "'z'" => NamedAxis::Z,
        _ => return vec![line.to_owned()],
    };
    let [a, z] = axis.list_lines();
    let a = match comment {
        Some(c) => format!("{a}  {c}"),
        None => a,
    };
    vec![a, z]
}
