//! How xacro reads text: property values as Python literals, conditions as booleans,
//! YAML values as expression values, the spans of `${...}` and `$(...)`, and the nearest
//! name to one that is not defined.

use super::value::Value;
use crate::yaml::YamlValue;

pub(super) fn from_yaml(v: &YamlValue) -> Value {
    match v {
        YamlValue::Null => Value::None,
        YamlValue::Bool(b) => Value::Bool(*b),
        YamlValue::Int(i) => Value::Int(*i),
        YamlValue::Float(x) => Value::Float(*x),
        YamlValue::Str(s) => Value::Str(s.clone()),
        YamlValue::List(items) => Value::List(items.iter().map(|y| from_yaml(&y.value)).collect()),
        YamlValue::Map(entries) => Value::Dict(
            entries
                .iter()
                .map(|(k, y)| (k.clone(), from_yaml(&y.value)))
                .collect(),
        ),
    }
}

/// A text read as xacro reads property values: a quoted string without its quotes, else
/// an int, a float or a boolean when it is one, else the text.
pub(super) fn literal(v: Value) -> Value {
    let Value::Str(s) = &v else { return v };
    if s.len() >= 2 && s.starts_with('\'') && s.ends_with('\'') {
        return Value::Str(s[1..s.len() - 1].to_string());
    }
    if s.contains('_') {
        return v;
    }
    let t = s.trim();
    if let Ok(i) = t.parse::<i64>() {
        return Value::Int(i);
    }
    if t.chars().all(|c| c.is_ascii_digit() || ".eE+-".contains(c))
        && let Ok(x) = t.parse::<f64>()
    {
        return Value::Float(x);
    }
    match t {
        "true" | "True" => Value::Bool(true),
        "false" | "False" => Value::Bool(false),
        _ => v,
    }
}

/// A condition's truth as xacro reads it: booleans, `true`/`false`, whole numbers.
pub(super) fn boolean(v: &Value) -> Option<bool> {
    match v {
        Value::Bool(b) => Some(*b),
        Value::Int(i) => Some(*i != 0),
        Value::Float(x) => Some(*x != 0.0),
        Value::Str(s) => match s.trim() {
            "true" | "True" => Some(true),
            "false" | "False" => Some(false),
            t => t.parse::<i64>().ok().map(|i| i != 0),
        },
        _ => None,
    }
}

/// The index in `s` (which starts with `open`) of the `close` that matches it, skipping
/// nested pairs and quoted strings.
pub(super) fn matching(s: &str, open: char, close: char) -> Option<usize> {
    let mut depth = 0;
    let mut quote = None;
    for (i, c) in s.char_indices() {
        match (quote, c) {
            (Some(q), _) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '\'' | '"') if open == '{' => quote = Some(c),
            (None, c) if c == open => depth += 1,
            (None, c) if c == close => {
                depth -= 1;
                if depth == 0 {
                    return Some(i);
                }
            }
            _ => {}
        }
    }
    None
}

/// The name among `names` nearest `name` by edit distance (at most a third of its
/// length away).
pub(super) fn nearest_of<'a>(name: &str, names: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    let distance = |a: &str, b: &str| {
        let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
        let mut row: Vec<usize> = (0..=b.len()).collect();
        for i in 1..=a.len() {
            let mut previous = row[0];
            row[0] = i;
            for j in 1..=b.len() {
                let keep = row[j];
                row[j] = (row[j] + 1)
                    .min(row[j - 1] + 1)
                    .min(previous + usize::from(a[i - 1] != b[j - 1]));
                previous = keep;
            }
        }
        row[b.len()]
    };
    names
        .map(|n| (distance(name, n), n))
        .filter(|(d, _)| *d <= name.chars().count().div_ceil(3).max(1))
        .min()
        .map(|(_, n)| n)
}
