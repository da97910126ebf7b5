//! Python's printf-style string formatting, `'%s_link' % prefix` and
//! `'%.3f %.3f' % (x, y)`, as xacro's expressions (Python's `eval`) read it: flags
//! (`-`, `0`, `+`, space, `#`), a width and a precision (numbers or `*`), a mapping key
//! (`%(name)s` with a dict), and the conversions `s r a d i u f F e E g G x X o c %`.
//! Written here because the expressions are evaluated here: no crate formats Python's
//! values as Python does.

use crate::value::{Value, float_repr};

/// `template % args`: a tuple gives one value per conversion, a dict the values of
/// `%(key)` conversions (or is the one value), anything else is the one value.
pub(crate) fn percent(template: &str, args: &Value) -> Result<String, String> {
    let mapping = match args {
        Value::Dict(entries) => Some(entries.as_slice()),
        _ => None,
    };
    let mut values: Vec<&Value> = match args {
        Value::Tuple(items) => items.iter().collect(),
        other => vec![other],
    };
    values.reverse();
    let mut out = String::new();
    let mut chars = template.char_indices().peekable();
    while let Some((at, c)) = chars.next() {
        if c != '%' {
            out.push(c);
            continue;
        }
        let mut spec = Spec::default();
        // A mapping key.
        let mut keyed = None;
        if chars.peek().map(|p| p.1) == Some('(') {
            chars.next();
            let mut key = String::new();
            loop {
                match chars.next() {
                    Some((_, ')')) => break,
                    Some((_, k)) => key.push(k),
                    None => return Err("incomplete format key".into()),
                }
            }
            let entries = mapping.ok_or("format requires a mapping")?;
            let value = entries
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, v)| v)
                .ok_or_else(|| format!("KeyError: '{key}'"))?;
            keyed = Some(value);
        }
        while let Some(&(_, f)) = chars.peek() {
            match f {
                '-' => spec.left = true,
                '0' => spec.zero = true,
                '+' => spec.sign = Some('+'),
                ' ' => spec.sign = spec.sign.or(Some(' ')),
                '#' => spec.alternate = true,
                _ => break,
            }
            chars.next();
        }
        spec.width = number(&mut chars, &mut values)?.unwrap_or(0);
        if chars.peek().map(|p| p.1) == Some('.') {
            chars.next();
            spec.precision = Some(number(&mut chars, &mut values)?.unwrap_or(0));
        }
        // Length modifiers are read and ignored, as Python does.
        while chars.peek().is_some_and(|p| matches!(p.1, 'h' | 'l' | 'L')) {
            chars.next();
        }
        let Some((_, conversion)) = chars.next() else {
            return Err("incomplete format".into());
        };
        if conversion == '%' {
            out.push('%');
            continue;
        }
        let value = match keyed {
            Some(v) => v,
            None => take(&mut values)?,
        };
        let text = convert(conversion, value, &spec).map_err(|e| {
            e.unwrap_or_else(|| {
                format!(
                    "unsupported format character '{conversion}' ({:#x}) at index {}",
                    conversion as u32,
                    at + 1
                )
            })
        })?;
        out.push_str(&spec.pad(text, conversion));
    }
    // A dict is one value too (`'%s' % d`), and need not be used.
    if !values.is_empty() && mapping.is_none() {
        return Err("not all arguments converted during string formatting".into());
    }
    Ok(out)
}

/// The next of `values` (kept in reverse order).
fn take<'v>(values: &mut Vec<&'v Value>) -> Result<&'v Value, String> {
    values
        .pop()
        .ok_or_else(|| "not enough arguments for format string".to_string())
}

/// The largest width or precision read: a text a megabyte long is no robot description.
const MAX_WIDTH: usize = 1 << 20;

/// A width or precision at `chars`: digits, or `*` for the next of `values`.
fn number(
    chars: &mut std::iter::Peekable<std::str::CharIndices<'_>>,
    values: &mut Vec<&Value>,
) -> Result<Option<usize>, String> {
    let n = if chars.peek().map(|p| p.1) == Some('*') {
        chars.next();
        match take(values)? {
            Value::Int(n) => usize::try_from(*n).unwrap_or(0),
            _ => return Err("* wants int".into()),
        }
    } else {
        let mut digits = String::new();
        while let Some(&(_, d)) = chars.peek().filter(|p| p.1.is_ascii_digit()) {
            digits.push(d);
            chars.next();
        }
        if digits.is_empty() {
            return Ok(None);
        }
        digits.parse().unwrap_or(usize::MAX)
    };
    if n > MAX_WIDTH {
        return Err(format!("a width or precision of {n} is past {MAX_WIDTH}"));
    }
    Ok(Some(n))
}

/// One conversion's flags, width and precision.
#[derive(Default)]
struct Spec {
    left: bool,
    zero: bool,
    sign: Option<char>,
    alternate: bool,
    width: usize,
    precision: Option<usize>,
}

impl Spec {
    /// `text` padded to the width: on the right with `-`, with zeros after the sign for
    /// numbers with `0`, else with spaces on the left.
    fn pad(&self, text: String, conversion: char) -> String {
        let len = text.chars().count();
        if len >= self.width {
            return text;
        }
        let fill = self.width - len;
        if self.left {
            return text + &" ".repeat(fill);
        }
        if self.zero && !matches!(conversion, 's' | 'r' | 'a' | 'c') {
            let split = text
                .char_indices()
                .find(|(_, c)| c.is_ascii_digit() || c.is_ascii_alphabetic())
                .map_or(0, |(i, _)| i);
            // Past a `0x` or `0o` prefix too.
            let split = if text[split..].starts_with("0x")
                || text[split..].starts_with("0X")
                || text[split..].starts_with("0o")
            {
                split + 2
            } else {
                split
            };
            return format!("{}{}{}", &text[..split], "0".repeat(fill), &text[split..]);
        }
        " ".repeat(fill) + &text
    }

