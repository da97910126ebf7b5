//! The tokens of an expression: numbers (int or float as Python reads them), strings
//! (quoted with `'` or `"`, prefixed `u`, `r`, `f`, `rf` or `fr`), names and operators.

use super::Value;

#[derive(Clone, Debug, PartialEq)]
pub(super) enum Token {
    Number(Value),
    Str(String),
    /// An f-string's text, its `{...}` fields not yet evaluated.
    FString(String),
    Name(String),
    Op(&'static str),
}

const OPERATORS: &[&str] = &[
    "**", "//", "==", "!=", "<=", ">=", "+", "-", "*", "/", "%", "<", ">", "(", ")", "[", "]", ",",
    ".", ":", "{", "}", "=",
];

pub(super) fn lex(text: &str) -> Result<Vec<Token>, String> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(char::is_ascii_digit))
        {
            let start = i;
            while i < chars.len()
                && (chars[i].is_ascii_alphanumeric()
                    || chars[i] == '.'
                    || ((chars[i] == '+' || chars[i] == '-') && matches!(chars[i - 1], 'e' | 'E')))
            {
                i += 1;
            }
            let s: String = chars[start..i].iter().collect();
            let number = if let Ok(n) = s.parse::<i64>() {
                Value::Int(n)
            } else {
                Value::Float(
                    s.parse::<f64>()
                        .map_err(|_| format!("'{s}' is not a number"))?,
                )
            };
            out.push(Token::Number(number));
        } else if c == '\'' || c == '"' {
            let (s, end) = string(&chars, i, false)?;
            i = end;
            out.push(Token::Str(s));
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            let name: String = chars[start..i].iter().collect();
            // A string's prefix: `u'...'` (the same string), `r'...'` (raw) or `f'...'`
            // (formatted), `rf`/`fr` both.
            let prefix = name.to_ascii_lowercase();
            if matches!(prefix.as_str(), "u" | "r" | "f" | "rf" | "fr")
                && matches!(chars.get(i), Some('\'' | '"'))
            {
                let (s, end) = string(&chars, i, prefix.contains('r'))?;
                i = end;
                out.push(if prefix.contains('f') {
                    Token::FString(s)
                } else {
                    Token::Str(s)
                });
            } else {
                out.push(Token::Name(name));
            }
        } else {
            let rest: String = chars[i..chars.len().min(i + 2)].iter().collect();
            let op = OPERATORS
                .iter()
                .find(|op| rest.starts_with(**op))
                .ok_or_else(|| format!("'{c}' is not part of an expression"))?;
            out.push(Token::Op(op));
            i += op.len();
        }
    }
    Ok(out)
}

/// The index in an f-string field of the first `stop` (`}`, the field's end, or `:`,
/// its format spec's start) outside brackets and quoted strings.
pub(super) fn top_level(field: &str, stop: char) -> Option<usize> {
    let (mut depth, mut quote) = (0usize, None);
    for (i, c) in field.char_indices() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, c) if c == stop && depth == 0 => return Some(i),
            (None, '\'' | '"') => quote = Some(c),
            (None, '(' | '[' | '{') => depth += 1,
            (None, ')' | ']' | '}') => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    None
}

/// The string literal whose opening quote is at `chars[i]`, and the index after its
/// closing quote; a backslash escapes the next character unless `raw`.
fn string(chars: &[char], mut i: usize, raw: bool) -> Result<(String, usize), String> {
    let quote = chars[i];
    let mut s = String::new();
    i += 1;
    loop {
        match chars.get(i) {
            None => return Err("a string without its closing quote".into()),
            Some(&q) if q == quote => return Ok((s, i + 1)),
            Some('\\') if !raw => {
                s.push(*chars.get(i + 1).unwrap_or(&'\\'));
                i += 2;
            }
            Some(&ch) => {
                s.push(ch);
                i += 1;
            }
        }
    }
}
