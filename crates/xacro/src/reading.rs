//! How xacro reads text: property values as Python literals, conditions as booleans,
//! YAML values as expression values, the spans of `${...}` and `$(...)`, the nearest
//! name to one that is not defined, macro parameter lists, and which names may be
//! properties.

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
/// Whether `name` is an XML name (an element's or attribute's): a letter, `_` or `:`
/// first, then letters, digits, `.`, `-`, `_` and `:`.
pub(super) fn is_xml_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_alphabetic() || c == '_' || c == ':')
        && chars.all(|c| c.is_alphanumeric() || matches!(c, '.' | '-' | '_' | ':'))
}

pub(super) fn boolean(v: &Value) -> Option<bool> {
    match v {
        Value::Bool(b) => Some(*b),
        Value::Int(i) => Some(*i != 0),
        Value::Float(x) => Some(*x != 0.0),
        Value::Str(s) => match s.trim() {
            "true" | "True" => Some(true),
            "false" | "False" => Some(false),
            // As xacro's get_boolean_value: any other text is read as a float.
            t => t.parse::<f64>().ok().map(|x| x != 0.0),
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

/// Whether `name` is a Python identifier that is not a keyword, as xacro requires of
/// property names.
pub(super) fn is_identifier(name: &str) -> bool {
    const KEYWORDS: [&str; 35] = [
        "False", "None", "True", "and", "as", "assert", "async", "await", "break", "class",
        "continue", "def", "del", "elif", "else", "except", "finally", "for", "from", "global",
        "if", "import", "in", "is", "lambda", "nonlocal", "not", "or", "pass", "raise", "return",
        "try", "while", "with", "yield",
    ];
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c == '_' || c.is_alphabetic())
        && chars.all(|c| c == '_' || c.is_alphanumeric())
        && !KEYWORDS.contains(&name)
}

/// The parameters of a macro's `params`, as xacro splits them: each `NAME`, `NAME:=DEFAULT`
/// or `NAME=DEFAULT` (the default may begin with `^` or `^|`), separated by whitespace; a
/// default holds single-quoted parts with spaces (`xyz:='0 0 0'`, its quotes kept: the
/// value is read as a property's, which drops them). An empty default is none. Each
/// with its text as written, its name and its default.
pub(super) fn macro_params(text: &str) -> Vec<(String, String, Option<String>)> {
    let mut out = Vec::new();
    let mut rest = text.trim_start();
    while !rest.is_empty() {
        let name_end = rest
            .find(|c: char| c.is_whitespace() || c == ':' || c == '=')
            .unwrap_or(rest.len());
        let name = &rest[..name_end];
        let after = &rest[name_end..];
        let Some(value) = after.strip_prefix(":=").or_else(|| after.strip_prefix('=')) else {
            // No default: the token is everything up to the next whitespace.
            let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
            out.push((rest[..end].to_string(), rest[..end].to_string(), None));
            rest = rest[end..].trim_start();
            continue;
        };
        // The default: quoted parts (spaces allowed) and unquoted characters, up to
        // whitespace outside quotes.
        let mut end = 0;
        let bytes = value.as_bytes();
        while end < bytes.len() && !(bytes[end] as char).is_whitespace() {
            if bytes[end] == b'\'' {
                end += value[end + 1..]
                    .find('\'')
                    .map_or(value.len() - end, |q| q + 2);
            } else {
                end += value[end..].chars().next().map_or(1, char::len_utf8);
            }
        }
        let default = &value[..end.min(value.len())];
        let written = &rest[..name_end + (after.len() - value.len()) + default.len()];
        out.push((
            written.to_string(),
            name.to_string(),
            (!default.is_empty()).then(|| default.to_string()),
        ));
        rest = value[default.len()..].trim_start();
    }
    out
}
