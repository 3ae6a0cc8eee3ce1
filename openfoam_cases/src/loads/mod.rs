//! Wall loads of a VOF case: the scene's pressure probes (`output.pressure_probes_m`) and wall
//! forces (`output.wall_forces`) as OpenFOAM function objects, written at every history time
//! (`output.history_interval_s`, default t_end / 200, as `isph` does), and read back into the
//! files `isph` writes ([`read`]).
//!
//! - Pressure is interFoam's `p` (p_rgh + rho g.x) less the pressure of the atmosphere,
//!   rho_air g.x at the open top, so that it is gauge: interFoam's hRef is 0, so its `p` at the
//!   atmosphere patch (where p_rgh's totalPressure p0 is 0) is rho_air g.x there (-5.9 Pa at
//!   y = 0.6 m), not 0. The case keeps hRef = 0 (the solve does not depend on the outputs asked
//!   for); the probes are shifted when read, the forces by the `pRef` of `forces`.
//! - Every probe is sampled by `probes` with `interpolationScheme cellPoint` (linear within the
//!   cell from the point values; on a wall those are the wall faces' values of p, which interFoam
//!   sets from the fixedFluxPressure condition: p extrapolated to the wall), at the mesh's mid z.
//!   A probe on a wall line (a sensor in the wall) is moved onto the nearest wall face and
//!   [`INSIDE`] = 1e-4 cells into the fluid, so that OpenFOAM finds its cell. Chosen by
//!   measurement on a tank at rest (1 cm cells, 0.2 m of water; p is linear in y there, so
//!   any error is the sampling's): cellPoint read the bed, a side-wall point and a point in the
//!   water within 0.01 Pa of rho g (h - y). `probes` without interpolation reads the cell
//!   centre's value, half a cell (49 Pa, 2.5 %) low on the bed, and so does a point moved half a
//!   cell into the fluid; `patchProbes` reads the value of the nearest wall face, exact at face
//!   centres but half a cell of head off (49 Pa) at a point between two faces, where three of the
//!   four Lobovsky sensors (15, 30, 80 mm on 5 mm cells) lie. A probe in air reads the air's
//!   gauge pressure as it is (a few Pa: rho_air g times its depth below the top), not 0.
//! - Forces: the wall patch is split into one patch per wall segment, `wall{k}_seg{s}` (wall k of
//!   the scene's `[[walls]]`, segment s of its polyline), in the patch group `walls` that the
//!   boundary-condition files name, by topoSet (face sets of boxes around the segment's faces)
//!   and createPatch. Each wall face goes to the nearest segment of its wall: a face next to a
//!   plate (a two-sided wall) to that plate's nearest segment (both faces and the ends), any
//!   other face to the nearest segment of the one-sided walls. One `forces` function object per
//!   patch, with the mixture density `rho` (interFoam is incompressible two-phase: its p is in
//!   Pa, and `forces` multiplies the kinematic deviatoric stress by rho) and CofR (0 0 0). The
//!   force is the one the fluid exerts on the wall, split into pressure and viscous parts,
//!   divided by the mesh's thickness in z for N per metre of span.

pub mod read;

use crate::layout::Layout;
use crate::CaseError;
use isph::scene::{Scene, SolidSide};
use std::fmt::Write as _;

/// A point within this distance of a wall line [m] lies on it (the layout's tolerance).
const ON_LINE_M: f64 = 1e-9;

/// Where a pressure probe is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProbeSite {
    /// On a wall line or the mesh's wall (a sensor in the wall).
    Wall,
    /// Inside the fluid domain.
    Cell,
}

/// A pressure probe of the scene and the point `probes` samples for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probe {
    /// The scene's point [x, y] [m].
    pub point: [f64; 2],
    pub site: ProbeSite,
    /// The point given to OpenFOAM [x, y] [m]: the scene's point inside the fluid; a wall
    /// sensor's point on the nearest wall face moved [`INSIDE`] cells into the fluid (and as far
    /// from the face's ends), so that OpenFOAM finds the cell, whose cellPoint interpolation
    /// there is the wall's value.
    pub sample: [f64; 2],
}

/// How far a wall sensor is moved into the fluid, in cells.
pub const INSIDE: f64 = 1e-4;

/// A boundary face of the mesh on a wall, as the line it covers in the x-y plane [m]: x = `at`
/// for y in [`from`, `to`] when `vertical`, else y = `at` for x in [`from`, `to`]; its cell lies
/// on the side `inward` (+1 or -1) of that line, along x when vertical, else along y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallFace {
    pub vertical: bool,
    pub at: f64,
    pub from: f64,
    pub to: f64,
    pub inward: f64,
}

