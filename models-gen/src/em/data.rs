//! Loading training data: a CSV file with a header, the selected numeric columns only.
//!
//! Other columns are ignored (they may hold anything). Every selected cell must be a finite
//! number; the first that is not is reported with its line and column. Rows can be restricted
//! to those whose `column` equals `value` (e.g. `task=0`), compared as numbers when both parse
//! and as text otherwise.

use super::columns;
use super::error::TrainError;
use std::path::Path;

/// Keep only rows whose `column` equals `value`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RowFilter {
    /// The column compared (need not be selected).
    pub column: String,
    /// The value kept.
    pub value: String,
}

impl RowFilter {
    /// Parses `COLUMN=VALUE`.
    pub fn parse(s: &str) -> Result<Self, TrainError> {
        match s.split_once('=') {
            Some((c, v)) if !c.trim().is_empty() => Ok(Self {
                column: c.trim().to_owned(),
                value: v.trim().to_owned(),
            }),
            _ => Err(TrainError::Setting(format!(
                "row filter '{s}' is not of the form COLUMN=VALUE"
            ))),
        }
    }

    fn keeps(&self, cell: &str) -> bool {
        let cell = cell.trim();
        match (cell.parse::<f64>(), self.value.parse::<f64>()) {
            (Ok(a), Ok(b)) => a == b,
            _ => cell == self.value,
        }
    }
}

/// The selected columns of a CSV file, row-major, plus where they came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// The path as given.
    pub path: String,
    /// Names of the selected columns, in selection order.
    pub columns: Vec<String>,
    /// Number of rows kept.
    pub rows: usize,
    /// `rows × columns.len()` values, row-major.
    pub values: Vec<f64>,
    /// `fnv1a64:` and 16 hex digits: the FNV-1a hash of the whole file's bytes.
    pub hash: String,
}

impl Table {
    /// Number of selected columns.
    pub fn dim(&self) -> usize {
        self.columns.len()
    }
}

/// 64-bit FNV-1a hash.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Which header columns to keep, given the header.
pub type Pick<'a> = &'a dyn Fn(&[String], &str) -> Result<Vec<usize>, TrainError>;

/// Loads `path`, keeping the columns chosen by `pick` and the rows passing `filter`.
pub fn load(path: &Path, pick: Pick<'_>, filter: Option<&RowFilter>) -> Result<Table, TrainError> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| TrainError::Io {
        path: shown.clone(),
        source,
    })?;
    parse(&shown, &bytes, pick, filter)
}

/// Picks the comma-separated names/globs of `specs` in order (see [`columns::select`]), each
/// column at most once.
pub fn pick_specs(specs: &[&str]) -> impl Fn(&[String], &str) -> Result<Vec<usize>, TrainError> {
    let specs: Vec<String> = specs.iter().map(|s| s.to_string()).collect();
    move |header, path| {
        let mut idx = Vec::new();
        for s in &specs {
            idx.extend(columns::select(s, header, path)?);
        }
        for (a, &j) in idx.iter().enumerate() {
            if idx[..a].contains(&j) {
                return Err(TrainError::DuplicateColumn {
                    name: header[j].clone(),
                });
            }
        }
        Ok(idx)
    }
}

/// Picks exactly the named columns, in order.
pub fn pick_names(names: &[String]) -> impl Fn(&[String], &str) -> Result<Vec<usize>, TrainError> {
    let names = names.to_vec();
    move |header, path| {
        names
            .iter()
            .map(|n| {
                header
                    .iter()
                    .position(|h| h == n)
                    .ok_or_else(|| TrainError::MissingColumn {
                        path: path.to_owned(),
                        name: n.clone(),
                    })
            })
            .collect()
    }
}

