//! Fuzzing the validation layer: every built-in case, mutated (keys removed, values
//! replaced by extreme, negative, NaN, huge, wrong-typed and unicode values, tables
//! duplicated or emptied), is loaded, validated and sized in process. Whatever the input:
//! never a panic, never a hang, and either a valid case (that sizes, serialises and loads
//! back) or a bad-input error (exit code 2) whose message names a key.
//!
//! Bounded to a few thousand inputs per property so that it runs in well under a minute
//! under `cargo test --release`; docs/validation.md ("Bad input") says what it found.

use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::test_runner::Config;
use shockbed::case::size::{self, Limit};
use shockbed::case::{self, CaseError, Source, builtin};

/// Longest a load + validation + size estimate may take.
const PATIENCE: Duration = Duration::from_secs(2);

/// Inputs per property (`FUZZ_CASES` in the environment for a longer search).
fn cases() -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(3000)
}

/// Every built-in case as its resolved TOML table (every default written out, so every
/// key can be mutated).
fn tables() -> &'static [(String, toml::Table)] {
    static TABLES: std::sync::OnceLock<Vec<(String, toml::Table)>> = std::sync::OnceLock::new();
    TABLES.get_or_init(|| {
        builtin::all()
            .iter()
            .map(|b| {
                let case = case::load(&b.source(), &[]).expect("built-in cases are valid");
                let table = toml::from_str(&case.to_toml()).expect("resolved TOML parses");
                (b.name.to_string(), table)
            })
            .collect()
    })
}

/// The dotted paths of every value in `table` (tables and leaves), depth first.
fn paths(table: &toml::Table, prefix: &str, out: &mut Vec<String>) {
    for (key, value) in table {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        out.push(path.clone());
        if let toml::Value::Table(t) = value {
            paths(t, &path, out);
        }
    }
}

/// The values a mutated key takes: extremes, negatives, NaN, huge, wrong types, unicode.
fn hostile_values() -> Vec<toml::Value> {
    use toml::Value::*;
    let mut table = toml::Table::new();
    table.insert("x".into(), Float(1.0));
    vec![
        Float(0.0),
        Float(-0.0),
        Float(-1.0),
        Float(1e-300),
        Float(-1e-300),
        Float(1e300),
        Float(-1e300),
        Float(f64::MAX),
        Float(f64::MIN_POSITIVE),
        Float(f64::NAN),
        Float(f64::INFINITY),
        Float(f64::NEG_INFINITY),
        Float(1e6),
        Float(1e9),
        Float(0.999_999_999),
        Float(1.000_000_001),
        Integer(0),
        Integer(-1),
        Integer(1),
        Integer(3),
        Integer(i64::MAX),
        Integer(i64::MIN),
        Integer(1 << 40),
        Boolean(true),
        String(std::string::String::new()),
        String("é∂ƒ 😀 ∞ Ω".into()),
        String("nan".into()),
        String("x".repeat(10_000)),
        Array(vec![]),
        Array(vec![Float(f64::NAN)]),
        Array(vec![Float(1e300), Float(-1.0)]),
        Array(vec![Integer(1), String("two".into())]),
        Array(vec![Array(vec![Integer(1)])]),
        Table(table),
    ]
}

/// One mutation of a case's table.
#[derive(Debug, Clone)]
enum Mutation {
    /// Remove the key.
    Remove(usize),
    /// Replace its value by the `hostile_values()[v]`.
    Replace(usize, usize),
    /// Replace its value by that of another key (right name, wrong meaning).
    Swap(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let values = hostile_values().len();
    prop_oneof![
        any::<usize>().prop_map(Mutation::Remove),
        (any::<usize>(), 0..values).prop_map(|(k, v)| Mutation::Replace(k, v)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::Swap(a, b)),
    ]
}

fn get<'a>(table: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    let mut parts = path.split('.');
    let mut value = table.get(parts.next()?)?;
    for part in parts {
        value = value.as_table()?.get(part)?;
    }
    Some(value)
}

fn set(table: &mut toml::Table, path: &str, value: Option<toml::Value>) {
    let (parents, last) = match path.rsplit_once('.') {
        Some((p, l)) => (Some(p), l),
        None => (None, path),
    };
    let mut current = table;
    if let Some(parents) = parents {
        for part in parents.split('.') {
            match current.get_mut(part) {
                Some(toml::Value::Table(t)) => current = t,
                _ => return,
            }
        }
    }
    match value {
        Some(v) => {
            current.insert(last.to_string(), v);
        }
        None => {
            current.remove(last);
        }
    }
}

