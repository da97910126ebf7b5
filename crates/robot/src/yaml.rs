//! The YAML that robot descriptions carry (ROS configuration files read by xacro's
//! `load_yaml`): block mappings and sequences, flow sequences and mappings, plain and
//! quoted scalars, comments, `---`, and the angle tags xacro's loader adds, `!degrees`
//! (the value times pi/180) and `!radians`. Every value keeps its line, for messages.
//! Anchors, aliases, block scalars (`|`, `>`) and multi-line plain scalars are refused
//! with the line, not misread.

use std::fmt;

/// A YAML value with the line (1-based) it starts on.
#[derive(Clone, Debug, PartialEq)]
pub struct Yaml {
    /// The value.
    pub value: YamlValue,
    /// 1-based line.
    pub line: u32,
}

/// A YAML value.
#[derive(Clone, Debug, PartialEq)]
pub enum YamlValue {
    /// `~`, `null` or nothing.
    Null,
    /// `true` / `false` (any case).
    Bool(bool),
    /// A whole number.
    Int(i64),
    /// Any other number (and `!degrees` / `!radians` values).
    Float(f64),
    /// Anything else.
    Str(String),
    /// `- a` items, or `[a, b]`.
    List(Vec<Yaml>),
    /// `key: value` entries in file order, or `{k: v}`.
    Map(Vec<(String, Yaml)>),
}

