//! ParaView `.pvd` collections: a time series of VTK XML files.

use std::path::Path;

use crate::error::Result;

/// Writes `path` listing `(time, file)` pairs, files relative to the `.pvd`'s folder.
pub fn write_series(path: &Path, entries: &[(f64, String)]) -> Result<()> {
    let parts: Vec<(f64, Vec<String>)> = entries
        .iter()
        .map(|(t, file)| (*t, vec![file.clone()]))
        .collect();
    write_parts(path, &parts)
}

/// Writes `path` listing, per time, several files shown together (part 0, 1, …: parcels
/// and gas fields of one snapshot).
pub fn write_parts(path: &Path, entries: &[(f64, Vec<String>)]) -> Result<()> {
    let mut text = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, files) in entries {
        for (part, file) in files.iter().enumerate() {
            text.push_str(&format!(
                "    <DataSet timestep=\"{}\" group=\"\" part=\"{part}\" file=\"{file}\"/>\n",
                super::csv::format_number(*t)
            ));
        }
    }
    text.push_str("  </Collection>\n</VTKFile>\n");
    super::write_file(path, &text)
}

/// The `(time, files)` entries of a collection [`write_parts`] wrote (a missing file has
/// none), so that a run continued in place can list its earlier snapshots again.
pub fn read_parts(path: &Path) -> Result<Vec<(f64, Vec<String>)>> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(crate::error::Error::io(path, e)),
    };
    let attribute = |line: &str, name: &str| -> Option<String> {
        let start = line.find(&format!("{name}=\""))? + name.len() + 2;
        let end = start + line[start..].find('"')?;
        Some(line[start..end].to_string())
    };
    let mut parts: Vec<(f64, Vec<String>)> = Vec::new();
    for line in text
        .lines()
        .filter(|l| l.trim_start().starts_with("<DataSet"))
    {
        let (Some(t), Some(part), Some(file)) = (
            attribute(line, "timestep").and_then(|t| t.parse::<f64>().ok()),
            attribute(line, "part"),
            attribute(line, "file"),
        ) else {
            continue;
        };
        match parts.last_mut() {
            Some((last, files)) if *last == t && part != "0" => files.push(file),
            _ => parts.push((t, vec![file])),
        }
    }
    Ok(parts)
}

#[cfg(test)]
mod tests {
    #[test]
    fn parts_read_back_as_written() {
        let dir = std::env::temp_dir().join(format!("shockbed-pvd-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("series.pvd");
        let parts = vec![
            (0.0, vec!["a_0.vtu".to_string(), "b_0.vti".to_string()]),
            (2.5e-4, vec!["a_1.vtu".to_string(), "b_1.vti".to_string()]),
        ];
        super::write_parts(&path, &parts).unwrap();
        assert_eq!(super::read_parts(&path).unwrap(), parts);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
