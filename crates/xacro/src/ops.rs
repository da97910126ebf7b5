//! Python's operations on expression values, as xacro's expressions use them:
//! indexing, attribute access (dicts as xacro's YAML wrapper allows, the `math`,
//! `python` and `xacro` modules), the `str` methods, comparison and arithmetic (ints and
//! floats kept apart). The built-in functions are in [`super::builtins`].

use super::builtins::{MATH, PYTHON, XACRO_FUNCTIONS, member};
use super::value::Value;

pub(super) fn attribute(value: &Value, name: &str) -> Result<Value, String> {
    match value {
        Value::Builtin("math") => match name {
            "pi" => Ok(Value::Float(std::f64::consts::PI)),
            "e" => Ok(Value::Float(std::f64::consts::E)),
            _ => member("math", MATH, name),
        },
        Value::Builtin("python") => match name {
            "True" => Ok(Value::Bool(true)),
            "False" => Ok(Value::Bool(false)),
            _ => member("python", PYTHON, name),
        },
        // `xacro.arg(NAME)`: an argument's text, not `$(eval)`'s typed `arg()`.
        Value::Builtin("xacro") if name == "arg" => Ok(Value::Builtin("xacro.arg")),
        Value::Builtin("xacro") => member("xacro", &XACRO_FUNCTIONS, name),
        Value::Str(_) => STR_METHODS
            .iter()
            .find(|m| **m == name)
            .map(|m| Value::Method(Box::new(value.clone()), m))
            .ok_or_else(|| format!("'str' object has no attribute '{name}'")),
        Value::Dict(entries) => entries
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.clone())
            .ok_or_else(|| format!("the dict has no key '{name}' (keys: {})", keys(entries))),
        other => Err(format!(
            "'{}' object has no attribute '{name}'",
            other.type_name()
        )),
    }
}

/// The methods of Python's `str` that descriptions call.
const STR_METHODS: [&str; 10] = [
    "split",
    "strip",
    "lstrip",
    "rstrip",
    "lower",
    "upper",
    "replace",
    "startswith",
    "endswith",
    "join",
];

/// Calls `receiver.name(args)`, a method of a string, with Python's meaning.
pub(super) fn call_method(receiver: &Value, name: &str, args: &[Value]) -> Result<Value, String> {
    let Value::Str(s) = receiver else {
        return Err(format!(
            "'{}' object has no method '{name}'",
            receiver.type_name()
        ));
    };
    let text = |i: usize| -> Result<&str, String> {
        match args.get(i) {
            Some(Value::Str(t)) => Ok(t),
            Some(other) => Err(format!(
                "str.{name}() needs a str as argument {}, not '{}'",
                i + 1,
                other.type_name()
            )),
            None => Err(format!("str.{name}() needs argument {}", i + 1)),
        }
    };
    let arity = |n: std::ops::RangeInclusive<usize>| -> Result<(), String> {
        if n.contains(&args.len()) {
            Ok(())
        } else {
            Err(format!(
                "str.{name}() takes {n:?} argument(s), {} given",
                args.len()
            ))
        }
    };
    let chars = |i: usize| -> Result<Option<Vec<char>>, String> {
        match args.get(i) {
            None | Some(Value::None) => Ok(None),
            Some(_) => Ok(Some(text(i)?.chars().collect())),
        }
    };
    let strings = |v: Vec<&str>| Value::List(v.into_iter().map(|p| Value::Str(p.into())).collect());
    Ok(match name {
        "split" => {
            arity(0..=1)?;
            match args.first() {
                None | Some(Value::None) => strings(s.split_whitespace().collect()),
                Some(_) => {
                    let sep = text(0)?;
                    if sep.is_empty() {
                        return Err("empty separator".into());
                    }
                    strings(s.split(sep).collect())
                }
            }
        }
        "strip" | "lstrip" | "rstrip" => {
            arity(0..=1)?;
            let set = chars(0)?;
            let strip = |c: char| {
                set.as_ref()
                    .map_or(c.is_whitespace(), |set| set.contains(&c))
            };
            Value::Str(
                match name {
                    "strip" => s.trim_matches(strip),
                    "lstrip" => s.trim_start_matches(strip),
                    _ => s.trim_end_matches(strip),
                }
                .to_string(),
            )
        }
        "lower" | "upper" => {
            arity(0..=0)?;
            Value::Str(if name == "lower" {
                s.to_lowercase()
            } else {
                s.to_uppercase()
            })
        }
        "replace" => {
            arity(2..=2)?;
            Value::Str(s.replace(text(0)?, text(1)?))
        }
        "startswith" | "endswith" => {
            arity(1..=1)?;
            let t = text(0)?;
            Value::Bool(if name == "startswith" {
                s.starts_with(t)
            } else {
                s.ends_with(t)
            })
        }
        "join" => {
            arity(1..=1)?;
            let (Value::List(items) | Value::Tuple(items)) = &args[0] else {
                return Err(format!(
                    "str.join() needs a list, not '{}'",
                    args[0].type_name()
                ));
            };
            let parts: Result<Vec<&str>, String> = items
                .iter()
                .map(|i| match i {
                    Value::Str(t) => Ok(t.as_str()),
                    other => Err(format!(
                        "str.join(): expected str items, found '{}'",
                        other.type_name()
                    )),
                })
                .collect();
            Value::Str(parts?.join(s))
        }
        other => return Err(format!("'str' object has no attribute '{other}'")),
    })
}

