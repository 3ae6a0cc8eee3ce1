//! Particle fields from the VTU files `isph` writes (`fields/t_<t>.vtu`): positions, velocity
//! and every scalar array, fluid particles only.

use crate::CompareError;
use std::collections::HashMap;
use std::path::Path;
use vtkio::model::{Attribute, DataSet, Piece};

/// The fluid particles of one VTU file.
#[derive(Debug, Clone, Default)]
pub struct ParticleFields {
    /// Positions [m].
    pub pos: Vec<(f64, f64)>,
    /// Velocities [m/s].
    pub vel: Vec<(f64, f64)>,
    /// Scalar arrays by name (pressure, viscosity_pa_s, turbulence_parameter, ...).
    pub scalars: HashMap<String, Vec<f64>>,
}

/// Reads the fluid particles (kind = 0) of an isph VTU file.
pub fn read_particles(path: &Path) -> Result<ParticleFields, CompareError> {
    let err = |message: String| CompareError::Read {
        path: path.display().to_string(),
        message,
    };
    let vtk = vtkio::Vtk::import(path).map_err(|e| err(format!("{e:?}")))?;
    let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        return Err(err("not an unstructured grid".into()));
    };
    let Some(Piece::Inline(piece)) = pieces.into_iter().next() else {
        return Err(err("no inline piece".into()));
    };
    let points: Vec<f64> = piece
        .points
        .cast_into()
        .ok_or_else(|| err("points are not numbers".into()))?;
    let mut arrays: HashMap<String, (usize, Vec<f64>)> = HashMap::new();
    for a in piece.data.point {
        if let Attribute::DataArray(d) = a {
            let comps = d.num_comp();
            if let Some(v) = d.data.cast_into::<f64>() {
                arrays.insert(d.name, (comps, v));
            }
        }
    }
    let n = points.len() / 3;
    for (name, (comps, v)) in &arrays {
        if v.len() != n * comps {
            return Err(err(format!(
                "array {name} has {} values for {n} points x {comps}",
                v.len()
            )));
        }
    }
    let kind = arrays.get("kind").map(|k| k.1.clone()).unwrap_or_else(|| vec![0.0; n]);
    let fluid: Vec<usize> = (0..n).filter(|&i| kind[i] == 0.0).collect();
    let mut out = ParticleFields {
        pos: fluid.iter().map(|&i| (points[3 * i], points[3 * i + 1])).collect(),
        ..Default::default()
    };
    if let Some((3, v)) = arrays.get("velocity") {
        out.vel = fluid.iter().map(|&i| (v[3 * i], v[3 * i + 1])).collect();
    }
    for (name, (comps, v)) in arrays {
        if comps == 1 && v.len() == n {
            out.scalars.insert(name, fluid.iter().map(|&i| v[i]).collect());
        }
    }
    Ok(out)
}
