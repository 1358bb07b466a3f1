//! The built-in cases: every TOML file under the repository's `cases/`, compiled in.

use include_dir::{Dir, include_dir};

use super::{CaseError, Source, nearest};

static CASES: Dir<'static> = include_dir!("$CARGO_MANIFEST_DIR/cases");

/// The case `run` uses when given none.
pub const DEFAULT_CASE: &str = "cmp-pic/C-1.56-0.5-quick";

/// A built-in case: its name (path under `cases/` without `.toml`) and text.
#[derive(Debug, Clone)]
pub struct Builtin {
    /// The path under `cases/` without `.toml`, e.g. `cmp-pic/C-1.56-0.5-quick`.
    pub name: String,
    /// The TOML text.
    pub text: &'static str,
}

impl Builtin {
    /// The first comment line of the file, the case's one-line description.
    pub fn description(&self) -> &'static str {
        self.text
            .lines()
            .find_map(|l| l.strip_prefix('#'))
            .map(str::trim)
            .unwrap_or("")
    }

    /// The case as a [`Source`] named `built-in case NAME`.
    pub fn source(&self) -> Source {
        Source {
            origin: format!("built-in case {}", self.name),
            text: self.text.to_string(),
        }
    }
}

/// Every built-in case, sorted by name.
pub fn all() -> Vec<Builtin> {
    let mut out = Vec::new();
    collect(&CASES, &mut out);
    out.sort_by(|a, b| a.name.cmp(&b.name));
    out
}

fn collect(dir: &'static Dir<'static>, out: &mut Vec<Builtin>) {
    for file in dir.files() {
        let path = file.path();
        if path.extension().is_some_and(|e| e == "toml")
            && let Some(text) = file.contents_utf8()
        {
            let name = path.with_extension("").to_string_lossy().replace('\\', "/");
            out.push(Builtin { name, text });
        }
    }
    for sub in dir.dirs() {
        collect(sub, out);
    }
}

/// The built-in case of that name, or an error naming the nearest one.
pub fn find(name: &str) -> Result<Builtin, CaseError> {
    let cases = all();
    if let Some(c) = cases.iter().find(|c| c.name == name) {
        return Ok(c.clone());
    }
    let suggestion = nearest(name, cases.iter().map(|c| c.name.as_str()))
        .map(|n| format!(" (did you mean `{n}`?)"))
        .unwrap_or_default();
    Err(CaseError::UnknownCase {
        name: name.to_string(),
        suggestion,
    })
}