impl WallFace {
    /// Its two ends [x, y] [m].
    fn ends(&self) -> [[f64; 2]; 2] {
        if self.vertical {
            [[self.at, self.from], [self.at, self.to]]
        } else {
            [[self.from, self.at], [self.to, self.at]]
        }
    }

    /// The point of the face nearest to `q`, kept `d` [m] from its ends, moved `d` into its
    /// cell.
    fn inside(&self, q: [f64; 2], d: f64) -> [f64; 2] {
        let along = if self.vertical { q[1] } else { q[0] };
        let along = along.clamp(self.from + d, self.to - d);
        let across = self.at + self.inward * d;
        if self.vertical {
            [across, along]
        } else {
            [along, across]
        }
    }

    fn centre(&self) -> [f64; 2] {
        let m = 0.5 * (self.from + self.to);
        if self.vertical {
            [self.at, m]
        } else {
            [m, self.at]
        }
    }
}

/// One segment of a scene wall and the mesh faces that make its patch.
#[derive(Debug, Clone)]
pub struct SegmentPatch {
    /// Index of the wall in the scene's `[[walls]]`.
    pub wall: usize,
    /// Index of the segment in the wall's polyline.
    pub segment: usize,
    /// Its wall faces, in the order found (empty when no cell touches it: a segment above the
    /// open top; its force is 0 and it has no patch).
    pub faces: Vec<WallFace>,
}

impl SegmentPatch {
    /// The patch name, `wall{k}_seg{s}`.
    pub fn name(&self) -> String {
        format!("wall{}_seg{}", self.wall, self.segment)
    }
}

/// What the case samples on the walls, and how.
#[derive(Debug, Clone)]
pub struct LoadPlan {
    /// The scene's probes, in its order.
    pub probes: Vec<Probe>,
    /// With `output.wall_forces`: every segment of every wall, in the order of the
    /// `wall_forces.csv` columns (wall by wall, segment by segment); else empty.
    pub segments: Vec<SegmentPatch>,
    /// Interval of the function objects [s]: the scene's history interval.
    pub interval_s: f64,
    /// interFoam's p of the atmosphere [Pa] (rho_air g.x at the middle of the open top), taken
    /// off every pressure.
    pub p_atmosphere_pa: f64,
    /// Thickness of the mesh in z [m]; the forces are divided by it.
    pub dz_m: f64,
    /// A quarter of the mesh's thickness [m]: the half-width of the boxes that select wall
    /// faces across the wall and in z.
    box_half_m: f64,
}

/// The probes' function object at the history times, its directory under `postProcessing/`.
pub const PROBES: &str = "pressureProbes";

/// The same probes at every time step.
pub const PROBES_STEPS: &str = "pressureProbesSteps";

/// The directory name of the `forces` function object of a segment patch, at the history times.
pub fn forces_name(patch: &str) -> String {
    format!("forces_{patch}")
}

/// The directory name of the `forces` function object of a segment patch at every time step.
pub fn forces_steps_name(patch: &str) -> String {
    format!("forces_{patch}_steps")
}

/// The controls of a function object: at the history interval `h` [s] (interFoam steps onto
/// those times), or at every time step (`h` None).
fn controls(h: Option<f64>, execute: bool) -> String {
    let (kind, every) = match h {
        Some(h) => ("adjustableRunTime", h.to_string()),
        None => ("timeStep", "1".to_string()),
    };
    let exec = if execute {
        format!("        executeControl {kind};\n        executeInterval {every};\n")
    } else {
        String::new()
    };
    format!("{exec}        writeControl {kind};\n        writeInterval {every};\n")
}