fn apply(table: &mut toml::Table, mutation: &Mutation) {
    let mut keys = Vec::new();
    paths(table, "", &mut keys);
    let key = |i: usize| keys[i % keys.len()].clone();
    match *mutation {
        Mutation::Remove(k) => set(table, &key(k), None),
        Mutation::Replace(k, v) => set(table, &key(k), Some(hostile_values()[v].clone())),
        Mutation::Swap(a, b) => {
            let value = get(table, &key(b)).cloned();
            set(table, &key(a), value);
        }
    }
}

/// The property every input must have: loaded, validated and sized in time, without a
/// panic, to a valid case that round-trips or to a message that names a key.
fn judge(origin: &str, text: &str, overrides: &[String]) -> Result<(), TestCaseError> {
    let source = Source {
        origin: origin.to_string(),
        text: text.to_string(),
    };
    let start = Instant::now();
    let loaded = case::load(&source, overrides);
    match loaded {
        Ok(case) => {
            let estimate = size::estimate(&case);
            prop_assert!(!estimate.bytes.is_nan(), "{estimate:?}");
            let _ = estimate.check(1, Limit::Flag(1e9));
            let _ = estimate.to_string();
            let again = case::load(
                &Source {
                    origin: "resolved".into(),
                    text: case.to_toml(),
                },
                &[],
            );
            prop_assert!(again.is_ok(), "the resolved case loads back: {again:?}");
        }
        Err(e) => {
            let message = e.to_string();
            let error = shockbed::Error::from(e);
            prop_assert_eq!(error.exit_code(), 2);
            prop_assert!(names_a_key(&error, &message), "no key named: {}", message);
        }
    }
    prop_assert!(start.elapsed() < PATIENCE, "took {:?}", start.elapsed());
    Ok(())
}

/// Whether a bad-input message names the key at fault: an `Invalid`'s key, or for a
/// syntax error toml's key path or quoted line.
fn names_a_key(error: &shockbed::Error, message: &str) -> bool {
    match error {
        shockbed::Error::Case(CaseError::Invalid { invalid, .. }) => {
            !invalid.key.is_empty() && message.contains(&invalid.key)
        }
        // toml's parse errors quote the line with a caret under the key; a value of the
        // wrong type found after --set says `in `key``
        shockbed::Error::Case(CaseError::Syntax { .. }) => {
            message.contains("at line ") || message.contains("in `") || message.contains("key `")
        }
        shockbed::Error::Case(CaseError::Override { .. }) => message.contains("--set"),
        _ => false,
    }
}

fn case_index() -> impl Strategy<Value = usize> {
    0..tables().len()
}

proptest! {
    #![proptest_config(Config { cases: cases(), failure_persistence: None, ..Config::default() })]

    /// Up to three mutations of one built-in case, as a file.
    #[test]
    fn mutated_case_files_are_valid_or_refused_by_key(
        which in case_index(),
        mutations in prop::collection::vec(mutation(), 1..4),
    ) {
        let (name, table) = &tables()[which];
        let mut table = table.clone();
        for m in &mutations {
            apply(&mut table, m);
        }
        let text = toml::to_string(&table).unwrap_or_default();
        judge(name, &text, &[])?;
    }

    /// A hostile value through `--set` on one key of one built-in case.
    #[test]
    fn hostile_overrides_are_valid_or_refused_by_key(
        which in case_index(),
        key in any::<usize>(),
        value in 0..hostile_values().len(),
    ) {
        let (name, table) = &tables()[which];
        let mut keys = Vec::new();
        paths(table, "", &mut keys);
        let key = &keys[key % keys.len()];
        let value = match &hostile_values()[value] {
            toml::Value::String(s) => format!("{s:?}"),
            toml::Value::Float(f) if f.is_nan() => "nan".into(),
            toml::Value::Float(f) if f.is_infinite() => if *f > 0.0 { "inf".into() } else { "-inf".into() },
            v => v.to_string(),
        };
        let text = toml::to_string(table).expect("built-in tables serialise");
        judge(name, &text, &[format!("{key}={value}")])?;
    }

    /// A table written twice, or a key twice, or the text cut short: a syntax error that
    /// names its line, never a panic.
    #[test]
    fn duplicated_tables_and_cut_files_are_refused(
        which in case_index(),
        table_index in any::<usize>(),
        cut in any::<usize>(),
    ) {
        let (name, table) = &tables()[which];
        let text = toml::to_string(table).expect("built-in tables serialise");
        let headers: Vec<&str> = text.lines().filter(|l| l.starts_with('[')).collect();
        if let Some(header) = headers.get(table_index % headers.len().max(1)) {
            judge(name, &format!("{text}\n{header}\n"), &[])?;
        }
        let first_key = text.lines().find(|l| l.contains(" = ")).unwrap_or("name = \"x\"");
        judge(name, &format!("{first_key}\n{text}"), &[])?;
        let mut end = cut % (text.len() + 1);
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        judge(name, &text[..end], &[])?;
    }
}
