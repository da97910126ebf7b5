//! The readers of tables and lists that several commands share.

use crate::error::CliError;
use loadplan_trajectory::KeyPoints;
use std::path::Path;

/// Reads a text file, naming it in the error.
pub fn read_text(path: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(path)
        .map_err(|e| CliError(format!("{}: cannot read the file: {e}", path.display())))
}

/// Parses a comma-separated list of finite numbers, as given to `--joints` or `--pose`.
/// `what` names the option in messages.
pub fn parse_numbers(text: &str, what: &str) -> Result<Vec<f64>, CliError> {
    text.split(',')
        .map(|t| {
            let t = t.trim();
            match t.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(CliError(format!("{what}: '{t}' is not a finite number"))),
            }
        })
        .collect()
}

/// A CSV table of numbers: a header row of column names (when the first row is not
/// numeric) and rows of finite numbers, all of the same length.
#[derive(Debug)]
pub struct NumberTable {
    /// Column names, when the file has a header row.
    pub header: Option<Vec<String>>,
    /// Rows with their 1-based line numbers.
    pub rows: Vec<(usize, Vec<f64>)>,
}

/// Reads a CSV file of numbers (comma separated, fields trimmed and optionally quoted,
/// a UTF-8 byte-order mark at the start ignored; comment lines (`#` after any blanks) and
/// blank lines skipped), read by the `csv` crate. The first row is a header when any of its
/// cells is not a number. Ragged rows and non-numbers are errors naming the file, the
/// line and the column.
pub fn read_number_table(path: &Path) -> Result<NumberTable, CliError> {
    let text = read_text(path)?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut header: Option<Vec<String>> = None;
    let mut rows = Vec::new();
    let mut width = None;
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e
                .position()
                .map_or(String::new(), |p| format!(":{}", p.line()));
            CliError(format!("{}{line}: {e}", path.display()))
        })?;
        let line_no = record.position().map_or(0, |p| p.line() as usize);
        let cells: Vec<&str> = record.iter().collect();
        // A line of blanks, or a comment after blanks.
        if cells.iter().all(|c| c.is_empty()) || cells[0].starts_with('#') {
            continue;
        }
        if header.is_none() && rows.is_empty() && cells.iter().any(|c| c.parse::<f64>().is_err()) {
            header = Some(cells.iter().map(|c| c.to_string()).collect());
            width = Some(cells.len());
            continue;
        }
        if let Some(w) = width
            && cells.len() != w
        {
            return Err(CliError(format!(
                "{}:{line_no}: {} values where the {} has {w}; every row needs the same columns",
                path.display(),
                cells.len(),
                if header.is_some() {
                    "header"
                } else {
                    "first row"
                }
            )));
        }
        width = Some(cells.len());
        let mut values = Vec::with_capacity(cells.len());
        for (column, cell) in cells.iter().enumerate() {
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => values.push(v),
                _ => {
                    let name = header
                        .as_ref()
                        .map_or_else(|| format!("{}", column + 1), |h| h[column].clone());
                    return Err(CliError(format!(
                        "{}:{line_no}: column {name}: '{cell}' is not a finite number",
                        path.display()
                    )));
                }
            }
        }
        rows.push((line_no, values));
    }
    if rows.is_empty() {
        return Err(CliError(format!("{}: no rows of numbers", path.display())));
    }
    Ok(NumberTable { header, rows })
}

/// Key points from a CSV with the header `t,NAME1,NAME2,...` (times in seconds, joint
/// values in rad or m): the joint names and the checked key points.
pub fn read_key_points(path: &Path) -> Result<(Vec<String>, KeyPoints), CliError> {
    let table = read_number_table(path)?;
    let header = table.header.as_ref().filter(|h| h.first().map(String::as_str) == Some("t")).ok_or_else(|| {
        CliError(format!(
            "{}: the first row must be the header t,NAME1,NAME2,... (time, then one column per joint)",
            path.display()
        ))
    })?;
    if header.len() < 2 {
        return Err(CliError(format!(
            "{}: the header names no joint columns after t",
            path.display()
        )));
    }
    let names: Vec<String> = header[1..].to_vec();
    if let Some(dup) = names
        .iter()
        .enumerate()
        .find_map(|(i, n)| names[..i].contains(n).then_some(n))
    {
        return Err(CliError(format!(
            "{}: joint column '{dup}' appears twice",
            path.display()
        )));
    }
    let times = table.rows.iter().map(|(_, r)| r[0]).collect();
    let points: Vec<Vec<f64>> = table.rows.iter().map(|(_, r)| r[1..].to_vec()).collect();
    let key = KeyPoints::new(times, &points).map_err(|e| {
        let line = match &e {
            loadplan_trajectory::TrajectoryError::TimesNotIncreasing { index, .. } => {
                Some(table.rows[*index].0)
            }
            _ => None,
        };
        match line {
            Some(l) => CliError(format!("{}:{l}: {e}", path.display())),
            None => CliError(format!("{}: {e}", path.display())),
        }
    })?;
    Ok((names, key))
}