impl LoadPlan {
    /// The plan for `scene` on the mesh `layout`, or None when it asks for neither probes nor
    /// wall forces. Refuses a probe the mesh has no fluid at (outside it, inside a plate, under
    /// a staircase bed), naming `output.pressure_probes_m[k]`, and a history interval that would
    /// make more than 100,000 rows (each costs interFoam at least one time step).
    pub fn new(scene: &Scene, layout: &Layout, air_density: f64) -> Result<Option<Self>, CaseError> {
        let out = &scene.output;
        if out.pressure_probes_m.is_empty() && !out.wall_forces {
            return Ok(None);
        }
        let t_end = scene.numerics.t_end_s;
        let interval = out.history_interval_s.unwrap_or(t_end / 200.0);
        if t_end / interval > 100_000.0 {
            return Err(CaseError::Unsupported {
                field: "output.history_interval_s".into(),
                why: format!(
                    "{interval} s gives {:.0} rows of pressure probes or wall forces to t_end = {t_end} s; \
                     interFoam steps onto every one, so at most 100,000 are allowed",
                    t_end / interval
                ),
            });
        }
        let faces = wall_faces(layout);
        let probes = out
            .pressure_probes_m
            .iter()
            .enumerate()
            .map(|(k, &q)| {
                classify_probe(scene, layout, &faces, q).map_err(|why| CaseError::Unsupported {
                    field: format!("output.pressure_probes_m[{k}]"),
                    why: format!("[{}, {}]: {why}", q[0], q[1]),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let segments = if out.wall_forces {
            assign_faces(scene, &faces)
        } else {
            Vec::new()
        };
        let top = *layout.y_breaks.last().expect("two breaks at least");
        let x_mid = 0.5 * (layout.x_breaks[0] + layout.x_breaks[layout.x_breaks.len() - 1]);
        let g = scene.gravity_m_s2;
        Ok(Some(LoadPlan {
            probes,
            segments,
            interval_s: interval,
            p_atmosphere_pa: air_density * (g[0] * x_mid + g[1] * top),
            dz_m: layout.dz,
            box_half_m: 0.25 * layout.dz,
        }))
    }

    /// Whether the case splits its wall patch (it asks for wall forces).
    pub fn splits_walls(&self) -> bool {
        !self.segments.is_empty()
    }

    /// The segments that have faces, hence a patch and a `forces` function object.
    pub fn patches(&self) -> impl Iterator<Item = &SegmentPatch> {
        self.segments.iter().filter(|s| !s.faces.is_empty())
    }

    /// The `functions` dictionary of controlDict.
    pub fn function_objects(&self) -> String {
        let h = self.interval_s;
        let z = 0.5 * self.dz_m;
        let mut s = String::from(
            "\n// the scene's pressure probes and wall forces at its history interval (openfoam_cases/src/loads)\n\
             functions\n{\n",
        );
        // each load twice: at the history times, where interFoam lands its steps, and at every
        // step, for the two-step mean the rows hold (read.rs)
        if !self.probes.is_empty() {
            for (name, h) in [(PROBES, Some(h)), (PROBES_STEPS, None)] {
                // cellPoint: linear within the cell from the point values, which on a wall are
                // the wall faces' values (the module doc)
                let _ = write!(
                    s,
                    "    {name}\n    {{\n        type probes;\n        libs (\"libsampling.so\");\n{}        \
                     interpolationScheme cellPoint;\n        fields (p);\n        probeLocations\n        (\n",
                    controls(h, false)
                );
                for p in &self.probes {
                    let _ = writeln!(s, "            ({:.9} {:.9} {z:.9})", p.sample[0], p.sample[1]);
                }
                s.push_str("        );\n    }\n");
            }
        }
        for p in self.patches() {
            // forces writes its file when it executes: both controls alike
            for (name, h) in [(forces_name(&p.name()), Some(h)), (forces_steps_name(&p.name()), None)] {
                let _ = write!(
                    s,
                    "    {name}\n    {{\n        type forces;\n        libs (\"libforces.so\");\n{}        \
                     patches ({});\n        p p;\n        U U;\n        rho rho;\n        pRef {:e};\n        \
                     CofR (0 0 0);\n    }}\n",
                    controls(h, true),
                    p.name(),
                    self.p_atmosphere_pa
                );
            }
        }
        s.push_str("}\n");
        s
    }

    /// The actions of `system/topoSetDict.walls` (without the FoamFile header): for each patch a
    /// face set of the wall faces, subset to boxes around its runs of faces.
    pub fn topo_set_actions(&self) -> String {
        let (t, z0, z1) = (1e-3 * self.box_half_m, self.box_half_m, 3.0 * self.box_half_m);
        let mut s = String::from("actions\n(\n");
        for p in self.patches() {
            let name = p.name();
            let _ = write!(
                s,
                "    {{\n        name {name};\n        type faceSet;\n        action new;\n        \
                 source patchToFace;\n        patch walls;\n    }}\n    {{\n        name {name};\n        \
                 type faceSet;\n        action subset;\n        source boxToFace;\n        boxes\n        (\n"
            );
            for f in runs(&p.faces) {
                let (lo, hi) = if f.vertical {
                    ([f.at - t, f.from], [f.at + t, f.to])
                } else {
                    ([f.from, f.at - t], [f.to, f.at + t])
                };
                let _ = writeln!(
                    s,
                    "            ({:.9} {:.9} {z0:.9}) ({:.9} {:.9} {z1:.9})",
                    lo[0], lo[1], hi[0], hi[1]
                );
            }
            s.push_str("        );\n    }\n");
        }
        s.push_str(");\n");
        s
    }

    /// `system/createPatchDict` (without the header): a wall patch in the group `walls` from
    /// each face set; `walls` is left empty and createPatch removes it.
    pub fn create_patch_entries(&self) -> String {
        let mut s = String::from("pointSync false;\n\npatches\n(\n");
        for p in self.patches() {
            let _ = writeln!(
                s,
                "    {{\n        name {0};\n        patchInfo\n        {{\n            type wall;\n            \
                 inGroups (walls);\n        }}\n        constructFrom set;\n        set {0};\n    }}",
                p.name()
            );
        }
        s.push_str(");\n");
        s
    }
}

/// The probe at `q` [m] on the mesh `layout` with wall faces `faces`, or why the mesh has no
/// fluid there.
fn classify_probe(scene: &Scene, layout: &Layout, faces: &[(WallFace, bool)], q: [f64; 2]) -> Result<Probe, String> {
    let (xe, ye) = (layout.x_edges(), layout.y_edges());
    let top = ye[ye.len() - 1];
    let mut on_wall = false;
    for (k, w) in scene.walls.iter().enumerate() {
        for seg in w.points_m.windows(2) {
            if distance_to_segment(q, seg[0], seg[1]) > ON_LINE_M {
                continue;
            }
            if w.solid_side == SolidSide::Both {
                return Err(format!(
                    "lies on the line of walls[{k}], a two-sided plate; in the VOF case that line is \
                     inside the plate: put the probe on one of its faces ({} m either side)",
                    0.5 * w.thickness_m.unwrap_or(0.0)
                ));
            }
            // a wall sensor, below the open top
            on_wall |= q[1] <= top + ON_LINE_M;
        }
    }
    // the nearest wall face: on it, the point is on the mesh's wall too (a plate's face, a step)
    let (face, d) = faces
        .iter()
        .map(|(f, _)| (*f, distance_to_segment(q, f.ends()[0], f.ends()[1])))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or("the mesh has no wall")?;
    if on_wall || d <= ON_LINE_M {
        return Ok(Probe {
            point: q,
            site: ProbeSite::Wall,
            sample: face.inside(q, INSIDE * layout.dz),
        });
    }
    let find = |e: &[f64], v: f64| {
        (v >= e[0] && v <= e[e.len() - 1]).then(|| e.partition_point(|&b| b <= v).clamp(1, e.len() - 1) - 1)
    };
    let (Some(ix), Some(iy)) = (find(&xe, q[0]), find(&ye, q[1])) else {
        return Err(format!(
            "outside the VOF mesh, x in [{}, {}] m and y in [{}, {top}] m (the open top is vof.top_m \
             or the walls' top)",
            xe[0],
            xe[xe.len() - 1],
            ye[0],
        ));
    };
    if layout.cell_order().contains(&(ix, iy)) {
        Ok(Probe {
            point: q,
            site: ProbeSite::Cell,
            sample: q,
        })
    } else if layout.buried.get(iy * (xe.len() - 1) + ix).copied().unwrap_or(false) {
        Err("lies below the bed (in a cell of the staircase the VOF mesh leaves out)".into())
    } else {
        Err("lies inside a plate (a two-sided wall), where the VOF mesh has no cells".into())
    }
}

/// Distance from `p` to the segment [`a`, `b`] [m] (to `a` if the segment has no length).
fn distance_to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (abx, aby) = (b[0] - a[0], b[1] - a[1]);
    let len2 = abx * abx + aby * aby;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * abx + (p[1] - a[1]) * aby) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p[0] - a[0] - t * abx).powi(2) + (p[1] - a[1] - t * aby).powi(2)).sqrt()
}

