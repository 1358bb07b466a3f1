//! VTK XML image data (`.vti`): cell fields of a uniform grid, raw binary appended data.

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};

/// Writes cell fields of an `nx × ny × nz` image (x fastest; missing axes have one cell) with
/// the given origin and spacing. Every field must hold one value per cell.
pub fn write_image(
    path: &Path,
    cells: [usize; 3],
    origin: [f64; 3],
    spacing: [f64; 3],
    fields: &[(&str, &[f64])],
) -> Result<()> {
    let n: usize = cells.iter().product();
    if let Some((name, f)) = fields.iter().find(|(_, f)| f.len() != n) {
        return Err(Error::Output(format!(
            "vti field {name} has {} values for {n} cells",
            f.len()
        )));
    }
    let extent = format!("0 {} 0 {} 0 {}", cells[0], cells[1], cells[2]);
    let mut xml = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <ImageData WholeExtent=\"{extent}\" Origin=\"{} {} {}\" Spacing=\"{} {} {}\">\n    <Piece Extent=\"{extent}\">\n      <CellData>\n",
        origin[0], origin[1], origin[2], spacing[0], spacing[1], spacing[2]
    );
    let mut offset = 0usize;
    for (name, _) in fields {
        xml.push_str(&format!(
            "        <DataArray type=\"Float64\" Name=\"{name}\" format=\"appended\" offset=\"{offset}\"/>\n"
        ));
        offset += 8 + 8 * n;
    }
    xml.push_str(
        "      </CellData>\n    </Piece>\n  </ImageData>\n  <AppendedData encoding=\"raw\">\n   _",
    );
    let io = |e| Error::io(path, e);
    let file = std::fs::File::create(path).map_err(io)?;
    let mut w = std::io::BufWriter::new(file);
    w.write_all(xml.as_bytes()).map_err(io)?;
    for (_, f) in fields {
        w.write_all(&((8 * n) as u64).to_le_bytes()).map_err(io)?;
        for v in f.iter() {
            w.write_all(&v.to_le_bytes()).map_err(io)?;
        }
    }
    w.write_all(b"\n  </AppendedData>\n</VTKFile>\n")
        .map_err(io)?;
    w.flush().map_err(io)
}
