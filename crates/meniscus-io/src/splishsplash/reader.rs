//! Reading values out of SPlisHSPlasH's JSON the way SPlisHSPlasH does (its `SceneLoader::readValue`), while
//! remembering which keys were used so that the others can be reported.
//!
//! SPlisHSPlasH reads its JSON with nlohmann::json: a boolean parameter accepts `true`/`false` or any integer
//! (non-zero is true: `"isDynamic": 1`), and a numeric parameter accepts a number or a boolean (1/0).

use meniscus_sph::{Real, Vec3};
use serde_json::{Map, Value};
use std::collections::BTreeSet;

/// A key path (`RigidBodies[1].isDynamic`) and what is wrong with its value.
pub(super) type Keyed = (String, String);

/// Reads JSON values and remembers which keys were used, to report the rest.
pub(super) struct Reader {
    pub(super) used: BTreeSet<String>,
    pub(super) warnings: Vec<String>,
}

/// `path.key`, or `key` at the top level.
pub(super) fn join(path: &str, key: &str) -> String {
    if path.is_empty() { key.to_string() } else { format!("{path}.{key}") }
}

/// The value as SPlisHSPlasH reads a boolean parameter: `true`/`false`, or an integer (non-zero is true).
/// A fractional number or any other type is refused (SPlisHSPlasH stops with an error on those).
pub(super) fn json_bool(v: &Value) -> Option<bool> {
    match v {
        Value::Bool(b) => Some(*b),
        Value::Number(n) => n.as_i64().map(|i| i != 0).or_else(|| n.as_u64().map(|u| u != 0)),
        _ => None,
    }
}

/// The value as SPlisHSPlasH reads a numeric parameter: a number, or a boolean as 1/0.
pub(super) fn json_number(v: &Value) -> Option<f64> {
    match v {
        Value::Bool(b) => Some(f64::from(u8::from(*b))),
        v => v.as_f64(),
    }
}

impl Reader {
    pub(super) fn new() -> Self {
        Self { used: BTreeSet::new(), warnings: Vec::new() }
    }

    pub(super) fn get<'v>(&mut self, obj: &'v Map<String, Value>, path: &str, key: &str) -> Option<&'v Value> {
        let value = obj.get(key)?;
        self.used.insert(join(path, key));
        Some(value)
    }

    pub(super) fn number(&mut self, obj: &Map<String, Value>, path: &str, key: &str) -> Result<Option<Real>, Keyed> {
        Ok(self.number_f64(obj, path, key)?.map(|x| x as Real))
    }

    /// A number at full (double) precision.
    pub(super) fn number_f64(&mut self, obj: &Map<String, Value>, path: &str, key: &str) -> Result<Option<f64>, Keyed> {
        match self.get(obj, path, key) {
            None => Ok(None),
            Some(v) => json_number(v).map(Some).ok_or_else(|| (join(path, key), format!("expected a number, not {v}"))),
        }
    }

    pub(super) fn boolean(&mut self, obj: &Map<String, Value>, path: &str, key: &str) -> Result<Option<bool>, Keyed> {
        match self.get(obj, path, key) {
            None => Ok(None),
            Some(v) => json_bool(v)
                .map(Some)
                .ok_or_else(|| (join(path, key), format!("expected true, false or an integer (0 is false), not {v}"))),
        }
    }

    pub(super) fn string(&mut self, obj: &Map<String, Value>, path: &str, key: &str) -> Result<Option<String>, Keyed> {
        match self.get(obj, path, key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.clone())),
            Some(v) => Err((join(path, key), format!("expected a string, not {v}"))),
        }
    }

    pub(super) fn vec3(&mut self, obj: &Map<String, Value>, path: &str, key: &str) -> Result<Option<Vec3>, Keyed> {
        Ok(self.vec3_f64(obj, path, key)?.map(|c| Vec3::new(c[0] as Real, c[1] as Real, c[2] as Real)))
    }

    /// Three numbers at full (double) precision, as SPlisHSPlasH computes with them.
    pub(super) fn vec3_f64(
        &mut self,
        obj: &Map<String, Value>,
        path: &str,
        key: &str,
    ) -> Result<Option<[f64; 3]>, Keyed> {
        let Some(v) = self.get(obj, path, key) else { return Ok(None) };
        let bad = || (join(path, key), "expected an array of three numbers".to_string());
        let a = v.as_array().filter(|a| a.len() == 3).ok_or_else(bad)?;
        let c: Vec<f64> = a.iter().map(json_number).collect::<Option<_>>().ok_or_else(bad)?;
        Ok(Some([c[0], c[1], c[2]]))
    }

    /// Every leaf key path of `value` under `path` that was not used (a used object counts as used whole
    /// only if it is a leaf).
    pub(super) fn unused(&self, value: &Value, path: &str, out: &mut Vec<String>) {
        match value {
            Value::Object(map) => {
                for (k, v) in map {
                    let p = join(path, k);
                    if !self.used.contains(&p) || v.is_object() || v.is_array() {
                        if v.is_object() || v.is_array() {
                            self.unused(v, &p, out);
                        } else {
                            out.push(p);
                        }
                    }
                }
            }
            Value::Array(items) if items.iter().any(|v| v.is_object()) => {
                for (i, v) in items.iter().enumerate() {
                    self.unused(v, &format!("{path}[{i}]"), out);
                }
            }
            _ if !path.is_empty() && !self.used.contains(path) => out.push(path.to_string()),
            _ => {}
        }
    }
}

/// `value` as a JSON object, or an error naming `path`.
pub(super) fn object<'v>(value: &'v Value, path: &str) -> Result<&'v Map<String, Value>, Keyed> {
    value.as_object().ok_or_else(|| (path.to_string(), "expected a JSON object".into()))
}
