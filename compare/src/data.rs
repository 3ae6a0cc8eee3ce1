//! Digitised data sets: CSV files whose leading `#` lines carry the provenance, then a header
//! row, then numbers.

use crate::CompareError;
use std::path::Path;

/// A table of numbers with the provenance lines it came with.
#[derive(Debug, Clone)]
pub struct Dataset {
    pub provenance: Vec<String>,
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Dataset {
    pub fn read(path: &Path) -> Result<Self, CompareError> {
        let err = |message: String| CompareError::Read {
            path: path.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        let provenance: Vec<String> = text
            .lines()
            .take_while(|l| l.starts_with('#'))
            .map(|l| l.trim_start_matches('#').trim().to_string())
            .collect();
        let body: String = text
            .lines()
            .filter(|l| !l.starts_with('#'))
            .collect::<Vec<_>>()
            .join("\n");
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(body.as_bytes());
        let columns = rdr
            .headers()
            .map_err(|e| err(e.to_string()))?
            .iter()
            .map(str::to_string)
            .collect::<Vec<_>>();
        let mut rows = Vec::new();
        for (k, rec) in rdr.records().enumerate() {
            let rec = rec.map_err(|e| err(e.to_string()))?;
            let row = rec
                .iter()
                .map(|v| {
                    v.parse::<f64>()
                        .map_err(|_| err(format!("data row {}: `{v}` is not a number", k + 1)))
                })
                .collect::<Result<Vec<f64>, _>>()?;
            rows.push(row);
        }
        Ok(Self {
            provenance,
            columns,
            rows,
        })
    }

    /// Column k as a vector.
    pub fn column(&self, k: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[k]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_provenance_header_and_numbers() {
        let dir = std::env::temp_dir().join(format!("compare-data-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("d.csv");
        std::fs::write(&f, "# DATASET: test\n# second line\nT,Z\n0.5, 1.0\n1.5,2.25\n").unwrap();
        let d = Dataset::read(&f).unwrap();
        assert_eq!(d.provenance, vec!["DATASET: test", "second line"]);
        assert_eq!(d.columns, vec!["T", "Z"]);
        assert_eq!(d.column(1), vec![1.0, 2.25]);
        std::fs::write(&f, "T,Z\n0.5,abc\n").unwrap();
        assert!(Dataset::read(&f)
            .unwrap_err()
            .to_string()
            .contains("`abc` is not a number"));
    }
}
