//! The CI gate: the paper's mud scenes at a coarse spacing against their committed VOF
//! references, with every threshold in [`LIMITS`] and its justification beside it.
//!
//! Coarse means 1.5 times the scene's spacing (4.2 mm for the gates, 6.75 mm for the dam break),
//! so the gate costs about 20 s of CI. A run that fails (an instability the solver stops on) fails
//! the gate too.

use crate::gate::{difference, PROFILE_TIMES};
use crate::profile::{isoline_front, read_surface};
use crate::quantity::{self, FrontAt, FrontQuantity, PairQuantity};
use crate::CompareError;
use isph::run::run_with;
use isph::Scene;
use std::path::Path;

/// Spacing of the gate runs relative to the scene's.
pub const COARSE_DX_FACTOR: f64 = 1.5;

/// One threshold of the gate: a quantity of `crate::quantity` at given times, at most `limit`.
#[derive(Debug, Clone, Copy)]
pub struct Limit {
    pub scene: &'static str,
    pub quantity: Gated,
    /// The output times it is checked at [s].
    pub times: &'static [f64],
    pub limit: f64,
    pub why: &'static str,
}

/// The quantity a limit bounds, by what it is evaluated from.
#[derive(Debug, Clone, Copy)]
pub enum Gated {
    /// A surface pair quantity, from the ISPH and VOF surfaces at each time.
    Surface(PairQuantity),
    /// A front quantity of the tips of the 0.5 isolines (one definition for both solvers) at
    /// each time, the VOF tip at t = 0 the start.
    IsolineFront(FrontQuantity),
}

impl Gated {
    /// Name of the quantity, as in the result tables.
    pub fn name(&self) -> &'static str {
        match self {
            Gated::Surface(q) => q.name,
            Gated::IsolineFront(q) => q.name,
        }
    }
}

/// Every threshold of the CI gate. Measured at the coarse spacing on 2026-12-13 against the
/// committed 2.5 mm interFoam references; the faults that must trip them are in tests/ci_gate.rs.
pub const LIMITS: [Limit; 3] = [
    Limit {
        scene: "gate_submerged",
        quantity: Gated::Surface(quantity::SURFACE_RMS),
        times: &PROFILE_TIMES,
        limit: 0.0065,
        why: "measured 4.5 and 5.2 mm at 0.12 and 0.19 s; the VOF reference itself moves by up to \
              2.1 mm between 5 and 2.5 mm cells; 6.5 mm is a quarter above the worst measured \
              value, and the mud without its yield stress (6.2, 7.6 mm) fails it",
    },
    Limit {
        scene: "gate_regular",
        quantity: Gated::Surface(quantity::SURFACE_RMS),
        times: &PROFILE_TIMES,
        limit: 0.0045,
        why: "measured 3.0 and 3.0 mm; VOF 5 vs 2.5 mm moves by up to 2.3 mm; 4.5 mm is half as \
              much again, and the mud without its yield stress (5.8, 8.2 mm) fails it",
    },
    Limit {
        scene: "dambreak_mud",
        quantity: Gated::IsolineFront(quantity::ISOLINE_FRONT_ERROR_OF_TRAVEL),
        times: &[0.2, 0.4, 0.6],
        limit: 0.06,
        why: "measured 2.4, 1.5 and 1.4 % of the distance travelled at 0.2, 0.4 and 0.6 s (ISPH \
              ahead; 5.2, 5.2 and 2.0 % at the paper's spacing); 6 % fails a front that is off by \
              more than 4 cm at 0.6 s; the mud without its yield stress is 12-13 % off",
    },
];

/// One checked value.
#[derive(Debug, Clone)]
pub struct GateRow {
    pub scene: String,
    /// Name of the quantity (`crate::quantity`).
    pub quantity: &'static str,
    pub t_s: f64,
    pub value: f64,
    pub limit: f64,
    pub passed: bool,
}

/// The scene at the gate's coarse spacing.
pub fn coarse(scene: Scene) -> Result<Scene, CompareError> {
    let dx = scene.numerics.dx_m * COARSE_DX_FACTOR;
    Ok(isph::run::apply_overrides(
        scene,
        &isph::run::RunOptions {
            dx_m: Some(dx),
            t_end_s: None,
            quiet: true,
        },
    )?)
}

/// Runs `scene` as given (already coarse, possibly altered by a test) into `out` and checks it
/// against `data/reference/<name>/`. Err only for missing references; a failed run is a row
/// that did not pass.
pub fn check(scene: Scene, data: &Path, out: &Path) -> Result<Vec<GateRow>, CompareError> {
    let name = scene.name.clone();
    let limit = LIMITS
        .iter()
        .find(|l| l.scene == name)
        .ok_or_else(|| CompareError::Vof(format!("the CI gate has no limit for scene {name}")))?;
    let reference = data.join("reference").join(&name);
    let row = |t: f64, value: f64| GateRow {
        scene: name.clone(),
        quantity: limit.quantity.name(),
        t_s: t,
        value,
        limit: limit.limit,
        passed: value.is_finite() && value <= limit.limit,
    };
    let (x0, x1) = crate::gate::tank_x(&scene);
    let depth = crate::gate::initial_depth(&scene);
    if let Err(e) = run_with(scene, out, true) {
        eprintln!("CI gate: {name} failed to run: {e}");
        return Ok(vec![row(f64::NAN, f64::NAN)]);
    }
    let mut rows = Vec::new();
    match limit.quantity {
        Gated::Surface(q) => {
            for &t in limit.times {
                let (a, b) = (read_surface(out, t)?, read_surface(&reference, t)?);
                rows.push(row(t, (q.eval)(&difference(&name, t, &a, &b, (x0, x1), depth))));
            }
        }
        Gated::IsolineFront(q) => {
            let tip = |dir: &Path, t: f64| -> Result<f64, CompareError> {
                Ok(isoline_front(&read_surface(dir, t)?).unwrap_or(f64::NAN))
            };
            let start = tip(&reference, 0.0)?;
            for &t in limit.times {
                let front = FrontAt {
                    x_m: tip(out, t)?,
                    reference_m: tip(&reference, t)?,
                    reference_start_m: start,
                };
                rows.push(row(t, (q.eval)(&front)));
            }
        }
    }
    Ok(rows)
}