/// Parses CSV `bytes` (see [`load`]); `path` is used in messages only.
pub fn parse(
    path: &str,
    bytes: &[u8],
    pick: Pick<'_>,
    filter: Option<&RowFilter>,
) -> Result<Table, TrainError> {
    let csv_err = |e: csv::Error| TrainError::Csv {
        path: path.to_owned(),
        message: e.to_string(),
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(bytes);
    let header: Vec<String> = reader
        .headers()
        .map_err(csv_err)?
        .iter()
        .map(str::to_owned)
        .collect();
    let idx = pick(&header, path)?;
    let filter_col = filter
        .map(|f| {
            header
                .iter()
                .position(|h| *h == f.column)
                .ok_or_else(|| TrainError::MissingColumn {
                    path: path.to_owned(),
                    name: f.column.clone(),
                })
        })
        .transpose()?;
    let mut values = Vec::new();
    let mut rows = 0;
    let mut record = csv::StringRecord::new();
    while reader.read_record(&mut record).map_err(csv_err)? {
        let line = record.position().map_or(0, |p| p.line());
        if let (Some(f), Some(c)) = (filter, filter_col)
            && !f.keeps(&record[c])
        {
            continue;
        }
        for &j in &idx {
            let cell = &record[j];
            let v: f64 = cell.parse().map_err(|_| TrainError::NonNumeric {
                path: path.to_owned(),
                line,
                column: header[j].clone(),
                value: cell.to_owned(),
            })?;
            if !v.is_finite() {
                return Err(TrainError::NonFinite {
                    path: path.to_owned(),
                    line,
                    column: header[j].clone(),
                    value: cell.to_owned(),
                });
            }
            values.push(v);
        }
        rows += 1;
    }
    if rows == 0 {
        return Err(TrainError::NoRows {
            path: path.to_owned(),
            filter: filter.map_or(String::new(), |f| {
                format!(" where {} = {}", f.column, f.value)
            }),
        });
    }
    Ok(Table {
        path: path.to_owned(),
        columns: idx.iter().map(|&j| header[j].clone()).collect(),
        rows,
        values,
        hash: format!("fnv1a64:{:016x}", fnv1a64(bytes)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const CSV: &[u8] = b"task,x,y,label\n0,1.5,2,a\n1,2.5,-3,b\n0,3.5,4e-1,c\n";

    fn xy() -> impl Fn(&[String], &str) -> Result<Vec<usize>, TrainError> {
        pick_specs(&["x", "y"])
    }

    #[test]
    fn parses_selected_columns_and_filters_rows() {
        let t = parse("m.csv", CSV, &xy(), None).unwrap();
        assert_eq!(t.columns, ["x", "y"]);
        assert_eq!(t.rows, 3);
        assert_eq!(t.values, [1.5, 2.0, 2.5, -3.0, 3.5, 0.4]);
        let f = RowFilter::parse("task=0.0").unwrap();
        let t = parse("m.csv", CSV, &xy(), Some(&f)).unwrap();
        assert_eq!(t.values, [1.5, 2.0, 3.5, 0.4]);
        assert_eq!(t.hash, format!("fnv1a64:{:016x}", fnv1a64(CSV)));
    }

    #[test]
    fn fnv1a64_matches_the_published_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn bad_cells_name_line_and_column() {
        let bad = b"x,y\n1,2\n3,abc\n";
        let e = parse("b.csv", bad, &xy(), None).unwrap_err().to_string();
        assert_eq!(e, "b.csv: line 3, column 'y': 'abc' is not a number");
        let bad = b"x,y\n1,2\nNaN,1\n";
        let e = parse("b.csv", bad, &xy(), None).unwrap_err().to_string();
        assert_eq!(e, "b.csv: line 3, column 'x': 'NaN' is not finite");
        let bad = b"x,y\n1,inf\n";
        let e = parse("b.csv", bad, &xy(), None).unwrap_err().to_string();
        assert_eq!(e, "b.csv: line 2, column 'y': 'inf' is not finite");
        let bad = b"x,y\n1,\n";
        let e = parse("b.csv", bad, &xy(), None).unwrap_err().to_string();
        assert_eq!(e, "b.csv: line 2, column 'y': '' is not a number");
    }

    #[test]
    fn structural_errors_are_one_line() {
        let e = parse("r.csv", b"x,y\n1,2\n3\n", &xy(), None).unwrap_err();
        assert!(matches!(e, TrainError::Csv { .. }), "{e}");
        let e = parse("e.csv", b"x,y\n", &xy(), None)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "e.csv: no data rows");
        let f = RowFilter::parse("task=7").unwrap();
        let e = parse("m.csv", CSV, &xy(), Some(&f))
            .unwrap_err()
            .to_string();
        assert_eq!(e, "m.csv: no data rows where task = 7");
        let f = RowFilter::parse("stage=1").unwrap();
        let e = parse("m.csv", CSV, &xy(), Some(&f))
            .unwrap_err()
            .to_string();
        assert_eq!(e, "m.csv: no column named 'stage' in the header");
        assert!(RowFilter::parse("task").is_err());
        let e = parse("m.csv", CSV, &pick_specs(&["x,y", "?"]), None)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "column 'x' is selected more than once");
        let e = parse("m.csv", CSV, &pick_names(&["x".into(), "z".into()]), None)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "m.csv: no column named 'z' in the header");
    }
}