/// What is wrong with a YAML text, and where.
#[derive(Clone, Debug, PartialEq)]
pub struct YamlError {
    /// 1-based line.
    pub line: u32,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for YamlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

impl Yaml {
    /// The entry `key` of a mapping.
    pub fn get(&self, key: &str) -> Option<&Yaml> {
        match &self.value {
            YamlValue::Map(m) => m.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    /// The value as a number, when it is one.
    pub fn as_f64(&self) -> Option<f64> {
        match self.value {
            YamlValue::Int(i) => Some(i as f64),
            YamlValue::Float(x) => Some(x),
            _ => None,
        }
    }

    /// The numbers of a ROS message field with the components `names` (the entry `key`
    /// of its parent, for messages), written either as a mapping (`{x: 1, y: 2}`, a
    /// missing component 0 as in a message) or as a list of all of them in order
    /// (`[1, 2, 3]`, as MotionBenchMaker and robowflex write poses); null is all zero.
    /// Any other form, or a key that is not a component, is an error at its line, never
    /// a zero.
    pub fn components<const N: usize>(
        &self,
        key: &str,
        names: [&str; N],
    ) -> Result<[f64; N], YamlError> {
        let mut out = [0.0; N];
        let form = || format!("{{{}}} or [{}]", names.join(", "), names.join(", "));
        let error = |line: u32, message: String| YamlError { line, message };
        let number = |y: &Yaml, what: String| {
            y.as_f64()
                .filter(|v| v.is_finite())
                .ok_or_else(|| error(y.line, format!("{what} must be a finite number")))
        };
        match &self.value {
            YamlValue::Null => {}
            YamlValue::Map(entries) => {
                if let Some((k, v)) = entries.iter().find(|(k, _)| !names.contains(&k.as_str())) {
                    return Err(error(
                        v.line,
                        format!("'{key}' has no component '{k}': write it as {}", form()),
                    ));
                }
                for (slot, name) in out.iter_mut().zip(names) {
                    if let Some(v) = self.get(name) {
                        *slot = number(v, format!("'{name}'"))?;
                    }
                }
            }
            YamlValue::List(items) if items.len() == N => {
                for (slot, (item, name)) in out.iter_mut().zip(items.iter().zip(names)) {
                    *slot = number(item, format!("'{key}': {name}"))?;
                }
            }
            YamlValue::List(items) => {
                return Err(error(
                    self.line,
                    format!("'{key}' has {} values: write it as {}", items.len(), form()),
                ));
            }
            _ => return Err(error(self.line, format!("'{key}' must be {}", form()))),
        }
        Ok(out)
    }
}

/// One meaningful line: its number, indentation and content without the comment.
struct Line<'a> {
    number: u32,
    indent: usize,
    text: &'a str,
}

/// Parses a YAML document.
pub fn parse(text: &str) -> Result<Yaml, YamlError> {
    let mut lines = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let number = u32::try_from(i + 1).unwrap_or(u32::MAX);
        let content = strip_comment(raw).trim_end();
        let trimmed = content.trim_start();
        if trimmed.is_empty() || trimmed == "---" || trimmed.starts_with('%') {
            continue;
        }
        if trimmed == "..." {
            break;
        }
        if content.starts_with('\t') {
            return Err(YamlError {
                line: number,
                message: "a tab in the indentation: YAML indents with spaces".into(),
            });
        }
        lines.push(Line {
            number,
            indent: content.len() - trimmed.len(),
            text: trimmed,
        });
    }
    if lines.is_empty() {
        return Ok(Yaml {
            value: YamlValue::Null,
            line: 1,
        });
    }
    let mut at = 0;
    let indent = lines[0].indent;
    let value = block(&lines, &mut at, indent)?;
    if let Some(extra) = lines.get(at) {
        return Err(YamlError {
            line: extra.number,
            message: "unexpected indentation".into(),
        });
    }
    Ok(value)
}

/// The text before a `#` that starts a comment (not inside quotes).
fn strip_comment(line: &str) -> &str {
    let mut quote = None;
    let bytes = line.as_bytes();
    for (i, &c) in bytes.iter().enumerate() {
        match (quote, c) {
            (None, b'\'' | b'"') => quote = Some(c),
            (Some(q), _) if c == q => quote = None,
            (None, b'#') if i == 0 || bytes[i - 1] == b' ' || bytes[i - 1] == b'\t' => {
                return &line[..i];
            }
            _ => {}
        }
    }
    line
}

/// The block (mapping, sequence or scalar) whose lines start at `lines[*at]`, indented
/// by `indent`.
fn block(lines: &[Line<'_>], at: &mut usize, indent: usize) -> Result<Yaml, YamlError> {
    let first = &lines[*at];
    if first.text == "-" || first.text.starts_with("- ") {
        let mut items = Vec::new();
        while let Some(l) = lines.get(*at) {
            if l.indent != indent || !(l.text == "-" || l.text.starts_with("- ")) {
                break;
            }
            let rest = l.text[1..].trim_start();
            *at += 1;
            if rest.is_empty() {
                items.push(nested(lines, at, indent, l.number)?);
            } else if split_key(rest).is_some() {
                // "- key: value" starts a mapping indented past the dash.
                let inner = indent + (l.text.len() - rest.len());
                let virtual_line = [Line {
                    number: l.number,
                    indent: inner,
                    text: rest,
                }];
                let mut merged: Vec<Line<'_>> = virtual_line.into_iter().collect();
                let start = *at;
                while let Some(n) = lines.get(*at) {
                    if n.indent < inner {
                        break;
                    }
                    *at += 1;
                }
                merged.extend(lines[start..*at].iter().map(|n| Line {
                    number: n.number,
                    indent: n.indent,
                    text: n.text,
                }));
                let mut k = 0;
                items.push(block(&merged, &mut k, inner)?);
            } else {
                items.push(scalar_or_flow(rest, l.number)?);
            }
        }
        return Ok(Yaml {
            value: YamlValue::List(items),
            line: first.number,
        });
    }
    if split_key(first.text).is_some() {
        let mut entries: Vec<(String, Yaml)> = Vec::new();
        while let Some(l) = lines.get(*at) {
            if l.indent != indent {
                if l.indent > indent {
                    return Err(YamlError {
                        line: l.number,
                        message: "unexpected indentation".into(),
                    });
                }
                break;
            }
            let Some((key, rest)) = split_key(l.text) else {
                return Err(YamlError {
                    line: l.number,
                    message: format!("expected 'key: value', got '{}'", l.text),
                });
            };
            if entries.iter().any(|(k, _)| *k == key) {
                return Err(YamlError {
                    line: l.number,
                    message: format!("a second key '{key}' in this mapping"),
                });
            }
            *at += 1;
            let value = if rest.is_empty() {
                nested(lines, at, indent, l.number)?
            } else {
                scalar_or_flow(rest, l.number)?
            };
            entries.push((key, value));
        }
        return Ok(Yaml {
            value: YamlValue::Map(entries),
            line: first.number,
        });
    }
    *at += 1;
    if lines.get(*at).is_some_and(|n| n.indent > indent) {
        return Err(YamlError {
            line: first.number,
            message: "a plain scalar over several lines is not read: quote it on one line".into(),
        });
    }
    scalar_or_flow(first.text, first.number)
}

/// The value under a key or dash whose line holds nothing more: the block indented
/// deeper on the next lines, a sequence at the same indentation (under a key), or null.
fn nested(lines: &[Line<'_>], at: &mut usize, indent: usize, line: u32) -> Result<Yaml, YamlError> {
    match lines.get(*at) {
        Some(n) if n.indent > indent => {
            let inner = n.indent;
            block(lines, at, inner)
        }
        Some(n) if n.indent == indent && (n.text == "-" || n.text.starts_with("- ")) => {
            block(lines, at, indent)
        }
        _ => Ok(Yaml {
            value: YamlValue::Null,
            line,
        }),
    }
}

/// `key: rest` when `text` is a mapping entry (a key, then a colon and a space or the
/// end of the line).
fn split_key(text: &str) -> Option<(String, &str)> {
    let (key, rest) = if let Some(q @ ('"' | '\'')) = text.chars().next() {
        let end = text[1..].find(q)? + 1;
        let after = text[end + 1..].trim_start();
        let rest = after.strip_prefix(':')?;
        (text[1..end].to_string(), rest)
    } else {
        let mut split = None;
        for (i, c) in text.char_indices() {
            if c == ':' && text[i + 1..].chars().next().is_none_or(|n| n == ' ') {
                split = Some(i);
                break;
            }
            if matches!(c, '[' | '{') && i == 0 {
                return None;
            }
        }
        let i = split?;
        (text[..i].trim().to_string(), &text[i + 1..])
    };
    if !(rest.is_empty() || rest.starts_with(' ')) {
        return None;
    }
    Some((key, rest.trim()))
}

/// A scalar, or a flow collection, on one line.
fn scalar_or_flow(text: &str, line: u32) -> Result<Yaml, YamlError> {
    let mut chars: Vec<char> = text.chars().collect();
    chars.retain(|c| *c != '\r');
    let mut at = 0;
    let value = flow(&chars, &mut at, line, false)?;
    skip_spaces(&chars, &mut at);
    if at != chars.len() {
        return Err(YamlError {
            line,
            message: format!(
                "unexpected '{}' after the value",
                chars[at..].iter().collect::<String>()
            ),
        });
    }
    Ok(value)
}

fn skip_spaces(chars: &[char], at: &mut usize) {
    while chars.get(*at).is_some_and(|c| c.is_whitespace()) {
        *at += 1;
    }
}

/// A flow value at `chars[*at]`; `inside`: within `[...]` or `{...}` (where `,` ends a
/// plain scalar).
fn flow(chars: &[char], at: &mut usize, line: u32, inside: bool) -> Result<Yaml, YamlError> {
    let err = |message: String| YamlError { line, message };
    skip_spaces(chars, at);
    let mut tag = None;
    if chars.get(*at) == Some(&'!') {
        let start = *at;
        while chars.get(*at).is_some_and(|c| !c.is_whitespace()) {
            *at += 1;
        }
        tag = Some(chars[start..*at].iter().collect::<String>());
        skip_spaces(chars, at);
    }
    if matches!(chars.get(*at), Some('&' | '*')) {
        return Err(err(
            "anchors and aliases are not read: write the value out".into()
        ));
    }
    if matches!(chars.get(*at), Some('|' | '>')) && !inside {
        return Err(err(
            "block scalars (| and >) are not read: quote the text on one line".into(),
        ));
    }
    let value = match chars.get(*at) {
        Some('[') => flow_sequence(chars, at, line)?,
        Some('{') => flow_mapping(chars, at, line)?,
        Some(&q @ ('"' | '\'')) => YamlValue::Str(quoted(chars, at, line, q)?),
        _ => {
            let start = *at;
            while let Some(&c) = chars.get(*at) {
                if inside && matches!(c, ',' | ']' | '}') {
                    break;
                }
                if inside && c == ':' && chars.get(*at + 1).is_none_or(|n| n.is_whitespace()) {
                    break;
                }
                *at += 1;
            }
            plain(chars[start..*at].iter().collect::<String>().trim())
        }
    };
    let value = tagged(value, tag.as_deref(), line)?;
    Ok(Yaml { value, line })
}

/// A flow sequence `[a, b, ...]` at `chars[*at]` (its `[`).
fn flow_sequence(chars: &[char], at: &mut usize, line: u32) -> Result<YamlValue, YamlError> {
    let err = |message: String| YamlError { line, message };
    *at += 1;
    let mut items = Vec::new();
    loop {
        skip_spaces(chars, at);
        match chars.get(*at) {
            Some(']') => {
                *at += 1;
                break;
            }
            None => return Err(err("a flow sequence without its ']'".into())),
            _ => {}
        }
        items.push(flow(chars, at, line, true)?);
        skip_spaces(chars, at);
        match chars.get(*at) {
            Some(',') => *at += 1,
            Some(']') => {}
            None => return Err(err("a flow sequence without its ']'".into())),
            _ => return Err(err("expected ',' or ']' in a flow sequence".into())),
        }
    }
    Ok(YamlValue::List(items))
}

/// A flow mapping `{k: v, ...}` at `chars[*at]` (its `{`).
fn flow_mapping(chars: &[char], at: &mut usize, line: u32) -> Result<YamlValue, YamlError> {
    let err = |message: String| YamlError { line, message };
    *at += 1;
    let mut entries = Vec::new();
    loop {
        skip_spaces(chars, at);
        match chars.get(*at) {
            Some('}') => {
                *at += 1;
                break;
            }
            None => return Err(err("a flow mapping without its '}'".into())),
            _ => {}
        }
        let key = match flow(chars, at, line, true)?.value {
            YamlValue::Str(s) => s,
            other => scalar_text(&other),
        };
        skip_spaces(chars, at);
        if chars.get(*at) != Some(&':') {
            return Err(err(format!("expected ':' after the key '{key}'")));
        }
        *at += 1;
        entries.push((key, flow(chars, at, line, true)?));
        skip_spaces(chars, at);
        match chars.get(*at) {
            Some(',') => *at += 1,
            Some('}') => {}
            None => return Err(err("a flow mapping without its '}'".into())),
            _ => return Err(err("expected ',' or '}' in a flow mapping".into())),
        }
    }
    Ok(YamlValue::Map(entries))
}

/// A string quoted by `q` (`"` with backslash escapes, `'` with `''` for a quote) at
/// `chars[*at]` (its opening quote).
fn quoted(chars: &[char], at: &mut usize, line: u32, q: char) -> Result<String, YamlError> {
    let err = |message: String| YamlError { line, message };
    *at += 1;
    let mut s = String::new();
    loop {
        match chars.get(*at) {
            None => return Err(err("a quoted string without its closing quote".into())),
            Some(&c) if c == q => {
                if q == '\'' && chars.get(*at + 1) == Some(&'\'') {
                    s.push('\'');
                    *at += 2;
                    continue;
                }
                *at += 1;
                break;
            }
            Some('\\') if q == '"' => {
                let escaped = chars.get(*at + 1).copied().unwrap_or('\\');
                s.push(match escaped {
                    'n' => '\n',
                    't' => '\t',
                    other => other,
                });
                *at += 2;
            }
            Some(&c) => {
                s.push(c);
                *at += 1;
            }
        }
    }
    Ok(s)
}

/// `value` under its tag: the core schema's tags as they are, xacro's `!degrees` and
/// `!radians` on a number; any other tag is an error.
fn tagged(value: YamlValue, tag: Option<&str>, line: u32) -> Result<YamlValue, YamlError> {
    let err = |message: String| YamlError { line, message };
    Ok(match tag {
        None | Some("!!str" | "!!int" | "!!float" | "!!bool" | "!!map" | "!!seq") => value,
        Some(t @ ("!degrees" | "!radians")) => {
            let x = match value {
                YamlValue::Int(i) => i as f64,
                YamlValue::Float(x) => x,
                other => {
                    return Err(err(format!(
                        "{t} takes a number, got '{}'",
                        scalar_text(&other)
                    )));
                }
            };
            YamlValue::Float(if t == "!degrees" { x.to_radians() } else { x })
        }
        Some(other) => {
            return Err(err(format!(
                "the tag {other} is not read (xacro reads !degrees and !radians)"
            )));
        }
    })
}

/// A plain scalar's value: null, a boolean, a number, or the text.
fn plain(text: &str) -> YamlValue {
    match text {
        "" | "~" | "null" | "Null" | "NULL" => return YamlValue::Null,
        "true" | "True" | "TRUE" => return YamlValue::Bool(true),
        "false" | "False" | "FALSE" => return YamlValue::Bool(false),
        ".inf" | "+.inf" | ".Inf" => return YamlValue::Float(f64::INFINITY),
        "-.inf" | "-.Inf" => return YamlValue::Float(f64::NEG_INFINITY),
        ".nan" | ".NaN" => return YamlValue::Float(f64::NAN),
        _ => {}
    }
    if let Ok(i) = text.parse::<i64>() {
        return YamlValue::Int(i);
    }
    let numeric = text
        .chars()
        .all(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '+' | '-'))
        && text.chars().any(|c| c.is_ascii_digit());
    if numeric && let Ok(x) = text.parse::<f64>() {
        return YamlValue::Float(x);
    }
    YamlValue::Str(text.to_string())
}

/// A scalar as text (for keys written as numbers).
fn scalar_text(v: &YamlValue) -> String {
    match v {
        YamlValue::Null => "null".into(),
        YamlValue::Bool(b) => b.to_string(),
        YamlValue::Int(i) => i.to_string(),
        YamlValue::Float(x) => x.to_string(),
        YamlValue::Str(s) => s.clone(),
        YamlValue::List(_) | YamlValue::Map(_) => "a collection".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ros_configuration_files_read_as_their_values() {
        let y = parse(
            "# limits\njoint_limits:\n  a:\n    max_position: !degrees  180.0\n    has: true\n    n: 3\n  b: {x: 1, y: [1, 2.5, 'c']}\nlist:\n  - 1\n  - name: q\n    v: \"s # not a comment\"\nempty:\n",
        )
        .unwrap();
        let a = y.get("joint_limits").unwrap().get("a").unwrap();
        assert_eq!(
            a.get("max_position").unwrap().as_f64(),
            Some(std::f64::consts::PI)
        );
        assert_eq!(a.get("has").unwrap().value, YamlValue::Bool(true));
        assert_eq!(a.get("n").unwrap().value, YamlValue::Int(3));
        assert_eq!(a.get("n").unwrap().line, 6);
        let b = y.get("joint_limits").unwrap().get("b").unwrap();
        assert_eq!(b.get("x").unwrap().value, YamlValue::Int(1));
        let YamlValue::List(items) = &b.get("y").unwrap().value else {
            panic!()
        };
        assert_eq!(items[2].value, YamlValue::Str("c".into()));
        let YamlValue::List(list) = &y.get("list").unwrap().value else {
            panic!()
        };
        assert_eq!(list[0].value, YamlValue::Int(1));
        assert_eq!(
            list[1].get("v").unwrap().value,
            YamlValue::Str("s # not a comment".into())
        );
        assert_eq!(y.get("empty").unwrap().value, YamlValue::Null);
    }

    #[test]
    fn what_is_not_read_is_refused_with_its_line() {
        for (text, line, fragment) in [
            ("a: &x 1\n", 1, "anchors"),
            ("a:\n  b: |\n    text\n", 2, "block scalars"),
            ("a: [1, 2\n", 1, "without its ']'"),
            ("a: 1\na: 2\n", 2, "a second key"),
            ("a: !weird 1\n", 1, "the tag !weird"),
        ] {
            let e = parse(text).unwrap_err();
            assert_eq!(e.line, line, "{text}");
            assert!(e.message.contains(fragment), "{e}");
        }
    }
}
