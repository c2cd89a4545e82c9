//! Layering of TOML tables: a scenario's keys over a preset's serialized form, with the
//! checks that name the key (unknown key, wrong type), and `--set` overrides.

pub(crate) use appell::error::escape_control;
use std::collections::BTreeSet;
use std::path::Path;

use serde::de::DeserializeOwned;
use toml::{Table, Value};

use super::error::{Origin, ScenarioError};

/// The file and the keys that came from `--set`, for error messages.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ctx<'a> {
    pub file: &'a Path,
    pub overridden: &'a BTreeSet<String>,
}

impl Ctx<'_> {
    /// Whether `key` (or a table above it, or a key below it) was set by an override. An
    /// array element `key[i]` counts as below `key`.
    pub fn origin(&self, key: &str) -> Origin {
        let hit = self
            .overridden
            .iter()
            .any(|o| within(key, o) || within(o, key));
        if hit { Origin::Override } else { Origin::File }
    }
    pub fn unknown(&self, key: String) -> ScenarioError {
        ScenarioError::UnknownKey {
            file: self.file.to_path_buf(),
            origin: self.origin(&key),
            key: escape_control(&key),
        }
    }
    pub fn wrong_type(&self, key: String, expected: &'static str, found: &Value) -> ScenarioError {
        ScenarioError::WrongType {
            file: self.file.to_path_buf(),
            origin: self.origin(&key),
            expected,
            found: describe(found),
            key: escape_control(&key),
        }
    }
    pub fn invalid(&self, key: String, reason: &'static str, value: f64) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.file.to_path_buf(),
            origin: self.origin(&key),
            reason,
            value,
            key: escape_control(&key),
        }
    }
    pub fn value_error(&self, key: String, message: &str) -> ScenarioError {
        ScenarioError::Value {
            file: self.file.to_path_buf(),
            origin: self.origin(&key),
            message: one_line(message),
            key: escape_control(&key),
        }
    }
}

/// Whether the dotted key `key` is `top` or lies below it (`top.x`, `top[0]`).
fn within(key: &str, top: &str) -> bool {
    key.strip_prefix(top)
        .is_some_and(|r| r.is_empty() || r.starts_with(['.', '[']))
}

/// `message` on one line (any control character left, such as a lone `\r` in a quoted
/// value, escaped).
pub(crate) fn one_line(message: &str) -> String {
    let joined = message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ");
    escape_control(&joined)
}

