//! The CI gate's limits file (`data/gate_limits.toml`, or a user's own): one `[[limit]]` per
//! threshold, naming its scene, a quantity of `crate::quantity`, the times it is checked at,
//! the bound with its unit and why it sits there. Read strictly: an unknown key, an unknown
//! quantity, a unit that is not the quantity's, a limit that is not a finite number >= 0 or an
//! empty `why` is an error naming the entry and the field.
//!
//! The same form and reader serve `compare reproduce`'s stated bounds
//! (`data/benchmark_bounds.toml`, `reproduce::bounds`): what a file's quantity names may be is
//! the [`LimitQuantity`] the caller reads them as, [`Gated`] for the gate.

use crate::quantity::{self, FrontQuantity, PairQuantity, RunQuantity};
use crate::CompareError;
use serde::Deserialize;
use std::path::Path;

/// The quantity a limit bounds, by what it is evaluated from.
#[derive(Debug, Clone, Copy)]
pub enum Gated {
    /// A surface pair quantity, from the ISPH and reference surfaces at each time.
    Surface(PairQuantity),
    /// A front quantity of the tips of the 0.5 isolines (one definition for both solvers) at
    /// each time, the reference's tip at t = 0 the start.
    IsolineFront(FrontQuantity),
    /// A quantity of the whole run, from its `summary.json` (no times).
    Run(RunQuantity),
}

impl Gated {
    /// Name of the quantity, as in the result tables.
    pub fn name(&self) -> &'static str {
        match self {
            Gated::Surface(q) => q.name,
            Gated::IsolineFront(q) => q.name,
            Gated::Run(q) => q.name,
        }
    }

    /// Unit of the quantity: "m", or "1" for a ratio or a count.
    pub fn unit(&self) -> &'static str {
        match self {
            Gated::Surface(q) => q.unit,
            Gated::IsolineFront(q) => q.unit,
            Gated::Run(q) => q.unit,
        }
    }
}

/// What the quantity names of a limits file are read as: the quantities its consumer can
/// evaluate.
pub trait LimitQuantity: Sized {
    /// The quantity named `name`, or None when the consumer has no such quantity.
    fn resolve(name: &str) -> Option<Self>;
    /// The names `resolve` accepts, for the error of one it does not.
    fn allowed() -> String;
    /// Name, as in the result tables.
    fn name(&self) -> &str;
    /// Unit: "m", or "1" for a ratio or a count.
    fn unit(&self) -> &'static str;
    /// Whether it is a quantity of the whole run (checked without times).
    fn whole_run(&self) -> bool;
    /// Whether the consumer's rows name several references per scene and time, so that a limit
    /// may pick some by `reference` (the stated bounds; the gate has one reference a scene).
    fn rows_have_references() -> bool {
        false
    }
}

impl LimitQuantity for Gated {
    fn resolve(name: &str) -> Option<Gated> {
        GATEABLE.iter().find(|q| q.name() == name).copied()
    }

    fn allowed() -> String {
        GATEABLE.iter().map(|q| q.name()).collect::<Vec<_>>().join(", ")
    }

    fn name(&self) -> &str {
        Gated::name(self)
    }

    fn unit(&self) -> &'static str {
        Gated::unit(self)
    }

    fn whole_run(&self) -> bool {
        matches!(self, Gated::Run(_))
    }
}

/// Every quantity a limit can name.
pub const GATEABLE: [Gated; 11] = [
    Gated::Surface(quantity::SURFACE_RMS),
    Gated::Surface(quantity::SURFACE_MAX),
    Gated::Surface(quantity::SURFACE_RMS_RELATIVE_TO_DEPTH),
    Gated::Surface(quantity::SURFACE_MAX_RELATIVE_TO_DEPTH),
    Gated::Surface(quantity::ISOLINE_MEAN_DISTANCE),
    Gated::Surface(quantity::ISOLINE_HAUSDORFF),
    Gated::Surface(quantity::SURFACE_OVERLAP),
    Gated::IsolineFront(quantity::ISOLINE_FRONT_ERROR_OF_TRAVEL),
    Gated::Run(quantity::RUN_STOPPED),
    Gated::Run(quantity::POISSON_NOT_CONVERGED),
    Gated::Run(quantity::VISCOUS_NOT_CONVERGED),
];

