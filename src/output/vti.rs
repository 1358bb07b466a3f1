//! VTK XML image data (`.vti`): cell fields of a uniform grid, raw binary appended data.

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};
use crate::gas::Solver;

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

/// Writes the gas fields (ρ, p, T, ε, u) of every interior cell as a `.vti` image.
pub fn write_gas<const D: usize>(path: &Path, solver: &Solver<D>) -> Result<()> {
    let grid = solver.grid();
    let w = solver.primitives();
    let gas = solver.gas();
    let cells: Vec<usize> = grid.interior_indices().collect();
    let take = |v: &[f64]| -> Vec<f64> { cells.iter().map(|&c| v[c]).collect() };
    let temperature: Vec<f64> = cells
        .iter()
        .map(|&c| gas.temperature(w.rho[c], w.p[c]))
        .collect();
    let mut fields = vec![
        ("rho".to_string(), take(&w.rho)),
        ("p".to_string(), take(&w.p)),
        ("T".to_string(), temperature),
        ("eps".to_string(), take(&solver.porosity().eps)),
    ];
    for (k, axis) in ["x", "y", "z"].iter().enumerate().take(D) {
        fields.push((format!("u_{axis}"), take(&w.u[k])));
    }
    let pad = |f: &dyn Fn(usize) -> f64, default: f64| -> [f64; 3] {
        std::array::from_fn(|k| if k < D { f(k) } else { default })
    };
    let named: Vec<(&str, &[f64])> = fields
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    write_image(
        path,
        std::array::from_fn(|k| if k < D { grid.cells[k] } else { 1 }),
        pad(&|k| grid.lower[k], 0.0),
        pad(&|k| grid.dx[k], grid.dx[0]),
        &named,
    )
}
