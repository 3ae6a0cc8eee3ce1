//! `--vary <field path>=<factor>,<factor>`: which scene field to scale and by what, and the
//! scaled scene, made by editing the scene as TOML at that path and reading it back through
//! `isph::Scene::from_toml_str`, so that every rule of the scene file applies to the scaled
//! value (a yield-stress law's index in [0.05, 2], a density > 0, ...).
//!
//! The path is the field's path in the scene file, tables separated by dots, an array element
//! by its index in brackets: `fluid.rheology.yield_stress_pa`, `fluid.density_kg_m3`,
//! `gravity_m_s2[1]`, `fluid.regions[0].x_max_m`. The scene is edited as the solver reads it,
//! defaults included, so a field the file leaves at its default (such as
//! `numerics.h_over_dx`) can be varied too.

use crate::CompareError;
use isph::Scene;

/// One `--vary`: a field path and the factors its value is multiplied by (never 1: the base
/// run, which every study has).
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    pub path: String,
    /// Ascending.
    pub factors: Vec<f64>,
}

fn bad(msg: String) -> CompareError {
    CompareError::BadInput(msg)
}

/// Parses `path=f1,f2,...`: every factor a finite number > 0 and not 1, none twice.
pub fn parse(spec: &str) -> Result<Vary, CompareError> {
    let example = "e.g. --vary fluid.rheology.yield_stress_pa=0.8,1.25";
    let (path, list) = spec.split_once('=').ok_or_else(|| {
        bad(format!(
            "--vary `{spec}`: expected <field path>=<factor>,<factor>, {example}"
        ))
    })?;
    let path = path.trim();
    if path.is_empty() {
        return Err(bad(format!("--vary `{spec}`: no field path before `=`, {example}")));
    }
    let mut factors = Vec::new();
    for item in list.split(',') {
        let item = item.trim();
        let f: f64 = item.parse().map_err(|_| {
            bad(format!(
                "--vary {path}: factor `{item}` is not a number; allowed: finite numbers > 0 other than 1"
            ))
        })?;
        if !(f.is_finite() && f > 0.0) {
            return Err(bad(format!(
                "--vary {path}={f}: a factor must be a finite number > 0 (the field's value is multiplied by it)"
            )));
        }
        if f == 1.0 {
            return Err(bad(format!(
                "--vary {path}=1: factor 1 is the base run, which every study includes; give the other factors"
            )));
        }
        if factors.contains(&f) {
            return Err(bad(format!("--vary {path}: factor {f} is given twice")));
        }
        factors.push(f);
    }
    factors.sort_by(f64::total_cmp);
    Ok(Vary {
        path: path.to_string(),
        factors,
    })
}

/// A path segment: a table key, then any array indices (`regions[0]`).
fn segments(path: &str, flag: &str) -> Result<Vec<(String, Vec<usize>)>, CompareError> {
    path.split('.')
        .map(|seg| {
            let (key, rest) = seg.split_at(seg.find('[').unwrap_or(seg.len()));
            let mut idx = Vec::new();
            let mut rest = rest;
            while let Some(r) = rest.strip_prefix('[') {
                let (n, tail) = r
                    .split_once(']')
                    .ok_or_else(|| bad(format!("{flag} {path}: `[` without `]` in `{seg}`")))?;
                idx.push(
                    n.trim()
                        .parse()
                        .map_err(|_| bad(format!("{flag} {path}: `[{n}]` is not an array index (0, 1, ...)")))?,
                );
                rest = tail;
            }
            if key.is_empty() || !rest.is_empty() {
                return Err(bad(format!("{flag} {path}: `{seg}` is not a field name")));
            }
            Ok((key.to_string(), idx))
        })
        .collect()
}

/// What a TOML value is, for an error.
fn kind(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("a string (\"{s}\")"),
        toml::Value::Integer(i) => format!("an integer ({i}, a count, not a quantity to scale)"),
        toml::Value::Float(x) => format!("a number ({x})"),
        toml::Value::Boolean(b) => format!("a boolean ({b})"),
        toml::Value::Datetime(d) => format!("a date ({d})"),
        toml::Value::Array(a) => format!("an array of {} values (give one by its index, e.g. `[0]`)", a.len()),
        toml::Value::Table(t) => format!(
            "a table (fields: {})",
            t.keys().map(String::as_str).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// The value at `path` in `root`, mutable.
fn at<'a>(root: &'a mut toml::Value, path: &str) -> Result<&'a mut toml::Value, CompareError> {
    at_for(root, path, "--vary")
}

/// The value at `path` in `root`, mutable; errors name the option `flag` that gave the path.
pub fn at_for<'a>(root: &'a mut toml::Value, path: &str, flag: &str) -> Result<&'a mut toml::Value, CompareError> {
    let mut here = root;
    let mut walked = String::new();
    for (key, idx) in segments(path, flag)? {
        let table = match here {
            toml::Value::Table(t) => t,
            other => {
                return Err(bad(format!(
                    "{flag} {path}: unknown field path: `{walked}` is {}, it has no field `{key}`",
                    kind(other)
                )))
            }
        };
        let fields = table.keys().map(String::as_str).collect::<Vec<_>>().join(", ");
        let name = if walked.is_empty() {
            "the scene"
        } else {
            walked.as_str()
        };
        let msg = format!("{flag} {path}: unknown field path: {name} has no field `{key}` (it has: {fields})");
        here = table.get_mut(&key).ok_or_else(|| bad(msg))?;
        walked = if walked.is_empty() {
            key.clone()
        } else {
            format!("{walked}.{key}")
        };
        for k in idx {
            here = match here {
                toml::Value::Array(a) => {
                    let n = a.len();
                    a.get_mut(k).ok_or_else(|| {
                        bad(format!(
                            "{flag} {path}: unknown field path: `{walked}` has {n} elements, no [{k}]"
                        ))
                    })?
                }
                other => {
                    return Err(bad(format!(
                        "{flag} {path}: `{walked}` is {}, not an array",
                        kind(other)
                    )))
                }
            };
            walked = format!("{walked}[{k}]");
        }
    }
    Ok(here)
}