/// `prefix.key`.
pub(crate) fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// What a reference value's type asks for, in words.
pub(crate) fn expected(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a number",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date-time",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

/// A given value in words: its TOML type and, for scalars, the value.
pub(crate) fn describe(v: &Value) -> String {
    match v {
        Value::String(s) => format!("string {s:?}"),
        Value::Integer(i) => format!("integer {i}"),
        Value::Float(x) => format!("float {x}"),
        Value::Boolean(b) => format!("boolean {b}"),
        Value::Datetime(d) => format!("date-time {d}"),
        Value::Array(a) => format!("array of {} element(s)", a.len()),
        Value::Table(_) => "a table".to_string(),
    }
}

/// The result of layering a user table over a reference.
#[derive(Debug, Default)]
pub(crate) struct Merged {
    /// Reference with the user's values in place.
    pub table: Table,
    /// Every value the user gave (leaves, arrays, and whole tables whose `model` changed),
    /// with its full dotted key, relative to the merged table.
    pub units: Vec<(Vec<String>, Value)>,
}

/// Layers `user` over `reference` (both the content of the table at `prefix`). Keys of
/// `user` absent from `reference` are errors unless listed in `optional` (full dotted keys of
/// optional numbers). A table whose tag `model` differs from the reference's replaces it
/// whole (another variant of an enumeration: its keys are then checked by the typed
/// deserialization).
pub(crate) fn merge(
    ctx: &Ctx<'_>,
    prefix: &str,
    reference: &Table,
    user: &Table,
    optional: &[&str],
) -> Result<Merged, ScenarioError> {
    let mut merged = Merged {
        table: reference.clone(),
        units: Vec::new(),
    };
    let mut rel = Vec::new();
    merge_into(
        ctx,
        prefix,
        &mut rel,
        &mut merged.table,
        user,
        optional,
        &mut merged.units,
    )?;
    Ok(merged)
}

fn merge_into(
    ctx: &Ctx<'_>,
    prefix: &str,
    rel: &mut Vec<String>,
    out: &mut Table,
    user: &Table,
    optional: &[&str],
    units: &mut Vec<(Vec<String>, Value)>,
) -> Result<(), ScenarioError> {
    for (k, uv) in user {
        let key = join(prefix, k);
        rel.push(k.clone());
        let Some(rv) = out.get(k).cloned() else {
            if optional.contains(&key.as_str()) {
                let v = match uv {
                    Value::Float(_) => uv.clone(),
                    Value::Integer(i) => Value::Float(*i as f64),
                    _ => return Err(ctx.wrong_type(key, "a number", uv)),
                };
                units.push((rel.clone(), v.clone()));
                out.insert(k.clone(), v);
                rel.pop();
                continue;
            }
            return Err(ctx.unknown(key));
        };
        match (&rv, uv) {
            (Value::Table(rt), Value::Table(ut)) => {
                let tag_changed = match (rt.get("model"), ut.get("model")) {
                    (Some(Value::String(a)), Some(Value::String(b))) => a != b,
                    (Some(r @ Value::String(_)), Some(other)) => {
                        return Err(ctx.wrong_type(join(&key, "model"), expected(r), other));
                    }
                    _ => false,
                };
                if tag_changed {
                    units.push((rel.clone(), uv.clone()));
                    out.insert(k.clone(), uv.clone());
                } else {
                    let mut sub = rt.clone();
                    merge_into(ctx, &key, rel, &mut sub, ut, optional, units)?;
                    out.insert(k.clone(), Value::Table(sub));
                }
            }
            _ => {
                let v = leaf(ctx, &key, &rv, uv)?;
                units.push((rel.clone(), v.clone()));
                out.insert(k.clone(), v);
            }
        }
        rel.pop();
    }
    Ok(())
}

/// A user leaf checked against the reference's type (integers where numbers are expected
/// become floats).
fn leaf(ctx: &Ctx<'_>, key: &str, rv: &Value, uv: &Value) -> Result<Value, ScenarioError> {
    Ok(match (rv, uv) {
        (Value::Float(_), Value::Float(_)) => uv.clone(),
        (Value::Float(_), Value::Integer(i)) => Value::Float(*i as f64),
        (Value::Integer(_), Value::Integer(i)) => {
            if *i < 0 {
                return Err(ctx.invalid(key.to_string(), "must be non-negative", *i as f64));
            }
            uv.clone()
        }
        (Value::String(_), Value::String(_)) | (Value::Boolean(_), Value::Boolean(_)) => uv.clone(),
        (Value::Array(ra), Value::Array(ua)) => {
            if let Some(r0) = ra.first() {
                if ua.len() != ra.len() {
                    return Err(ScenarioError::WrongType {
                        file: ctx.file.to_path_buf(),
                        origin: ctx.origin(key),
                        key: key.to_string(),
                        expected: match ra.len() {
                            2 => "an array of 2 numbers",
                            3 => "an array of 3 numbers",
                            _ => "an array of the preset's length",
                        },
                        found: describe(uv),
                    });
                }
                let mut v = Vec::with_capacity(ua.len());
                for (i, e) in ua.iter().enumerate() {
                    v.push(leaf(
                        ctx,
                        &format!("{key}[{i}]"),
                        ra.get(i).unwrap_or(r0),
                        e,
                    )?);
                }
                Value::Array(v)
            } else {
                uv.clone()
            }
        }
        _ => return Err(ctx.wrong_type(key.to_string(), expected(rv), uv)),
    })
}

/// Sets `value` at the relative key `path` of `table`, creating tables on the way.
pub(crate) fn set_path(table: &mut Table, path: &[String], value: Value) {
    let (last, init) = path.split_last().expect("non-empty path");
    let mut t = table;
    for k in init {
        let entry = t
            .entry(k.clone())
            .or_insert_with(|| Value::Table(Table::new()));
        if !entry.is_table() {
            *entry = Value::Table(Table::new());
        }
        t = entry.as_table_mut().expect("made a table");
    }
    t.insert(last.clone(), value);
}

/// Deserializes the merged table into `T`; on failure finds the user's value at fault by
/// applying the values one at a time to the reference (which deserializes by construction)
/// and names its key.
pub(crate) fn typed<T: DeserializeOwned>(
    ctx: &Ctx<'_>,
    prefix: &str,
    reference: &Table,
    merged: &Merged,
) -> Result<T, ScenarioError> {
    match Value::Table(merged.table.clone()).try_into::<T>() {
        Ok(v) => Ok(v),
        Err(e) => {
            for (path, v) in &merged.units {
                let mut t = reference.clone();
                set_path(&mut t, path, v.clone());
                if let Err(e) = Value::Table(t).try_into::<T>() {
                    return Err(ctx.value_error(join(prefix, &path.join(".")), e.message()));
                }
            }
            Err(ctx.value_error(prefix.to_string(), e.message()))
        }
    }
}

/// Parses one `--set KEY=VALUE`: the key split at dots, the value as a TOML value (number,
/// boolean, quoted string, array, inline table) or else as a bare string.
pub(crate) fn parse_override(arg: &str) -> Result<(Vec<String>, Value), ScenarioError> {
    let bad = |reason| ScenarioError::BadOverride {
        arg: arg.to_string(),
        reason,
    };
    let (key, value) = arg
        .split_once('=')
        .ok_or_else(|| bad("expected KEY=VALUE"))?;
    let path: Vec<String> = key
        .trim()
        .split('.')
        .map(|s| s.trim().to_string())
        .collect();
    if path.iter().any(String::is_empty) {
        return Err(bad("empty key or key segment"));
    }
    let value = value.trim();
    let parsed = format!("v = {value}")
        .parse::<Table>()
        .ok()
        .and_then(|mut t| t.remove("v"));
    Ok((
        path,
        parsed.unwrap_or_else(|| Value::String(value.to_string())),
    ))
}

/// Applies overrides to the whole scenario table; returns their dotted keys (the key of
/// every value written, so an inline table's leaves rather than the table).
pub(crate) fn apply_overrides(
    file: &Path,
    table: &mut Table,
    overrides: &[(Vec<String>, Value)],
) -> Result<BTreeSet<String>, ScenarioError> {
    let mut keys = BTreeSet::new();
    for (path, value) in overrides {
        apply_override(file, table, &mut path.clone(), value, &mut keys)?;
    }
    Ok(keys)
}

/// Writes one override at `path` of `table`. A non-empty inline table merges into what is
/// there key by key, exactly as the dotted overrides of its values would (`run={speed=3}` is
/// `run.speed=3`), unless it names another variant of a tagged table (a `model` other than
/// the one there), whose keys then replace the old variant's; an empty one over a table
/// changes nothing; any other value replaces what is at `path`.
fn apply_override(
    file: &Path,
    table: &mut Table,
    path: &mut Vec<String>,
    value: &Value,
    keys: &mut BTreeSet<String>,
) -> Result<(), ScenarioError> {
    if let Value::Table(t) = value
        && !t.is_empty()
    {
        let existing = path
            .iter()
            .try_fold(&*table, |t, k| t.get(k).and_then(Value::as_table));
        let tag = |t: &Table| t.get("model").cloned();
        if let Some(old) = existing
            && tag(t).is_some()
            && tag(old).is_some()
            && tag(t) != tag(old)
        {
            set_path(table, path, value.clone());
            leaf_keys(path, value, keys);
            return Ok(());
        }
        for (k, v) in t {
            path.push(k.clone());
            apply_override(file, table, path, v, keys)?;
            path.pop();
        }
        return Ok(());
    }
    // A scalar on the way must not be silently replaced by a table.
    let (last, init) = path.split_last().expect("non-empty path");
    let mut t: Option<&Table> = Some(table);
    for (i, k) in init.iter().enumerate() {
        t = match t.and_then(|t| t.get(k)) {
            Some(Value::Table(sub)) => Some(sub),
            Some(other) => {
                return Err(ScenarioError::WrongType {
                    file: file.to_path_buf(),
                    key: path[..=i].join("."),
                    expected: "a table",
                    found: describe(other),
                    origin: Origin::Override,
                });
            }
            None => None,
        };
    }
    if value.is_table() && matches!(t.and_then(|t| t.get(last)), Some(Value::Table(_))) {
        return Ok(());
    }
    set_path(table, path, value.clone());
    keys.insert(path.join("."));
    Ok(())
}

/// The dotted keys the overrides write, in the order given: an inline table's leaves (an
/// empty one its own key), as [`apply_overrides`] records them.
pub(crate) fn override_keys(overrides: &[(Vec<String>, Value)]) -> Vec<String> {
    fn leaves(path: &mut Vec<String>, value: &Value, keys: &mut Vec<String>) {
        match value {
            Value::Table(t) if !t.is_empty() => {
                for (k, v) in t {
                    path.push(k.clone());
                    leaves(path, v, keys);
                    path.pop();
                }
            }
            _ => keys.push(path.join(".")),
        }
    }
    let mut keys = Vec::new();
    for (path, value) in overrides {
        leaves(&mut path.clone(), value, &mut keys);
    }
    keys
}

/// The dotted keys of `value`'s leaves below `path` into `keys`.
fn leaf_keys(path: &mut Vec<String>, value: &Value, keys: &mut BTreeSet<String>) {
    match value {
        Value::Table(t) if !t.is_empty() => {
            for (k, v) in t {
                path.push(k.clone());
                leaf_keys(path, v, keys);
                path.pop();
            }
        }
        _ => {
            keys.insert(path.join("."));
        }
    }
}
