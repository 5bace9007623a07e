//! A run's time series: named columns of `f64`, one row per controller tick, as CSV.
//!
//! Numbers are written in Rust's shortest round-trip form, so reading a file back gives the
//! same bits (`NaN` and `inf` included).
//!
//! ```
//! use gmlmpc_sim::report::series::TimeSeries;
//!
//! let mut run = TimeSeries::new(["t", "error"]);
//! run.push(&[0.0, 0.5])?;
//! run.push(&[0.1, 0.25])?;
//! let mut csv = Vec::new();
//! run.write_csv(&mut csv)?;
//! assert_eq!(String::from_utf8(csv.clone()).unwrap(), "t,error\n0,0.5\n0.1,0.25\n");
//! assert_eq!(TimeSeries::read_csv(csv.as_slice())?, run);
//! assert_eq!(run.points("t", "error"), Some(vec![(0.0, 0.5), (0.1, 0.25)]));
//! # Ok::<(), gmlmpc_sim::report::ReportError>(())
//! ```

use super::ReportError;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// The name errors give an in-memory reader or writer.
const STREAM: &str = "<stream>";

/// Named `f64` columns, one row per sample.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeSeries {
    columns: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl TimeSeries {
    /// An empty series with these column names.
    pub fn new<S: Into<String>>(columns: impl IntoIterator<Item = S>) -> Self {
        TimeSeries {
            columns: columns.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
        }
    }

    /// The column names.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// The rows, each as long as [`Self::columns`].
    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// Appends one row; it must have one value per column.
    pub fn push(&mut self, row: &[f64]) -> Result<(), ReportError> {
        if row.len() != self.columns.len() {
            return Err(ReportError::Shape(format!(
                "a row of {} values for {} columns",
                row.len(),
                self.columns.len()
            )));
        }
        self.rows.push(row.to_vec());
        Ok(())
    }

    /// The values of the column `name`, or `None` if there is no such column.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|row| row[j]).collect())
    }

    /// The pairs `(x, y)` of two columns (e.g. time and an error), for [`super::plot`].
    pub fn points(&self, x: &str, y: &str) -> Option<Vec<(f64, f64)>> {
        Some(self.column(x)?.into_iter().zip(self.column(y)?).collect())
    }

    /// Writes a header line of the column names and one line per row.
    pub fn write_csv<W: Write>(&self, writer: W) -> Result<(), ReportError> {
        self.write_to(writer, Path::new(STREAM))
    }

    /// Writes the series to the file `path` (see [`Self::write_csv`]).
    pub fn save(&self, path: &Path) -> Result<(), ReportError> {
        let file = std::fs::File::create(path).map_err(|source| ReportError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        self.write_to(std::io::BufWriter::new(file), path)
    }

    /// Reads a series written by [`Self::write_csv`]: a header, then rows of numbers.
    pub fn read_csv<R: Read>(reader: R) -> Result<Self, ReportError> {
        Self::read_from(reader, Path::new(STREAM))
    }

    /// Reads the series in the file `path` (see [`Self::read_csv`]).
    pub fn load(path: &Path) -> Result<Self, ReportError> {
        let file = std::fs::File::open(path).map_err(|source| ReportError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::read_from(file, path)
    }

    fn write_to<W: Write>(&self, writer: W, path: &Path) -> Result<(), ReportError> {
        let error = csv_error(path);
        let mut out = csv::Writer::from_writer(writer);
        out.write_record(&self.columns).map_err(&error)?;
        for row in &self.rows {
            out.write_record(row.iter().map(|x| x.to_string()))
                .map_err(&error)?;
        }
        out.flush().map_err(|e| error(e.into()))
    }

    fn read_from<R: Read>(reader: R, path: &Path) -> Result<Self, ReportError> {
        let error = csv_error(path);
        let mut input = csv::Reader::from_reader(reader);
        let mut series = TimeSeries::new(input.headers().map_err(&error)?.iter());
        for (n, record) in input.records().enumerate() {
            let record = record.map_err(&error)?;
            let row = record
                .iter()
                .enumerate()
                .map(|(j, field)| {
                    field.trim().parse::<f64>().map_err(|_| ReportError::Csv {
                        path: path.to_path_buf(),
                        message: format!(
                            "row {}, column {:?}: {field:?} is not a number",
                            n + 1,
                            series.columns[j]
                        ),
                    })
                })
                .collect::<Result<Vec<f64>, _>>()?;
            series.push(&row)?;
        }
        Ok(series)
    }
}

fn csv_error(path: &Path) -> impl Fn(csv::Error) -> ReportError {
    let path: PathBuf = path.to_path_buf();
    move |e| ReportError::Csv {
        path: path.clone(),
        message: e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trips_bit_for_bit() {
        let mut run = TimeSeries::new(["t", "err", "w_carry"]);
        for k in 0..50 {
            let t = k as f64 / 150.0;
            run.push(&[t, (1.3 * t).sin() * 1e-7, 1.0 / (1.0 + t)])
                .unwrap();
        }
        run.push(&[1.0, f64::NAN, f64::INFINITY]).unwrap();
        let dir = std::env::temp_dir().join(format!("gmlmpc-series-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("run.csv");
        run.save(&path).unwrap();
        let back = TimeSeries::load(&path).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(back.columns(), run.columns());
        assert_eq!(back.rows().len(), run.rows().len());
        for (a, b) in back.rows().iter().zip(run.rows()) {
            let bits = |r: &[f64]| r.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(a), bits(b));
        }
    }

    #[test]
    fn bad_input_is_a_clear_error() {
        let mut run = TimeSeries::new(["t", "err"]);
        let e = run.push(&[1.0]).unwrap_err();
        assert_eq!(e.to_string(), "a row of 1 values for 2 columns");
        let e = TimeSeries::read_csv("t,err\n0,1\n0.1,x\n".as_bytes()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "<stream>: row 2, column \"err\": \"x\" is not a number"
        );
        assert!(TimeSeries::read_csv("t,err\n0\n".as_bytes()).is_err());
        let e = TimeSeries::load(Path::new("/nonexistent/run.csv")).unwrap_err();
        assert!(e.to_string().starts_with("/nonexistent/run.csv: "), "{e}");
    }
}
