//! The input-file schemas and their reference: `docs/schema/*.json` and
//! `docs/reference.md` are what `hmauv schema` writes today, every bundled
//! TOML names its schema on its first line, and every bundled file is valid
//! under its schema (checked by a small JSON Schema validator written here,
//! independent of the generator).

use std::path::{Path, PathBuf};
use std::process::Command;

use hmauv_scenarios::{InputKind, reference_markdown};
use hmauv_testkit::paths::workspace_root as root;
use serde_json::Value;

/// The bundled input files: every TOML under the input folders, and the
/// scenario and sweep files beside the benches and the Slurm test.
fn bundled_tomls() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "toml") {
                out.push(path);
            }
        }
    }
    let mut files = Vec::new();
    for dir in ["vehicles", "scenarios", "sweeps", "gains", "bench/python"] {
        walk(&root().join(dir), &mut files);
    }
    files.push(root().join("deploy/slurm/spiral_40.toml"));
    files.sort();
    files
}

/// The kind of a bundled file, by the table only that kind has.
fn kind_of(value: &toml::Table, file: &Path) -> InputKind {
    let kinds: Vec<InputKind> = [
        ("vehicle", InputKind::Vehicle),
        ("scenario", InputKind::Scenario),
        ("sweep", InputKind::Sweep),
        ("pid", InputKind::Gains),
    ]
    .into_iter()
    .filter(|(table, _)| value.contains_key(*table))
    .map(|(_, k)| k)
    .collect();
    assert_eq!(kinds.len(), 1, "{}: not one kind of file", file.display());
    kinds[0]
}

/// Fails when a schema or the reference was not regenerated after a
/// change to a config type (a key added, a default or a doc comment
/// changed), naming the command that regenerates them.
#[test]
fn regress_schemas_and_reference_are_current() {
    let regenerate = "regenerate with `hmauv schema --out docs/schema` and \
                      `hmauv schema --markdown > docs/reference.md`";
    for kind in InputKind::ALL {
        let path = root().join("docs/schema").join(kind.file_name());
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == kind.schema_text(),
            "{} is out of date: {regenerate}",
            path.display()
        );
    }
    let committed = std::fs::read_to_string(root().join("docs/reference.md")).unwrap();
    assert!(
        committed == format!("{}\n", reference_markdown().trim_end()),
        "docs/reference.md is out of date: {regenerate}"
    );
}

/// Every bundled TOML's first line is the taplo `#:schema` directive naming
/// its own kind's schema by a path relative to the file that exists. Fails
/// on a file added without the line, or a line pointing at another kind's
/// schema or at nothing.
#[test]
fn prop_every_bundled_toml_names_its_schema() {
    let files = bundled_tomls();
    assert!(
        files.len() > 80,
        "found only {} bundled TOML files",
        files.len()
    );
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        let table: toml::Table = toml::from_str(&text).unwrap();
        let kind = kind_of(&table, &file);
        let first = text.lines().next().unwrap_or_default();
        let target = first.strip_prefix("#:schema ").unwrap_or_else(|| {
            panic!(
                "{}: the first line is not `#:schema …` but {first:?}",
                file.display()
            )
        });
        let resolved = file.parent().unwrap().join(target);
        let expected = root().join("docs/schema").join(kind.file_name());
        assert_eq!(
            resolved.canonicalize().ok(),
            expected.canonicalize().ok(),
            "{}: `#:schema {target}` is not {}",
            file.display(),
            expected.display()
        );
    }
}

/// Every bundled file is valid under its schema: the schema knows every key
/// the files use, with the type they give it. Fails when a config type and
/// its schema part ways (a key the loader reads that the schema lacks, an
/// integer key written as a float), as it fails on a key no loader knows.
#[test]
fn val_bundled_files_are_valid_under_their_schemas() {
    for file in bundled_tomls() {
        let text = std::fs::read_to_string(&file).unwrap();
        let table: toml::Table = toml::from_str(&text).unwrap();
        let schema = kind_of(&table, &file).schema();
        let value = serde_json::to_value(&table).unwrap();
        if let Err(why) = Validator::new(&schema).check(&value, &schema, "") {
            panic!("{}: {why}", file.display());
        }
    }
}