/// Every wall face of the mesh with whether it borders a plate: the sides of each kept cell
/// that face no kept cell, except the tops of the top row (the atmosphere).
pub fn wall_faces(layout: &Layout) -> Vec<(WallFace, bool)> {
    let (xe, ye) = (layout.x_edges(), layout.y_edges());
    let (nx, ny) = (xe.len() - 1, ye.len() - 1);
    let mut kept = vec![false; nx * ny];
    for (ix, iy) in layout.cell_order() {
        kept[iy * nx + ix] = true;
    }
    // a neighbour (i, j) that is not kept: (whether it is a wall, whether it is a plate)
    let side = |i: Option<usize>, j: Option<usize>| -> (bool, bool) {
        match (i, j) {
            (Some(i), Some(j)) if i < nx && j < ny => {
                let k = j * nx + i;
                (!kept[k], !kept[k] && !layout.buried.get(k).copied().unwrap_or(false))
            }
            _ => (true, false),
        }
    };
    let mut faces = Vec::new();
    for (ix, iy) in layout.cell_order() {
        let v = |at: f64, inward: f64| WallFace {
            vertical: true,
            at,
            from: ye[iy],
            to: ye[iy + 1],
            inward,
        };
        let h = |at: f64, inward: f64| WallFace {
            vertical: false,
            at,
            from: xe[ix],
            to: xe[ix + 1],
            inward,
        };
        for (face, (wall, plate)) in [
            (v(xe[ix], 1.0), side(ix.checked_sub(1), Some(iy))),
            (v(xe[ix + 1], -1.0), side(Some(ix + 1), Some(iy))),
            (h(ye[iy], 1.0), side(Some(ix), iy.checked_sub(1))),
        ] {
            if wall {
                faces.push((face, plate));
            }
        }
        // the top row's tops are the atmosphere; any other top facing no cell is a plate's end
        if iy + 1 < ny {
            if let (true, plate) = side(Some(ix), Some(iy + 1)) {
                faces.push((h(ye[iy + 1], -1.0), plate));
            }
        }
    }
    faces
}