fn keys(entries: &[(String, Value)]) -> String {
    entries
        .iter()
        .map(|(k, _)| k.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Python's slice `value[start:stop:step]` of a list or a string (`None` where a part is
/// left out): negative indices count from the end, and indices beyond the ends are
/// clamped to them.
pub(super) fn slice(value: &Value, parts: [&Option<Value>; 3]) -> Result<Value, String> {
    let int = |v: &Option<Value>| -> Result<Option<i64>, String> {
        match v {
            None | Some(Value::None) => Ok(None),
            Some(Value::Int(i)) => Ok(Some(*i)),
            Some(Value::Bool(b)) => Ok(Some(i64::from(*b))),
            Some(v) => Err(format!(
                "slice indices must be integers or None, not '{}'",
                v.type_name()
            )),
        }
    };
    let [start, stop, step] = parts;
    let step = int(step)?.unwrap_or(1);
    if step == 0 {
        return Err("slice step cannot be zero".into());
    }
    let pick = |n: usize| -> Result<Vec<usize>, String> {
        let n = n as i64;
        let bound = |i: Option<i64>, default: i64| -> i64 {
            match i {
                None => default,
                Some(i) => {
                    let i = if i < 0 { i + n } else { i };
                    if step > 0 {
                        i.clamp(0, n)
                    } else {
                        i.clamp(-1, n - 1)
                    }
                }
            }
        };
        let (from, to) = if step > 0 {
            (bound(int(start)?, 0), bound(int(stop)?, n))
        } else {
            (bound(int(start)?, n - 1), bound(int(stop)?, -1))
        };
        let mut out = Vec::new();
        let mut i = from;
        while (step > 0 && i < to) || (step < 0 && i > to) {
            out.push(i as usize);
            i += step;
        }
        Ok(out)
    };
    match value {
        Value::List(items) => Ok(Value::List(
            pick(items.len())?
                .into_iter()
                .map(|i| items[i].clone())
                .collect(),
        )),
        Value::Str(s) => {
            let chars: Vec<char> = s.chars().collect();
            Ok(Value::Str(
                pick(chars.len())?.into_iter().map(|i| chars[i]).collect(),
            ))
        }
        v => Err(format!("'{}' object is not subscriptable", v.type_name())),
    }
}

pub(super) fn subscript(value: &Value, index: &Value) -> Result<Value, String> {
    match (value, index) {
        (Value::Dict(entries), key) => {
            let key = key.to_string();
            entries
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, v)| v.clone())
                .ok_or_else(|| format!("KeyError: '{key}' (keys: {})", keys(entries)))
        }
        (Value::List(items) | Value::Tuple(items), Value::Int(i)) => {
            let n = items.len() as i64;
            let j = if *i < 0 { i + n } else { *i };
            usize::try_from(j)
                .ok()
                .and_then(|j| items.get(j))
                .cloned()
                .ok_or_else(|| format!("list index {i} out of range ({n} items)"))
        }
        (Value::Str(s), Value::Int(i)) => {
            let chars: Vec<char> = s.chars().collect();
            let n = chars.len() as i64;
            let j = if *i < 0 { i + n } else { *i };
            usize::try_from(j)
                .ok()
                .and_then(|j| chars.get(j))
                .map(|c| Value::Str(c.to_string()))
                .ok_or_else(|| format!("string index {i} out of range"))
        }
        (v, i) => Err(format!(
            "'{}' object cannot be indexed by '{}'",
            v.type_name(),
            i.type_name()
        )),
    }
}

