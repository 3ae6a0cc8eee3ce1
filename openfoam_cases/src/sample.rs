//! Samples a finished case the way `isph` samples its particles, into the same files:
//! `surface/t_<t>.csv` (the 0.5 isoline of the liquid fraction, marching squares on the cell
//! centres, the contour stopping half a cell short of walls as the ISPH one stops dx/2 short),
//! `front.csv` (where it crosses 0.5 along the bottom row of cells, interpolated between
//! centres), and for several liquids `phases.csv` (each phase's extent, [`Grid::extent`]).

use crate::layout::Layout;
use crate::CaseError;
use isph::geometry::Vec2;
use std::path::{Path, PathBuf};

/// Numeric time directories of a case that hold `field`, sorted: (time [s], path).
pub fn time_dirs(case: &Path, field: &str) -> Result<Vec<(f64, PathBuf)>, CaseError> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(case).map_err(|e| CaseError::io(case, e))? {
        let e = e.map_err(|e| CaseError::io(case, e))?;
        if let Some(t) = e.file_name().to_str().and_then(|n| n.parse::<f64>().ok()) {
            if e.path().join(field).is_file() {
                out.push((t, e.path()));
            }
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// The internal field of an ASCII volScalarField file, one value per cell.
pub fn read_scalar_field(path: &Path, n_cells: usize) -> Result<Vec<f64>, CaseError> {
    let text = std::fs::read_to_string(path).map_err(|e| CaseError::io(path, e))?;
    let bad = |why: &str| CaseError::Sample(format!("{}: {why}", path.display()));
    let start = text.find("internalField").ok_or_else(|| bad("no internalField"))?;
    let rest = &text[start + "internalField".len()..];
    let rest = rest.trim_start();
    if let Some(r) = rest.strip_prefix("uniform") {
        let v: f64 = r
            .split(';')
            .next()
            .and_then(|s| s.trim().parse().ok())
            .ok_or_else(|| bad("unreadable uniform value"))?;
        return Ok(vec![v; n_cells]);
    }
    let open = rest.find('(').ok_or_else(|| bad("no '(' after internalField"))?;
    let close = rest.find(')').ok_or_else(|| bad("no ')' after internalField"))?;
    let count: usize = rest[..open]
        .split_whitespace()
        .last()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| bad("no cell count before the list (binary format is not read)"))?;
    if count != n_cells {
        return Err(bad(&format!("{count} values, the mesh has {n_cells} cells")));
    }
    let values: Result<Vec<f64>, _> = rest[open + 1..close].split_whitespace().map(str::parse).collect();
    let values = values.map_err(|_| bad("a value is not a number"))?;
    if values.len() != n_cells {
        return Err(bad(&format!("{} values listed, {n_cells} expected", values.len())));
    }
    Ok(values)
}

/// The geometry the sampling needs, derived once per run from the layout: where each OpenFOAM
/// cell sits on the global (ix, iy) grid, and the cell centres.
pub struct Grid {
    order: Vec<(usize, usize)>,
    nx: usize,
    ny: usize,
    xc: Vec<f64>,
    yc: Vec<f64>,
    /// Height of each row and width of each column of cells [m].
    dy: Vec<f64>,
    dx: Vec<f64>,
    right: f64,
}

impl Grid {
    pub fn new(layout: &Layout) -> Self {
        let (xc, yc) = layout.centres();
        let dy = layout.y_edges().windows(2).map(|w| w[1] - w[0]).collect();
        let dx = layout.x_edges().windows(2).map(|w| w[1] - w[0]).collect();
        Grid {
            order: layout.cell_order(),
            nx: xc.len(),
            ny: yc.len(),
            xc,
            yc,
            dy,
            dx,
            right: *layout.x_breaks.last().expect("two breaks at least"),
        }
    }

    /// A cell field (OpenFOAM order) on the global grid, x fastest; NaN in plate and buried cells.
    pub fn field(&self, values: &[f64]) -> Vec<f64> {
        let mut g = vec![f64::NAN; self.nx * self.ny];
        for (&(ix, iy), &a) in self.order.iter().zip(values) {
            g[iy * self.nx + ix] = a;
        }
        g
    }

    /// The 0.5 isolines of a gridded alpha field [m].
    pub fn isolines(&self, g: &[f64]) -> Vec<Vec<Vec2>> {
        let masked: Vec<bool> = g.iter().map(|v| v.is_nan()).collect();
        let g: Vec<f64> = g.iter().map(|v| if v.is_nan() { 0.0 } else { *v }).collect();
        isph::surface::contour(&g, &masked, self.nx, self.ny, 0.5, |i, j| {
            Vec2::new(self.xc[i], self.yc[j])
        })
    }

    /// Volume of a gridded alpha field [m^2 per m of span]: sum of alpha times cell area.
    pub fn volume(&self, g: &[f64]) -> f64 {
        g.iter()
            .enumerate()
            .filter(|(_, a)| a.is_finite())
            .map(|(k, a)| a * self.dx[k % self.nx] * self.dy[k / self.nx])
            .sum()
    }

    /// The extent of one phase from its gridded alpha, as `isph` reports it in `phases.csv`:
    /// x range and top of its 0.5 isolines, and the largest vertical thickness of a column,
    /// sum(alpha dy). NaN where the phase has no isoline.
    pub fn extent(&self, g: &[f64]) -> isph::diagnostics::PhaseExtent {
        let mut e = isph::diagnostics::PhaseExtent {
            x_min_m: f64::INFINITY,
            x_max_m: f64::NEG_INFINITY,
            y_max_m: f64::NEG_INFINITY,
            thickness_m: 0.0,
        };
        for q in self.isolines(g).iter().flatten() {
            e.x_min_m = e.x_min_m.min(q.x);
            e.x_max_m = e.x_max_m.max(q.x);
            e.y_max_m = e.y_max_m.max(q.y);
        }
        if !e.x_min_m.is_finite() {
            (e.x_min_m, e.x_max_m, e.y_max_m) = (f64::NAN, f64::NAN, f64::NAN);
        }
        for i in 0..self.nx {
            let column: f64 = (0..self.ny)
                .map(|j| j * self.nx + i)
                .filter(|&k| g[k].is_finite())
                .map(|k| g[k] * self.dy[k / self.nx])
                .sum();
            e.thickness_m = e.thickness_m.max(column);
        }
        e
    }

    /// The front [m] of a gridded alpha field: the largest x at which alpha on the bottom row of
    /// cells falls through 0.5, interpolated linearly between cell centres; the right wall if
    /// the row is full to it.
    pub fn front(&self, g: &[f64]) -> f64 {
        let (row, xc) = (&g[..self.nx], &self.xc);
        let mut front = f64::NAN;
        for i in 0..self.nx {
            if row[i] >= 0.5 {
                front = match row.get(i + 1) {
                    Some(&b) if b < 0.5 => xc[i] + (row[i] - 0.5) / (row[i] - b) * (xc[i + 1] - xc[i]),
                    None => self.right,
                    _ => continue,
                };
            }
        }
        front
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout() -> Layout {
        Layout {
            x_breaks: vec![0.0, 1.0],
            y_breaks: vec![0.0, 0.5],
            nx: vec![10],
            ny: vec![5],
            solid: vec![false],
            dz: 0.1,
            bed_x: vec![0.0, 1.0],
            bed_y: vec![0.0, 0.0],
            buried: Vec::new(),
        }
    }

    #[test]
    fn front_interpolates_between_centres() {
        let l = layout();
        // a step: cells with centre x < 0.42 full, a cell at 0.45 a quarter full
        let alpha: Vec<f64> = l
            .cell_order()
            .iter()
            .map(|&(i, _)| {
                if i < 4 {
                    1.0
                } else if i == 4 {
                    0.25
                } else {
                    0.0
                }
            })
            .collect();
        // between centre 0.35 (1.0) and 0.45 (0.25): 0.5 at 0.35 + 0.5/0.75 * 0.1
        let grid = Grid::new(&l);
        assert!((grid.front(&grid.field(&alpha)) - (0.35 + 0.1 * 0.5 / 0.75)).abs() < 1e-12);
    }

    #[test]
    fn isoline_of_a_layer_is_flat_at_its_depth() {
        let l = layout();
        // a layer 0.2 m deep: rows with centres 0.05, 0.15 full, none above
        let alpha: Vec<f64> = l
            .cell_order()
            .iter()
            .map(|&(_, j)| if j < 2 { 1.0 } else { 0.0 })
            .collect();
        let grid = Grid::new(&l);
        let lines = grid.isolines(&grid.field(&alpha));
        assert_eq!(lines.len(), 1);
        // linear interpolation between centres 0.15 (1) and 0.25 (0) puts 0.5 at 0.2
        assert!(lines[0].iter().all(|q| (q.y - 0.2).abs() < 1e-12));
        assert!(lines[0].iter().any(|q| (q.x - 0.05).abs() < 1e-12));
    }

    #[test]
    fn reads_ascii_fields() {
        let dir = std::env::temp_dir().join(format!("ofc_field_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("alpha.mud");
        std::fs::write(
            &f,
            "FoamFile\n{\n}\ninternalField nonuniform List<scalar>\n3\n(\n0\n0.5\n1\n)\n;\nboundaryField\n{\n}\n",
        )
        .unwrap();
        assert_eq!(read_scalar_field(&f, 3).unwrap(), vec![0.0, 0.5, 1.0]);
        assert!(read_scalar_field(&f, 4).is_err());
        std::fs::write(&f, "internalField   uniform 0.25;\n").unwrap();
        assert_eq!(read_scalar_field(&f, 2).unwrap(), vec![0.25, 0.25]);
        std::fs::remove_dir_all(&dir).ok();
    }
}
