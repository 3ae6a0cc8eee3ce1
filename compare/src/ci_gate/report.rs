//! The gate's rows as a markdown table (`gate.md`, also what `compare gate` prints) and as
//! JUnit XML (`gate.xml`: one `<testcase>` per row, a `<failure>` for a breach; the subset of
//! the format GitLab, GitHub test reporters and Jenkins all read).

use super::GateRow;
use std::fmt::Write;

/// `v` with three significant digits (at most), "NaN" for a value the run could not give.
pub fn number(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

/// "0.12 s", or "whole run" for a whole-run quantity.
fn time(r: &GateRow) -> String {
    r.t_s.map_or("whole run".into(), |t| format!("{t} s"))
}

/// The value with its unit ("1": none).
fn with_unit(v: f64, unit: &str) -> String {
    if unit == "1" {
        number(v)
    } else {
        format!("{} {unit}", number(v))
    }
}

/// "<= 0.0045 m".
fn limit(r: &GateRow) -> String {
    format!("{} {}", r.bound.symbol(), with_unit(r.limit, r.unit))
}

/// The rows as a markdown table, with a summary line.
pub fn markdown(rows: &[GateRow]) -> String {
    let failed = rows.iter().filter(|r| !r.passed).count();
    let mut s = String::from("# CI gate\n\n");
    let _ = writeln!(
        s,
        "{} of {} checks passed{}.\n",
        rows.len() - failed,
        rows.len(),
        if failed == 0 { "" } else { "; FAILED" }
    );
    s.push_str("| scene | quantity | time | region | measured | limit | why the limit | result |\n");
    s.push_str("|---|---|---|---|---:|---:|---|---|\n");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            r.scene,
            r.quantity,
            time(r),
            r.region,
            with_unit(r.value, r.unit),
            limit(r),
            r.why.replace('|', "\\|").replace('\n', " "),
            if r.passed { "pass" } else { "FAIL" }
        );
    }
    s
}

/// `s` with the five XML special characters escaped (for text and attribute values).
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// The rows as a JUnit XML document: one test suite, one test case per row (class name
/// `gate.<scene>`, name `<quantity> at <time>, <region>`), a `<failure>` for each breach.
pub fn junit(rows: &[GateRow]) -> String {
    let failed = rows.iter().filter(|r| !r.passed).count();
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        s,
        "<testsuites name=\"compare gate\" tests=\"{}\" failures=\"{failed}\" errors=\"0\">",
        rows.len()
    );
    let _ = writeln!(
        s,
        "  <testsuite name=\"compare gate\" tests=\"{}\" failures=\"{failed}\" errors=\"0\" skipped=\"0\">",
        rows.len()
    );
    for r in rows {
        let name = format!("{} at {}, {}", r.quantity, time(r), r.region);
        let _ = write!(
            s,
            "    <testcase classname=\"gate.{}\" name=\"{}\" time=\"0\">",
            escape(&r.scene),
            escape(&name)
        );
        let measured = format!("measured {}, limit {}", with_unit(r.value, r.unit), limit(r));
        if r.passed {
            let _ = writeln!(s, "<system-out>{}</system-out></testcase>", escape(&measured));
        } else {
            let _ = writeln!(
                s,
                "\n      <failure type=\"breach\" message=\"{}\">{}</failure>\n    </testcase>",
                escape(&measured),
                escape(&format!("{measured}; why the limit: {}", r.why))
            );
        }
    }
    s.push_str("  </testsuite>\n</testsuites>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ci_gate::Bound;

    fn row(value: f64, passed: bool) -> GateRow {
        GateRow {
            scene: "gate_regular".into(),
            quantity: "surface_rms",
            t_s: Some(0.12),
            region: "whole tank",
            value,
            bound: Bound::AtMost,
            limit: 0.0045,
            unit: "m",
            why: "measured 3.0 mm & \"VOF\" < 2.3 mm | x".into(),
            passed,
        }
    }

    #[test]
    fn numbers_keep_three_digits() {
        assert_eq!(number(0.004523), "0.00452");
        assert_eq!(number(0.06), "0.0600");
        assert_eq!(number(0.95), "0.950");
        assert_eq!(number(120.4), "120");
        assert_eq!(number(0.0), "0");
        assert_eq!(number(f64::NAN), "NaN");
    }

    #[test]
    fn markdown_has_one_line_per_row() {
        let md = markdown(&[row(0.003, true), row(0.005, false)]);
        assert!(md.contains("1 of 2 checks passed; FAILED"), "{md}");
        assert!(
            md.contains("| gate_regular | surface_rms | 0.12 s | whole tank | 0.00300 m | <= 0.00450 m |"),
            "{md}"
        );
        assert!(md.contains("\\| x | FAIL |"), "a | in the why is escaped: {md}");
        assert_eq!(md.lines().filter(|l| l.starts_with("| gate_regular")).count(), 2);
    }

    #[test]
    fn junit_counts_and_escapes() {
        let xml = junit(&[row(0.003, true), row(f64::NAN, false), row(0.005, false)]);
        assert!(xml.contains("tests=\"3\" failures=\"2\""), "{xml}");
        assert_eq!(xml.matches("<testcase ").count(), 3);
        assert_eq!(xml.matches("</testcase>").count(), 3);
        assert_eq!(xml.matches("<failure ").count(), 2);
        assert_eq!(xml.matches("</failure>").count(), 2);
        assert!(xml.contains("&amp; &quot;VOF&quot; &lt; 2.3 mm"), "{xml}");
        assert!(!xml.contains("\"VOF\""), "{xml}");
        assert!(xml.contains("measured NaN m"), "{xml}");
    }
}