pub(super) fn compare(a: &Value, op: &str, b: &Value) -> Result<bool, String> {
    if op == "in" || op == "not in" {
        let found = match b {
            Value::List(items) | Value::Tuple(items) => items.iter().any(|x| equal(x, a)),
            Value::Dict(entries) => entries.iter().any(|(k, _)| *k == a.to_string()),
            Value::Str(s) => s.contains(&a.to_string()),
            other => {
                return Err(format!(
                    "argument of type '{}' is not iterable",
                    other.type_name()
                ));
            }
        };
        return Ok(found == (op == "in"));
    }
    if op == "==" {
        return Ok(equal(a, b));
    }
    if op == "!=" {
        return Ok(!equal(a, b));
    }
    let ordering = match (a.number(), b.number(), a, b) {
        (Some(x), Some(y), _, _) => x.partial_cmp(&y),
        (_, _, Value::Str(x), Value::Str(y)) => Some(x.cmp(y)),
        _ => {
            return Err(format!(
                "'{op}' not supported between '{}' and '{}'",
                a.type_name(),
                b.type_name()
            ));
        }
    };
    let Some(o) = ordering else { return Ok(false) };
    Ok(match op {
        "<" => o.is_lt(),
        "<=" => o.is_le(),
        ">" => o.is_gt(),
        _ => o.is_ge(),
    })
}

fn equal(a: &Value, b: &Value) -> bool {
    match (a.number(), b.number()) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

pub(super) fn arithmetic(a: &Value, op: &str, b: &Value) -> Result<Value, String> {
    let unsupported = || {
        format!(
            "unsupported operand types for {op}: '{}' and '{}'",
            a.type_name(),
            b.type_name()
        )
    };
    match (a, b) {
        (Value::Str(template), args) if op == "%" => {
            return crate::format::percent(template, args).map(Value::Str);
        }
        (Value::Str(x), Value::Str(y)) if op == "+" => return Ok(Value::Str(format!("{x}{y}"))),
        (Value::List(x), Value::List(y)) if op == "+" => {
            return Ok(Value::List(x.iter().chain(y).cloned().collect()));
        }
        (Value::Tuple(x), Value::Tuple(y)) if op == "+" => {
            return Ok(Value::Tuple(x.iter().chain(y).cloned().collect()));
        }
        (Value::Str(s), Value::Int(n)) | (Value::Int(n), Value::Str(s)) if op == "*" => {
            let n = usize::try_from(*n).unwrap_or(0);
            if s.len().saturating_mul(n) > 1 << 20 {
                return Err("a repeated string of more than a megabyte".into());
            }
            return Ok(Value::Str(s.repeat(n)));
        }
        _ => {}
    }
    let int = |v: &Value| match v {
        Value::Int(i) => Some(*i),
        Value::Bool(b) => Some(i64::from(*b)),
        _ => None,
    };
    if let (Some(x), Some(y)) = (int(a), int(b)) {
        let zero = || "division by zero".to_string();
        return match op {
            "+" => x
                .checked_add(y)
                .map(Value::Int)
                .ok_or_else(|| "integer overflow".into()),
            "-" => x
                .checked_sub(y)
                .map(Value::Int)
                .ok_or_else(|| "integer overflow".into()),
            "*" => x
                .checked_mul(y)
                .map(Value::Int)
                .ok_or_else(|| "integer overflow".into()),
            "/" if y == 0 => Err(zero()),
            "/" => Ok(Value::Float(x as f64 / y as f64)),
            "//" if y == 0 => Err(zero()),
            "//" => Ok(Value::Int(
                x.div_euclid(y) - i64::from(y < 0 && x.rem_euclid(y) != 0),
            )),
            "%" if y == 0 => Err(zero()),
            "%" => Ok(Value::Int(((x % y) + y) % y)),
            "**" if y >= 0 => u32::try_from(y)
                .ok()
                .and_then(|e| x.checked_pow(e))
                .map(Value::Int)
                .ok_or_else(|| "integer overflow".into()),
            "**" => Ok(Value::Float((x as f64).powf(y as f64))),
            _ => Err(unsupported()),
        };
    }
    let (Some(x), Some(y)) = (a.number(), b.number()) else {
        return Err(unsupported());
    };
    Ok(Value::Float(match op {
        "+" => x + y,
        "-" => x - y,
        "*" => x * y,
        "/" | "//" | "%" if y == 0.0 => return Err("float division by zero".into()),
        "/" => x / y,
        "//" => (x / y).floor(),
        "%" => x - y * (x / y).floor(),
        "**" => x.powf(y),
        _ => return Err(unsupported()),
    }))
}
