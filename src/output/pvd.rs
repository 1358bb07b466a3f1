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
