//! Result tables as polars DataFrames: written to CSV whole or not at all (a temporary file, then
//! a rename) and read back, both through polars' CSV writer and reader. Every table of
//! `compare` (errors, convergence levels, errors, orders and slopes, stability) goes through
//! here.

use crate::CompareError;
use polars::prelude::*;
use std::path::Path;

/// A polars error as the harness's.
pub fn err(e: PolarsError) -> CompareError {
    CompareError::Table(e.to_string())
}

/// Writes `df` to `path` as CSV with a header, atomically.
pub fn write_csv(df: &mut DataFrame, path: &Path) -> Result<(), CompareError> {
    let mut bytes = Vec::new();
    CsvWriter::new(&mut bytes)
        .include_header(true)
        .finish(df)
        .map_err(err)?;
    Ok(isph::output::write_atomic(path, &bytes)?)
}

/// Reads a CSV table with a header written by [`write_csv`].
pub fn read_csv(path: &Path) -> Result<DataFrame, CompareError> {
    CsvReadOptions::default()
        .with_has_header(true)
        .try_into_reader_with_file_path(Some(path.to_path_buf()))
        .map_err(err)?
        .finish()
        .map_err(err)
}

/// Column `name` of `df` as f64 values (nulls as NaN).
pub fn f64_column(df: &DataFrame, name: &str) -> Result<Vec<f64>, CompareError> {
    let c = df.column(name).map_err(err)?.cast(&DataType::Float64).map_err(err)?;
    let c = c.f64().map_err(err)?;
    Ok((0..c.len()).map(|i| c.get(i).unwrap_or(f64::NAN)).collect())
}

/// Column `name` of `df` as strings (nulls as "").
pub fn str_column(df: &DataFrame, name: &str) -> Result<Vec<String>, CompareError> {
    let c = df.column(name).map_err(err)?;
    let c = c.str().map_err(err)?;
    Ok((0..c.len()).map(|i| c.get(i).unwrap_or("").to_string()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_reads_back_as_written() {
        let mut df = df!(
            "name" => ["a", "b, with a comma"],
            "x" => [0.12, f64::NAN],
            "n" => [3u64, 4],
            "ok" => [true, false],
        )
        .unwrap();
        let path = std::env::temp_dir().join(format!("table_{}.csv", std::process::id()));
        write_csv(&mut df, &path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, "name,x,n,ok\na,0.12,3,true\n\"b, with a comma\",NaN,4,false\n");
        let back = read_csv(&path).unwrap();
        assert_eq!(back.shape(), (2, 4));
        assert_eq!(str_column(&back, "name").unwrap(), ["a", "b, with a comma"]);
        let x = f64_column(&back, "x").unwrap();
        assert_eq!(x[0], 0.12);
        assert!(x[1].is_nan());
        assert_eq!(f64_column(&back, "n").unwrap(), [3.0, 4.0]);
        std::fs::remove_file(&path).ok();
    }
}