/// The scene as the solver reads it (defaults included), as a TOML value.
pub fn scene_value(scene: &Scene) -> Result<toml::Value, CompareError> {
    toml::Value::try_from(scene).map_err(|e| CompareError::Read {
        path: scene.name.clone(),
        message: format!("cannot write the scene as TOML: {e}"),
    })
}

/// The number at `path` in the scene, or why there is none.
pub fn value_at(scene: &toml::Value, path: &str) -> Result<f64, CompareError> {
    let mut copy = scene.clone();
    match at(&mut copy, path)? {
        toml::Value::Float(x) => Ok(*x),
        other => Err(bad(format!(
            "--vary {path}: the field is {}, not a number; only numeric fields can be scaled",
            kind(other)
        ))),
    }
}

/// The scene with the number at `path` multiplied by `factor`, read and validated as a scene
/// file is, with the scaled value: an error names the path, the value and what is allowed.
pub fn scaled(scene: &toml::Value, path: &str, factor: f64) -> Result<(Scene, f64), CompareError> {
    let base = value_at(scene, path)?;
    let value = base * factor;
    let mut edited = scene.clone();
    *at(&mut edited, path)? = toml::Value::Float(value);
    let text = toml::to_string(&edited).map_err(|e| bad(format!("--vary {path}={factor}: {e}")))?;
    let s = Scene::from_toml_str(&text).map_err(|e| {
        bad(format!(
            "--vary {path}={factor}: {base} x {factor} = {value} makes the scene invalid: {e}"
        ))
    })?;
    Ok((s, value))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mud() -> toml::Value {
        scene_value(&crate::testdata::scene("dambreak_mud")).unwrap()
    }

    fn message(r: Result<impl std::fmt::Debug, CompareError>) -> String {
        r.unwrap_err().to_string()
    }

    #[test]
    fn specs_parse_and_bad_factors_are_refused() {
        let v = parse("fluid.rheology.index=1.1,0.9").unwrap();
        assert_eq!(v.path, "fluid.rheology.index");
        assert_eq!(v.factors, [0.9, 1.1]);
        for (spec, says) in [
            ("fluid.density_kg_m3", "expected <field path>=<factor>"),
            ("=0.8", "no field path"),
            ("fluid.density_kg_m3=0.8,x", "`x` is not a number"),
            ("fluid.density_kg_m3=0", "finite number > 0"),
            ("fluid.density_kg_m3=-0.5", "finite number > 0"),
            ("fluid.density_kg_m3=inf", "finite number > 0"),
            ("fluid.density_kg_m3=NaN", "finite number > 0"),
            ("fluid.density_kg_m3=1", "base run"),
            ("fluid.density_kg_m3=0.8,0.8", "twice"),
        ] {
            let e = message(parse(spec));
            assert!(e.contains(says), "{spec}: {e}");
        }
    }

    #[test]
    fn a_path_reaches_any_number_and_nothing_else() {
        let s = mud();
        assert_eq!(value_at(&s, "fluid.rheology.yield_stress_pa").unwrap(), 25.0);
        assert_eq!(value_at(&s, "fluid.rheology.regularisation.m_s").unwrap(), 100.0);
        assert_eq!(value_at(&s, "gravity_m_s2[1]").unwrap(), -9.81);
        assert_eq!(value_at(&s, "fluid.regions[0].x_max_m").unwrap(), 0.5);
        // a default the file does not write
        assert_eq!(value_at(&s, "numerics.h_over_dx").unwrap(), 1.3);
        for (path, says) in [
            (
                "fluid.rheology.yeld_stress_pa",
                "fluid.rheology has no field `yeld_stress_pa`",
            ),
            ("fluids.density_kg_m3", "the scene has no field `fluids`"),
            ("fluid.rheology.model", "a string (\"herschel_bulkley\")"),
            ("fluid.rheology", "a table (fields:"),
            ("gravity_m_s2", "an array of 2 values"),
            ("gravity_m_s2[2]", "has 2 elements, no [2]"),
            ("fluid.density_kg_m3.x", "is a number (1200), it has no field `x`"),
            ("fluid.regions[x]", "not an array index"),
        ] {
            let e = message(value_at(&s, path));
            assert!(e.contains(path) && e.contains(says), "{path}: {e}");
        }
    }

    #[test]
    fn a_scaled_scene_is_checked_as_a_scene_file() {
        let s = mud();
        let (scene, v) = scaled(&s, "fluid.rheology.yield_stress_pa", 0.8).unwrap();
        assert_eq!(v, 20.0);
        match scene.fluid.rheology {
            isph::scene::Rheology::HerschelBulkley { yield_stress_pa, .. } => assert_eq!(yield_stress_pa, 20.0),
            other => panic!("{other:?}"),
        }
        // the rest is untouched
        assert_eq!(
            serde_json::to_string(&scene.walls).unwrap(),
            serde_json::to_string(&crate::testdata::scene("dambreak_mud").walls).unwrap()
        );
        let e = message(scaled(&s, "fluid.rheology.index", 5.0));
        assert!(
            e.contains("fluid.rheology.index") && e.contains("2.5") && e.contains("[0.05, 2]"),
            "{e}"
        );
    }
}