/// Which side of the limit passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Bound {
    /// value <= limit passes.
    AtMost,
    /// value >= limit passes.
    AtLeast,
}

impl Bound {
    /// Whether `value` passes (never a NaN).
    pub fn passes(self, value: f64, limit: f64) -> bool {
        match self {
            Bound::AtMost => value <= limit,
            Bound::AtLeast => value >= limit,
        }
    }

    /// "<=" or ">=".
    pub fn symbol(self) -> &'static str {
        match self {
            Bound::AtMost => "<=",
            Bound::AtLeast => ">=",
        }
    }
}

/// One threshold of the gate (or, read as another [`LimitQuantity`], of another consumer).
#[derive(Debug, Clone)]
pub struct Limit<Q = Gated> {
    /// The scene's `name`.
    pub scene: String,
    pub quantity: Q,
    /// The output times it is checked at [s]; empty for a whole-run quantity.
    pub times_s: Vec<f64>,
    pub bound: Bound,
    /// In the quantity's unit.
    pub limit: f64,
    /// Why the limit sits where it does: the measurement it comes from.
    pub why: String,
    /// Only the rows whose reference contains this text (e.g. one sensor of an experiment);
    /// every row of the scene, quantity and time when None.
    pub reference: Option<String>,
}

/// A `[[limit]]` entry as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    scene: String,
    quantity: String,
    #[serde(default)]
    times_s: Option<Vec<f64>>,
    bound: Bound,
    limit: f64,
    unit: String,
    why: String,
    #[serde(default)]
    reference: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    limit: Vec<Entry>,
}