/// The validator refuses what the loaders refuse: an unknown key, a
/// missing required key, a string where a number goes, an unknown variant
/// tag. Without this test the validator above could accept everything.
#[test]
fn val_validator_refuses_bad_files() {
    let good = std::fs::read_to_string(root().join("scenarios/spiral.toml")).unwrap();
    let schema = InputKind::Scenario.schema();
    let check = |text: &str| {
        let value = serde_json::to_value(toml::from_str::<toml::Table>(text).unwrap()).unwrap();
        Validator::new(&schema).check(&value, &schema, "")
    };
    check(&good).unwrap();
    let bad = [
        (
            good.replace("[scenario]", "[scenario]\nduraton_s = 1.0"),
            "scenario.duraton_s",
        ),
        (
            good.replace("duration_s = 80.0", "duration_s = \"80\""),
            "scenario.duration_s",
        ),
        (good.replace("duration_s = 80.0", ""), "scenario.duration_s"),
        (
            good.replace("kind = \"log_spiral\"", "kind = \"spiral\""),
            "trajectory",
        ),
    ];
    for (text, field) in bad {
        assert_ne!(text, good, "the edit for {field} did not apply");
        let why = check(&text).expect_err(field);
        assert!(why.contains(field), "{why} does not name {field}");
    }
}

