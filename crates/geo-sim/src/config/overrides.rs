//! `--set dotted.key=value` overrides, applied to the parsed document.

use crate::error::ConfigError;

/// Applies `dotted.key=value` to the document. The value is read as a TOML value
/// (`500`, `1e-3`, `"rapier"`, `true`); a bare word that is not TOML is taken as a string.
/// An array element is addressed by its index: `control_points.0.depth=0.1`.
pub fn apply_override(doc: &mut toml::Table, arg: &str) -> Result<(), ConfigError> {
    let err = |message: String| ConfigError::Override {
        arg: arg.to_string(),
        message,
    };
    let (key, raw) = arg
        .split_once('=')
        .ok_or_else(|| err("expected dotted.key=value".into()))?;
    let key = key.trim();
    let raw = raw.trim();
    if key.is_empty() {
        return Err(err("empty key".into()));
    }
    let value = match format!("v = {raw}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(raw.into())),
        Err(_) => toml::Value::String(raw.to_string()),
    };
    let parts: Vec<&str> = key.split('.').collect();
    let mut cur: &mut toml::Value = {
        // Work on a Value so that tables and arrays are navigated alike.
        let first = parts[0];
        if parts.len() == 1 {
            doc.insert(first.to_string(), value);
            return Ok(());
        }
        doc.entry(first.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
    };
    for (depth, part) in parts.iter().enumerate().skip(1) {
        let last = depth == parts.len() - 1;
        cur = match cur {
            toml::Value::Table(t) => {
                if last {
                    t.insert(part.to_string(), value);
                    return Ok(());
                }
                t.entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(a) => {
                let idx: usize = part.parse().map_err(|_| {
                    err(format!(
                        "{} is an array: expected an index, got {part}",
                        parts[..depth].join(".")
                    ))
                })?;
                let len = a.len();
                let slot = a.get_mut(idx).ok_or_else(|| {
                    err(format!(
                        "index {idx} out of range: {} has {len} entries",
                        parts[..depth].join(".")
                    ))
                })?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => {
                return Err(err(format!(
                    "{} is a value, not a table",
                    parts[..depth].join(".")
                )));
            }
        };
    }
    Ok(())
}