/// The limits of the file at `path`.
pub fn read<Q: LimitQuantity>(path: &Path) -> Result<Vec<Limit<Q>>, CompareError> {
    let text = std::fs::read_to_string(path).map_err(|e| CompareError::Read {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse(&text).map_err(|message| CompareError::Limits {
        path: path.display().to_string(),
        message,
    })
}

/// The limits of a limits file's text; Err names the entry and field.
pub fn parse<Q: LimitQuantity>(text: &str) -> Result<Vec<Limit<Q>>, String> {
    let file: File = toml::from_str(text).map_err(|e| e.to_string())?;
    if file.limit.is_empty() {
        return Err("no [[limit]] entry".into());
    }
    file.limit.into_iter().enumerate().map(|(i, e)| entry(i, e)).collect()
}

/// Checks and converts entry `i` (0-based; named `limit[i]` in errors).
fn entry<Q: LimitQuantity>(i: usize, e: Entry) -> Result<Limit<Q>, String> {
    let at = format!("limit[{i}] (scene {:?}, quantity {:?})", e.scene, e.quantity);
    let bad = |field: &str, value: &dyn std::fmt::Display, allowed: &str| {
        format!("{at}.{field}: {value} is not allowed; expected {allowed}")
    };
    if e.scene.trim().is_empty() {
        return Err(bad("scene", &"\"\"", "a scene name"));
    }
    let q = Q::resolve(&e.quantity).ok_or_else(|| bad("quantity", &format!("{:?}", e.quantity), &Q::allowed()))?;
    if e.unit != q.unit() {
        return Err(bad(
            "unit",
            &format!("{:?}", e.unit),
            &format!("{:?}, the unit of {}", q.unit(), q.name()),
        ));
    }
    if !(e.limit.is_finite() && e.limit >= 0.0) {
        return Err(bad("limit", &e.limit, "a finite number >= 0"));
    }
    if e.why.trim().is_empty() {
        return Err(bad("why", &"\"\"", "the measurement that justifies the limit"));
    }
    match &e.reference {
        Some(_) if !Q::rows_have_references() => {
            return Err(bad(
                "reference",
                &"given",
                "none: these rows have one reference a scene",
            ));
        }
        Some(r) if r.trim().is_empty() => {
            return Err(bad("reference", &"\"\"", "text that the rows' reference contains"));
        }
        _ => {}
    }
    let times_s = match (q.whole_run(), e.times_s) {
        (true, None) => Vec::new(),
        (true, Some(_)) => {
            return Err(bad("times_s", &"given", "no times: a whole-run quantity"));
        }
        (_, None) => return Err(bad("times_s", &"missing", "output times [s]")),
        (_, Some(t)) => {
            if t.is_empty() {
                return Err(bad("times_s", &"[]", "at least one output time [s]"));
            }
            if let Some(v) = t.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err(bad("times_s", v, "output times >= 0 [s]"));
            }
            t
        }
    };
    Ok(Limit {
        scene: e.scene,
        quantity: q,
        times_s,
        bound: e.bound,
        limit: e.limit,
        why: e.why.trim().to_string(),
        reference: e.reference,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[[limit]]
scene = "gate_regular"
quantity = "surface_rms"
times_s = [0.12, 0.19]
bound = "at_most"
limit = 0.0045
unit = "m"
why = "measured 3.0 mm"

[[limit]]
scene = "gate_regular"
quantity = "poisson_not_converged"
bound = "at_most"
limit = 0
unit = "1"
why = "every solve converges"
"#;

    fn error_of(from: &str, to: &str) -> String {
        parse::<Gated>(&GOOD.replacen(from, to, 1)).unwrap_err()
    }

    #[test]
    fn the_shipped_file_is_valid() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/gate_limits.toml");
        let limits = read::<Gated>(&p).unwrap();
        assert!(limits.len() >= 3);
        assert!(limits.iter().all(|l| !l.why.is_empty()));
    }

    #[test]
    fn a_valid_file_reads() {
        let l = parse::<Gated>(GOOD).unwrap();
        assert_eq!(l.len(), 2);
        assert_eq!(l[0].quantity.name(), "surface_rms");
        assert_eq!(l[0].times_s, vec![0.12, 0.19]);
        assert_eq!(l[1].limit, 0.0);
        assert!(l[1].times_s.is_empty());
        assert!(Bound::AtMost.passes(0.0045, 0.0045) && !Bound::AtMost.passes(f64::NAN, 1.0));
        assert!(Bound::AtLeast.passes(0.95, 0.9) && !Bound::AtLeast.passes(f64::NAN, 0.9));
    }

    #[test]
    fn bad_entries_are_named() {
        let e = error_of("limit = 0.0045", "limit = -0.0045");
        assert!(e.contains("limit[0]") && e.contains(".limit: -0.0045"), "{e}");
        let e = error_of("limit = 0.0045", "limit = nan");
        assert!(e.contains("limit[0]") && e.contains(".limit: NaN"), "{e}");
        let e = error_of("limit = 0\n", "limit = inf\n");
        assert!(e.contains("limit[1]") && e.contains(".limit: inf"), "{e}");
        let e = error_of("\"surface_rms\"", "\"surface_rmss\"");
        assert!(
            e.contains("limit[0]") && e.contains(".quantity: \"surface_rmss\""),
            "{e}"
        );
        assert!(e.contains("surface_overlap"), "the allowed names are listed: {e}");
        let e = error_of("why = \"every solve converges\"", "why = \" \"");
        assert!(e.contains("limit[1]") && e.contains(".why"), "{e}");
        let e = error_of("unit = \"m\"", "unit = \"mm\"");
        assert!(e.contains("limit[0]") && e.contains(".unit: \"mm\""), "{e}");
        let e = error_of("times_s = [0.12, 0.19]\n", "");
        assert!(e.contains("limit[0]") && e.contains(".times_s: missing"), "{e}");
        let e = error_of(
            "bound = \"at_most\"\nlimit = 0\n",
            "bound = \"at_most\"\nlimit = 0\ntimes_s = [0.1]\n",
        );
        assert!(e.contains("limit[1]") && e.contains(".times_s"), "{e}");
        let e = error_of("why = \"measured 3.0 mm\"", "why = \"measured\"\nwhy_not = 1");
        assert!(e.contains("why_not"), "an unknown key is refused: {e}");
        let e = error_of("bound = \"at_most\"", "bound = \"below\"");
        assert!(e.contains("below"), "{e}");
        assert!(parse::<Gated>("").is_err(), "an empty file has no limit");
    }
}
