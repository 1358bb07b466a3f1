//! `--set KEY=VALUE`: dotted-path overrides applied to a parsed case before deserialisation.

use super::CaseError;

/// Applies every `KEY=VALUE` to `table`; returns the keys set. A value is read as TOML
/// (`0.55`, `true`, `[1e-3, 2e-3]`, `"hllc"`), or as a bare string if it is not TOML.
pub(super) fn apply(
    table: &mut toml::Table,
    assignments: &[String],
) -> Result<Vec<String>, CaseError> {
    let mut keys = Vec::new();
    for assignment in assignments {
        let fail = |reason: &str| CaseError::Override {
            assignment: assignment.clone(),
            reason: reason.to_string(),
        };
        let (key, raw) = assignment
            .split_once('=')
            .ok_or_else(|| fail("expected KEY=VALUE, e.g. column.phi0=0.55"))?;
        let key = key.trim();
        if key.is_empty() || key.split('.').any(str::is_empty) {
            return Err(fail("the key must be a dotted path such as column.phi0"));
        }
        let value = parse_value(raw.trim());
        let mut parts: Vec<&str> = key.split('.').collect();
        let last = parts.pop().expect("split yields at least one part");
        let mut current = &mut *table;
        for part in parts {
            let entry = current
                .entry(part.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            current = match entry {
                toml::Value::Table(t) => t,
                _ => return Err(fail(&format!("`{part}` is a value, not a table"))),
            };
        }
        current.insert(last.to_string(), value);
        keys.push(key.to_string());
    }
    Ok(keys)
}

fn parse_value(raw: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_nested_values_with_toml_types() {
        let mut t: toml::Table = toml::from_str("[column]\nphi0 = 0.5\n").unwrap();
        let keys = apply(
            &mut t,
            &[
                "column.phi0=0.55".into(),
                "numerics.scheme=implicit".into(),
                "output.times=[1e-3]".into(),
            ],
        )
        .unwrap();
        assert_eq!(keys, ["column.phi0", "numerics.scheme", "output.times"]);
        assert_eq!(t["column"]["phi0"].as_float(), Some(0.55));
        assert_eq!(t["numerics"]["scheme"].as_str(), Some("implicit"));
        assert_eq!(t["output"]["times"].as_array().map(Vec::len), Some(1));
    }

    #[test]
    fn rejects_malformed_assignments() {
        let mut t = toml::Table::new();
        assert!(apply(&mut t, &["phi0".into()]).is_err());
        assert!(apply(&mut t, &["a..b=1".into()]).is_err());
        t.insert("name".into(), toml::Value::String("x".into()));
        assert!(apply(&mut t, &["name.sub=1".into()]).is_err());
    }
}
