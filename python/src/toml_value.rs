//! Python values as TOML: the dicts of `Vehicle.from_dict`,
//! `Scenario.from_dict` and `Sweep.from_dict` become the text of the file
//! they stand for, which then goes through the very parsing and checks of
//! a file (so a bad key gets the file's one-line message).
//!
//! Taken: `dict` (str keys) → table, `list`/`tuple` → array, `str`, `bool`,
//! `int` (64-bit), `float` (every f64 written so that it reads back to the
//! same bits), numpy scalars and arrays of those kinds. Anything else
//! (None, a set, an object) raises `TypeError` naming the key path
//! (`rigid_body.cg_m[2]`): it has no TOML form, and guessing one would
//! make a dict mean something its file could not.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A value that stands for a file held in memory (a `hmauv.Vehicle` where
/// a path is expected): given the key path, returns the relative path the
/// text is held under, or `None` when `obj` is no such value.
pub(crate) type Held<'a> = dyn FnMut(&Bound<'_, PyAny>, &str) -> PyResult<Option<String>> + 'a;

/// `key` appended to `path` (`a.b`, or `b` at the top).
fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_owned()
    } else {
        format!("{path}.{key}")
    }
}

fn type_error(path: &str, obj: &Bound<'_, PyAny>, what: &str) -> PyErr {
    let ty = obj
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    let at = if path.is_empty() {
        "the top level"
    } else {
        path
    };
    PyTypeError::new_err(format!("{at}: {what}, got {ty}"))
}

const KINDS: &str = "a TOML value must be a dict, list, tuple, str, bool, int or float";

/// The deepest nesting of dicts and lists taken: far deeper than any input
/// file's (five levels at most), so a deeper value is a mistake, or a dict
/// that holds itself, which would otherwise recurse until the stack
/// overflows.
const MAX_DEPTH: usize = 64;

/// `obj` as a TOML value; `path` names it in errors, `depth` counts the
/// dicts and lists around it.
fn to_value(
    obj: &Bound<'_, PyAny>,
    path: &str,
    held: &mut Held<'_>,
    depth: usize,
) -> PyResult<toml::Value> {
    if depth > MAX_DEPTH {
        return Err(type_error(
            path,
            obj,
            &format!("nested deeper than {MAX_DEPTH} dicts and lists (a dict that holds itself?)"),
        ));
    }
    if let Some(p) = held(obj, path)? {
        return Ok(toml::Value::String(p));
    }
    // bool before int: Python's bool is an int.
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj.extract::<i64>().map(toml::Value::Integer).map_err(|_| {
            PyTypeError::new_err(format!(
                "{}: {} does not fit a TOML integer (64-bit signed)",
                if path.is_empty() {
                    "the top level"
                } else {
                    path
                },
                obj
            ))
        });
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract::<f64>()?));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_str()?.to_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return Ok(toml::Value::Table(to_table(d, path, held, depth + 1)?));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            out.push(to_value(&item?, &format!("{path}[{i}]"), held, depth + 1)?);
        }
        return Ok(toml::Value::Array(out));
    }
    // numpy: a scalar of a bool, int or float dtype, or an array of them
    // (through `.tolist()`, which gives Python bools, ints and floats).
    let numpy = obj.py().import("numpy")?;
    if obj.is_instance(&numpy.getattr("ndarray")?)? {
        let kind: String = obj.getattr("dtype")?.getattr("kind")?.extract()?;
        if !matches!(kind.as_str(), "b" | "i" | "u" | "f") {
            return Err(type_error(
                path,
                obj,
                "a numpy array must be of bools, ints or floats",
            ));
        }
        return to_value(&obj.call_method0("tolist")?, path, held, depth);
    }
    if obj.is_instance(&numpy.getattr("generic")?)? {
        let kind: String = obj.getattr("dtype")?.getattr("kind")?.extract()?;
        if matches!(kind.as_str(), "b" | "i" | "u" | "f") {
            return to_value(&obj.call_method0("item")?, path, held, depth);
        }
    }
    Err(type_error(path, obj, KINDS))
}

/// A dict as a TOML table (its keys must be strings), at `depth`.
fn to_table(
    d: &Bound<'_, PyDict>,
    path: &str,
    held: &mut Held<'_>,
    depth: usize,
) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let Ok(key) = k.cast::<PyString>() else {
            return Err(type_error(path, &k, "a table's keys must be str"));
        };
        let key = key.to_str()?.to_owned();
        let value = to_value(&v, &join(path, &key), held, depth)?;
        t.insert(key, value);
    }
    Ok(t)
}

/// A dict (or any mapping converted to one by the caller) as TOML text.
pub(crate) fn dict_text(d: &Bound<'_, PyAny>, held: &mut Held<'_>) -> PyResult<String> {
    let Ok(d) = d.cast::<PyDict>() else {
        return Err(type_error("", d, "expected a dict of tables"));
    };
    let table = to_table(d, "", held, 0)?;
    toml::to_string(&table)
        .map_err(|e| PyTypeError::new_err(format!("the dict has no TOML form: {e}")))
}

/// No value stands for a held file.
pub(crate) fn none_held(_: &Bound<'_, PyAny>, _: &str) -> PyResult<Option<String>> {
    Ok(None)
}

/// The TOML text a dict of tables stands for, as `Vehicle.from_dict`,
/// `Scenario.from_dict` and `Sweep.from_dict` write it (nothing checked
/// but the types: a file to edit, or to see what a refused dict said).
/// Raises `TypeError` naming the key path of a value with no TOML form.
#[pyfunction]
pub(crate) fn dict_to_toml(d: &Bound<'_, PyAny>) -> PyResult<String> {
    dict_text(d, &mut none_held)
}