/// `hmauv schema KIND` prints the committed schema; `--out` refuses to
/// replace a file it did not write, and names it.
#[test]
fn val_schema_command_prints_and_refuses_foreign_files() {
    let out = Command::new(env!("CARGO_BIN_EXE_hmauv"))
        .args(["schema", "sweep"])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8(out.stdout).unwrap(),
        InputKind::Sweep.schema_text()
    );
    let dir = std::env::temp_dir().join(format!("hmauv-schema-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mine = dir.join("gains.schema.json");
    std::fs::write(&mine, "{\"my\": \"own file\"}\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_hmauv"))
        .args(["schema", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(!out.status.success());
    assert!(stderr.contains("gains.schema.json") && stderr.contains("not replaced"));
    assert_eq!(lines(&stderr), 1, "{stderr}");
    assert_eq!(
        std::fs::read_to_string(&mine).unwrap(),
        "{\"my\": \"own file\"}\n"
    );
    assert!(
        !dir.join("vehicle.schema.json").exists(),
        "wrote before refusing"
    );
    // A schema it wrote is replaced.
    std::fs::remove_file(&mine).unwrap();
    for _ in 0..2 {
        let out = Command::new(env!("CARGO_BIN_EXE_hmauv"))
            .args(["schema", "--out"])
            .arg(&dir)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn lines(text: &str) -> usize {
    text.lines().count()
}

/// The part of JSON Schema 2020-12 that the generated schemas use:
/// `$ref` into `$defs`, `type`, `properties`, `required`,
/// `additionalProperties: false`, `items`, `minItems`/`maxItems`, `const`,
/// `enum`, `oneOf` (exactly one), `anyOf` (at least one), `minimum`,
/// `exclusiveMinimum`, `maximum`. An error names the key path.
struct Validator<'a> {
    defs: &'a serde_json::Map<String, Value>,
}

impl<'a> Validator<'a> {
    fn new(root: &'a Value) -> Self {
        static EMPTY: std::sync::LazyLock<serde_json::Map<String, Value>> =
            std::sync::LazyLock::new(Default::default);
        Self {
            defs: root
                .get("$defs")
                .and_then(Value::as_object)
                .unwrap_or(&EMPTY),
        }
    }

    fn check(&self, v: &Value, s: &Value, path: &str) -> Result<(), String> {
        let at = |why: String| {
            Err(format!(
                "{}: {why}",
                if path.is_empty() { "(top level)" } else { path }
            ))
        };
        if let Some(r) = s.get("$ref").and_then(Value::as_str) {
            let name = r.strip_prefix("#/$defs/").unwrap();
            return self.check(v, &self.defs[name], path);
        }
        if let Some(types) = s.get("type") {
            let names: Vec<&str> = match types {
                Value::String(t) => vec![t],
                Value::Array(ts) => ts.iter().filter_map(Value::as_str).collect(),
                _ => vec![],
            };
            let fits = |t: &str| match t {
                "object" => v.is_object(),
                "array" => v.is_array(),
                "string" => v.is_string(),
                "boolean" => v.is_boolean(),
                "number" => v.is_number(),
                "integer" => v.is_i64() || v.is_u64(),
                "null" => v.is_null(),
                _ => false,
            };
            if !names.iter().any(|t| fits(t)) {
                return at(format!("expected {}, got {v}", names.join(" or ")));
            }
        }
        if let Some(c) = s.get("const")
            && c != v
        {
            return at(format!("expected {c}, got {v}"));
        }
        if let Some(e) = s.get("enum").and_then(Value::as_array)
            && !e.contains(v)
        {
            return at(format!("{v} is not one of {e:?}"));
        }
        if let Some(x) = v.as_f64() {
            if let Some(min) = s.get("minimum").and_then(Value::as_f64)
                && x < min
            {
                return at(format!("{x} < minimum {min}"));
            }
            if let Some(min) = s.get("exclusiveMinimum").and_then(Value::as_f64)
                && x <= min
            {
                return at(format!("{x} ≤ exclusive minimum {min}"));
            }
            if let Some(max) = s.get("maximum").and_then(Value::as_f64)
                && x > max
            {
                return at(format!("{x} > maximum {max}"));
            }
        }
        if let (Some(obj), Some(props)) = (
            v.as_object(),
            s.get("properties").and_then(Value::as_object),
        ) {
            let key_path = |k: &str| {
                if path.is_empty() {
                    k.to_owned()
                } else {
                    format!("{path}.{k}")
                }
            };
            for (k, item) in obj {
                match props.get(k) {
                    Some(ps) => self.check(item, ps, &key_path(k))?,
                    None if s.get("additionalProperties") == Some(&Value::Bool(false)) => {
                        return Err(format!("{}: unknown key", key_path(k)));
                    }
                    None => {}
                }
            }
            for r in s
                .get("required")
                .and_then(Value::as_array)
                .into_iter()
                .flatten()
            {
                let r = r.as_str().unwrap();
                if !obj.contains_key(r) {
                    return Err(format!("{}: required key missing", key_path(r)));
                }
            }
        }
        if let Some(arr) = v.as_array() {
            let len = arr.len() as u64;
            if let Some(min) = s.get("minItems").and_then(Value::as_u64)
                && len < min
            {
                return at(format!("{len} items, at least {min}"));
            }
            if let Some(max) = s.get("maxItems").and_then(Value::as_u64)
                && len > max
            {
                return at(format!("{len} items, at most {max}"));
            }
            if let Some(items) = s.get("items") {
                for (i, item) in arr.iter().enumerate() {
                    self.check(item, items, &format!("{path}[{i}]"))?;
                }
            }
        }
        if let Some(any) = s.get("anyOf").and_then(Value::as_array) {
            let errors: Vec<String> = any
                .iter()
                .filter_map(|a| self.check(v, a, path).err())
                .collect();
            if errors.len() == any.len() {
                return Err(errors.join("; or "));
            }
        }
        if let Some(one) = s.get("oneOf").and_then(Value::as_array) {
            let results: Vec<_> = one.iter().map(|a| self.check(v, a, path)).collect();
            let passed = results.iter().filter(|r| r.is_ok()).count();
            if passed != 1 {
                let errors: Vec<String> = results.into_iter().filter_map(Result::err).collect();
                return at(format!(
                    "fits {passed} of the {} forms ({})",
                    one.len(),
                    errors.join("; ")
                ));
            }
        }
        Ok(())
    }
}