/// Every segment of every wall of `scene` with the wall faces nearest to it: a face by a plate
/// among the two-sided walls' segments, any other among the one-sided walls' (the first of
/// equally near segments).
fn assign_faces(scene: &Scene, faces: &[(WallFace, bool)]) -> Vec<SegmentPatch> {
    let mut segments: Vec<SegmentPatch> = Vec::new();
    for (k, w) in scene.walls.iter().enumerate() {
        for s in 0..w.points_m.len().saturating_sub(1) {
            segments.push(SegmentPatch {
                wall: k,
                segment: s,
                faces: Vec::new(),
            });
        }
    }
    for &(face, plate) in faces {
        let c = face.centre();
        let mut best: Option<(f64, usize)> = None;
        for (i, seg) in segments.iter().enumerate() {
            let w = &scene.walls[seg.wall];
            if (w.solid_side == SolidSide::Both) != plate {
                continue;
            }
            let d = distance_to_segment(c, w.points_m[seg.segment], w.points_m[seg.segment + 1]);
            if best.is_none_or(|(b, _)| d < b) {
                best = Some((d, i));
            }
        }
        if let Some((_, i)) = best {
            segments[i].faces.push(face);
        }
    }
    segments
}

/// The faces merged into runs: faces on one line that touch end to end become one.
fn runs(faces: &[WallFace]) -> Vec<WallFace> {
    let mut sorted = faces.to_vec();
    sorted.sort_by(|a, b| {
        (a.vertical, a.at, a.from)
            .partial_cmp(&(b.vertical, b.at, b.from))
            .expect("finite coordinates")
    });
    let mut out: Vec<WallFace> = Vec::new();
    for f in sorted {
        match out.last_mut() {
            Some(r)
                if r.vertical == f.vertical && (r.at - f.at).abs() < ON_LINE_M && (r.to - f.from).abs() < ON_LINE_M =>
            {
                r.to = f.to;
            }
            _ => out.push(f),
        }
    }
    out
}

/// The patch names and face counts a split mesh must have, from its `constant/polyMesh/boundary`
/// text: Err naming the first patch whose count differs, or a `walls` patch left with faces.
pub fn check_boundary(plan: &LoadPlan, boundary: &str) -> Result<(), String> {
    let count = |name: &str| -> Option<usize> {
        let at = boundary.find(&format!("\n    {name}\n"))?;
        let rest = &boundary[at..];
        let n = rest.find("nFaces")?;
        rest[n + "nFaces".len()..]
            .split(';')
            .next()
            .and_then(|v| v.trim().parse().ok())
    };
    if let Some(n) = count("walls").filter(|&n| n > 0) {
        return Err(format!("{n} wall faces were left in no segment's patch"));
    }
    for p in plan.patches() {
        match count(&p.name()) {
            Some(n) if n == p.faces.len() => {}
            found => {
                return Err(format!(
                    "patch {} has {} faces, the layout gives it {}",
                    p.name(),
                    found.map_or("no".to_string(), |n| n.to_string()),
                    p.faces.len()
                ))
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