    /// The sign of a number, `-` or the flag's.
    fn signed(&self, negative: bool, digits: String) -> String {
        match (negative, self.sign) {
            (true, _) => format!("-{digits}"),
            (false, Some(s)) => format!("{s}{digits}"),
            (false, None) => digits,
        }
    }
}

/// One conversion of `value`; `Err(None)` for a conversion character Python does not
/// know.
fn convert(conversion: char, value: &Value, spec: &Spec) -> Result<String, Option<String>> {
    let real = |v: &Value| {
        v.number().ok_or_else(|| {
            Some(format!(
                "%{conversion} format: a real number is required, not {}",
                v.type_name()
            ))
        })
    };
    Ok(match conversion {
        's' | 'r' | 'a' => {
            let text = if conversion == 's' {
                value.to_string()
            } else {
                value.repr()
            };
            match spec.precision {
                Some(p) => text.chars().take(p).collect(),
                None => text,
            }
        }
        'd' | 'i' | 'u' => {
            let n = match value {
                Value::Int(n) => *n,
                Value::Bool(b) => i64::from(*b),
                // Python's ints have no bound; past i64 it would print other digits.
                Value::Float(x) if x.abs() < 9.2e18 => x.trunc() as i64,
                Value::Float(x) => {
                    return Err(Some(format!(
                        "%{conversion} format: {} is beyond the integers read here",
                        float_repr(*x)
                    )));
                }
                other => return Err(real(other).err().flatten()),
            };
            spec.signed(n < 0, n.unsigned_abs().to_string())
        }
        'x' | 'X' | 'o' => {
            let n = match value {
                Value::Int(n) => *n,
                Value::Bool(b) => i64::from(*b),
                other => {
                    return Err(Some(format!(
                        "%{conversion} format: an integer is required, not {}",
                        other.type_name()
                    )));
                }
            };
            let m = n.unsigned_abs();
            let digits = match conversion {
                'x' => format!("{m:x}"),
                'X' => format!("{m:X}"),
                _ => format!("{m:o}"),
            };
            let prefix = match (spec.alternate, conversion) {
                (false, _) => "",
                (true, 'x') => "0x",
                (true, 'X') => "0X",
                (true, _) => "0o",
            };
            spec.signed(n < 0, format!("{prefix}{digits}"))
        }
        'f' | 'F' | 'e' | 'E' | 'g' | 'G' => {
            let x = real(value)?;
            let p = spec.precision.unwrap_or(6);
            let digits = if !x.is_finite() {
                let t = if x.is_nan() { "nan" } else { "inf" };
                if conversion.is_ascii_uppercase() {
                    t.to_uppercase()
                } else {
                    t.to_string()
                }
            } else {
                match conversion {
                    'f' | 'F' => format!("{:.p$}", x.abs()),
                    'e' | 'E' => exponent(x.abs(), p, conversion == 'E'),
                    _ => general(x.abs(), p, conversion == 'G', spec.alternate),
                }
            };
            spec.signed(x.is_sign_negative() && !x.is_nan(), digits)
        }
        'c' => match value {
            Value::Int(n) => u32::try_from(*n)
                .ok()
                .and_then(char::from_u32)
                .map(String::from)
                .ok_or_else(|| Some("%c arg not in range".to_string()))?,
            Value::Str(s) if s.chars().count() == 1 => s.clone(),
            _ => return Err(Some("%c requires int or char".into())),
        },
        _ => return Err(None),
    })
}

/// `x` (not negative) in scientific notation with `p` digits after the point and
/// Python's exponent (a sign and at least two digits).
fn exponent(x: f64, p: usize, upper: bool) -> String {
    let text = format!("{x:.p$e}");
    let (mantissa, e) = text.split_once('e').expect("{:e} writes an e");
    let e: i32 = e.parse().expect("an exponent");
    let sign = if e < 0 { '-' } else { '+' };
    let marker = if upper { 'E' } else { 'e' };
    format!("{mantissa}{marker}{sign}{:02}", e.abs())
}

/// `%g`: `p` significant digits (at least 1), fixed while the exponent is from -4 to
/// below `p`, else scientific; trailing zeros dropped unless `alternate`.
fn general(x: f64, p: usize, upper: bool, alternate: bool) -> String {
    let p = p.max(1);
    let scientific = format!("{x:.*e}", p - 1);
    let e: i32 = scientific
        .split_once('e')
        .and_then(|(_, e)| e.parse().ok())
        .expect("{:e} writes an exponent");
    let text = if (-4..p as i32).contains(&e) {
        let decimals = usize::try_from(p as i32 - 1 - e).unwrap_or(0);
        format!("{x:.decimals$}")
    } else {
        exponent(x, p - 1, upper)
    };
    if alternate {
        return text;
    }
    let (number, tail) = match text.find(['e', 'E']) {
        Some(i) => text.split_at(i),
        None => (text.as_str(), ""),
    };
    let number = if number.contains('.') {
        number.trim_end_matches('0').trim_end_matches('.')
    } else {
        number
    };
    format!("{number}{tail}")
}
