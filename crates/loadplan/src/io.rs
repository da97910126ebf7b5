//! The readers of tables and lists that several commands share.

use crate::error::CliError;
use loadplan_trajectory::KeyPoints;
use std::path::Path;

/// Reads a text file, naming it in the error.
pub fn read_text(path: &Path) -> Result<String, CliError> {
    Ok(loadplan_robot::FileError::read_text(path)?)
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

/// Key points from a CSV with the header `t,NAME1,NAME2,...` (times in seconds, joint
/// values in rad or m): the joint names and the checked key points.
pub fn read_key_points(path: &Path) -> Result<(Vec<String>, KeyPoints), CliError> {
    let table = loadplan_planner::inputs::read_number_table(path)?;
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
