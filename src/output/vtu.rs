//! VTK XML unstructured grids of points (`.vtu`, one vertex cell per point): parcels for ParaView.

use std::path::Path;

use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, UnstructuredGridPiece,
    Version, VertexNumbers, Vtk,
};

use crate::error::{Error, Result};

/// Writes points with named scalar and 3-vector point fields (f64, binary XML).
pub fn write_points(
    path: &Path,
    points: &[[f64; 3]],
    scalars: &[(&str, &[f64])],
    vectors: &[(&str, &[[f64; 3]])],
) -> Result<()> {
    let n = points.len() as u64;
    let mut data = Attributes::new();
    for (name, values) in scalars {
        data.point.push(Attribute::DataArray(
            DataArray::scalars(*name, 1).with_data(values.to_vec()),
        ));
    }
    for (name, values) in vectors {
        let flat: Vec<f64> = values.iter().flatten().copied().collect();
        data.point.push(Attribute::DataArray(
            DataArray::vectors(*name).with_data(flat),
        ));
    }
    let piece = UnstructuredGridPiece {
        points: points
            .iter()
            .flatten()
            .copied()
            .collect::<Vec<f64>>()
            .into(),
        cells: Cells {
            cell_verts: VertexNumbers::XML {
                connectivity: (0..n).collect(),
                offsets: (1..=n).collect(),
            },
            types: vec![CellType::Vertex; points.len()],
        },
        data,
    };
    let vtk = Vtk {
        version: Version::new_xml(1, 0),
        title: String::new(),
        byte_order: ByteOrder::LittleEndian,
        data: DataSet::inline(piece),
        file_path: None,
    };
    vtk.export(path)
        .map_err(|e| Error::Output(format!("{}: {e}", path.display())))
}
