//! Conversions between rhai values and the core's types: numbers that may be
//! written as integers, and maps read through serde so that an unknown key
//! or a wrong type is an error naming it.

use rhai::{Dynamic, EvalAltResult, Map, Position};
use serde::de::DeserializeOwned;

pub type RResult<T> = Result<T, Box<EvalAltResult>>;

/// A runtime error with `message`; rhai adds the script position of the call.
pub fn fail<T>(message: impl Into<String>) -> RResult<T> {
    Err(EvalAltResult::ErrorRuntime(Dynamic::from(message.into()), Position::NONE).into())
}

/// An array of floats for a script.
pub fn float_array(xs: impl IntoIterator<Item = f64>) -> Dynamic {
    xs.into_iter().map(Dynamic::from_float).collect::<rhai::Array>().into()
}

/// A map for a script from `(key, value)` pairs, in order.
pub fn record<const N: usize>(entries: [(&str, Dynamic); N]) -> Map {
    entries.into_iter().map(|(k, v)| (k.into(), v)).collect()
}

/// A number given as a float or an integer (`move_to(1, …)` means 1.0).
pub fn number(value: &Dynamic, what: &str) -> RResult<f64> {
    if let Ok(f) = value.as_float() {
        Ok(f)
    } else if let Ok(i) = value.as_int() {
        Ok(i as f64)
    } else {
        fail(format!("{what} must be a number, got {} ({value})", value.type_name()))
    }
}

/// A rhai value as JSON (integers stay integers, so serde reads them as floats or counts).
pub fn to_json(value: &Dynamic) -> RResult<serde_json::Value> {
    use serde_json::Value;
    Ok(if value.is_unit() {
        Value::Null
    } else if let Ok(b) = value.as_bool() {
        Value::Bool(b)
    } else if let Ok(i) = value.as_int() {
        Value::from(i)
    } else if let Ok(f) = value.as_float() {
        serde_json::Number::from_f64(f).map(Value::Number).ok_or_else(|| {
            Box::new(EvalAltResult::ErrorRuntime(
                format!("{f} is not a finite number").into(),
                Position::NONE,
            ))
        })?
    } else if value.is_string() {
        Value::String(value.clone().into_string().unwrap_or_default())
    } else if value.is_map() {
        let map = value.clone().cast::<Map>();
        Value::Object(map.iter().map(|(k, v)| Ok((k.to_string(), to_json(v)?))).collect::<RResult<_>>()?)
    } else if value.is_array() {
        Value::Array(
            value.clone().into_array().unwrap_or_default().iter().map(to_json).collect::<RResult<_>>()?,
        )
    } else {
        return fail(format!("a {} cannot be a setting", value.type_name()));
    })
}

/// Reads `T` from `map`, starting from `base` (its unspecified fields keep their values).
pub fn from_map<T: DeserializeOwned + serde::Serialize>(base: &T, map: &Map, what: &str) -> RResult<T> {
    let mut merged = serde_json::to_value(base).map_err(|e| format!("{what}: {e}"))?;
    if let serde_json::Value::Object(obj) = &mut merged {
        for (k, v) in map {
            obj.insert(k.to_string(), to_json(v)?);
        }
    }
    serde_json::from_value(merged).or_else(|e| fail(format!("{what}: {e}")))
}

/// A string option of a map (absent: `None`).
pub fn opt_string(map: &Map, key: &str) -> RResult<Option<String>> {
    match map.get(key) {
        None => Ok(None),
        Some(v) if v.is_string() => Ok(Some(v.clone().into_string().unwrap_or_default())),
        Some(v) => fail(format!("option {key} must be a string, got {}", v.type_name())),
    }
}
