//! Reading numeric CSV text (motion tables, signals, reference points, digitised data): the
//! lowest layer, shared by the tank's motion tables and the applications' inputs.

use crate::Real;

/// Reads the numbers in `columns` (from 0) of every row of a CSV: blank lines and `#` comments
/// are skipped, a first row that is not numeric is taken as the header. Every row must have as
/// many fields as the first (header or data), so a row cut short is an error, not data. `what`
/// names the columns in error messages, which give the line number.
pub fn read_number_rows(
    text: &str,
    columns: &[usize],
    what: &str,
) -> Result<Vec<Vec<Real>>, String> {
    let mut rows: Vec<Vec<Real>> = Vec::new();
    let mut first = true;
    let mut field_count = None;
    for (number, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        match field_count {
            None => field_count = Some(fields.len()),
            Some(count) if count != fields.len() => {
                return Err(format!(
                    "line {}: {} fields where the first row has {count} (a row cut short or malformed): `{line}`",
                    number + 1,
                    fields.len()
                ))
            }
            Some(_) => {}
        }
        let parsed: Option<Vec<Real>> = columns
            .iter()
            .map(|&c| fields.get(c).and_then(|f| f.parse::<Real>().ok()))
            .collect();
        match parsed {
            Some(values) => {
                if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
                    return Err(format!("line {}: value {bad} is not finite", number + 1));
                }
                rows.push(values);
            }
            None if first => {}
            None => {
                return Err(format!(
                    "line {}: expected numbers in columns {:?} ({what}), found `{line}`",
                    number + 1,
                    columns.iter().map(|c| c + 1).collect::<Vec<_>>()
                ))
            }
        }
        first = false;
    }
    Ok(rows)
}
