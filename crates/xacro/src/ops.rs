//! Python's operations on expression values, as xacro's expressions use them:
//! indexing, attribute access (dicts as xacro's YAML wrapper allows, the `math` and
//! `xacro` modules), comparison, arithmetic (ints and floats kept apart) and the
//! built-in functions.

use super::value::Value;

/// Python's `math` functions that xacro's expressions reach, bare or as `math.NAME`.
const MATH: &[&str] = &[
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "sqrt", "exp",
    "log", "log10", "pow", "fabs", "floor", "ceil", "radians", "degrees", "hypot",
];

/// Python's built-in functions, and xacro's functions and modules, by name.
const OTHERS: &[&str] = &[
    "abs",
    "min",
    "max",
    "len",
    "int",
    "float",
    "str",
    "bool",
    "round",
    "range",
    "list",
    "zip",
    "sorted",
    "sum",
    "any",
    "all",
    "dict",
    "tuple",
    "reversed",
    "enumerate",
    "load_yaml",
    "abs_filename",
    "math",
    "xacro",
    "python",
];

/// The built-ins of xacro's `python` module (`python.NAME`) that expressions reach.
const PYTHON: &[&str] = &[
    "list",
    "dict",
    "len",
    "str",
    "float",
    "int",
    "bool",
    "min",
    "max",
    "round",
    "abs",
    "all",
    "any",
    "sum",
    "zip",
    "sorted",
    "range",
    "tuple",
    "reversed",
    "enumerate",
];

/// The names that xacro still reads bare but deprecates, with the module to use instead.
pub(super) fn deprecated_bare(name: &str) -> Option<&'static str> {
    match name {
        "sorted" | "range" => Some("python"),
        "load_yaml" | "abs_filename" | "dotify" => Some("xacro"),
        _ => None,
    }
}

/// The functions of the `xacro` module that expressions call (`xacro.NAME(...)`).
const XACRO_FUNCTIONS: [&str; 10] = [
    "load_yaml",
    "abs_filename",
    "dotify",
    "tokenize",
    "arg",
    "message",
    "warning",
    "error",
    "print_location",
    "fatal",
];

/// The names of a function's parameters, for keyword arguments (empty: it takes none).
pub(super) fn parameters(name: &str) -> &'static [&'static str] {
    match name {
        "tokenize" => &["s", "sep", "skip_empty"],
        "round" => &["number", "ndigits"],
        "split" => &["sep"],
        _ => &[],
    }
}

/// The built-in functions and modules by name.
pub(super) fn builtin(name: &str) -> Option<&'static str> {
    MATH.iter().chain(OTHERS).copied().find(|n| *n == name)
}

/// The function `name` of a module whose functions are `names`.
fn member(module: &str, names: &[&'static str], name: &str) -> Result<Value, String> {
    names
        .iter()
        .copied()
        .find(|n| *n == name)
        .map(Value::Builtin)
        .ok_or_else(|| {
            format!(
                "module '{module}' has no attribute '{name}' (it has {})",
                names.join(", ")
            )
        })
}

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

pub(super) fn call_builtin(name: &str, args: &[Value]) -> Result<Value, String> {
    let number = |i: usize| -> Result<f64, String> {
        args.get(i)
            .and_then(Value::number)
            .ok_or_else(|| format!("{name}() needs a number as argument {}", i + 1))
    };
    let arity = |n: usize| -> Result<(), String> {
        if args.len() == n {
            Ok(())
        } else {
            Err(format!(
                "{name}() takes {n} argument(s), {} given",
                args.len()
            ))
        }
    };
    let float1 = |f: fn(f64) -> f64| -> Result<Value, String> {
        arity(1)?;
        Ok(Value::Float(f(number(0)?)))
    };
    match name {
        "sin" => float1(f64::sin),
        "cos" => float1(f64::cos),
        "tan" => float1(f64::tan),
        "asin" => float1(f64::asin),
        "acos" => float1(f64::acos),
        "atan" => float1(f64::atan),
        "sinh" => float1(f64::sinh),
        "cosh" => float1(f64::cosh),
        "tanh" => float1(f64::tanh),
        "sqrt" => float1(f64::sqrt),
        "exp" => float1(f64::exp),
        "log10" => float1(f64::log10),
        "fabs" => float1(f64::abs),
        "radians" => float1(f64::to_radians),
        "degrees" => float1(f64::to_degrees),
        "log" if args.len() == 2 => Ok(Value::Float(number(0)?.ln() / number(1)?.ln())),
        "log" => float1(f64::ln),
        "atan2" => {
            arity(2)?;
            Ok(Value::Float(number(0)?.atan2(number(1)?)))
        }
        "hypot" => {
            arity(2)?;
            Ok(Value::Float(number(0)?.hypot(number(1)?)))
        }
        "pow" => {
            arity(2)?;
            Ok(Value::Float(number(0)?.powf(number(1)?)))
        }
        "floor" | "ceil" => {
            arity(1)?;
            let x = number(0)?;
            let r = if name == "floor" { x.floor() } else { x.ceil() };
            Ok(Value::Int(r as i64))
        }
        "abs" => {
            arity(1)?;
            match &args[0] {
                Value::Int(i) => Ok(Value::Int(i.abs())),
                v => Ok(Value::Float(
                    v.number().ok_or("abs() needs a number")?.abs(),
                )),
            }
        }
        "min" | "max" => extreme(name, args),
        "len" => {
            arity(1)?;
            match &args[0] {
                Value::Str(s) => Ok(Value::Int(s.chars().count() as i64)),
                Value::List(l) | Value::Tuple(l) => Ok(Value::Int(l.len() as i64)),
                Value::Dict(d) => Ok(Value::Int(d.len() as i64)),
                v => Err(format!("object of type '{}' has no len()", v.type_name())),
            }
        }
        "int" | "float" => {
            arity(1)?;
            convert(name, &args[0])
        }
        "str" => {
            arity(1)?;
            Ok(Value::Str(args[0].to_string()))
        }
        "bool" => {
            arity(1)?;
            Ok(Value::Bool(args[0].truthy()))
        }
        "round" => {
            let x = number(0)?;
            match args.get(1) {
                None => Ok(Value::Int(round_half_even(x) as i64)),
                // Rounded from the float's exact value, as Python rounds it: Rust's
                // formatting to `n` places rounds the same way (2.675 gives 2.67).
                Some(_) => match number(1)? as i32 {
                    n if n >= 0 => Ok(Value::Float(
                        format!("{x:.*}", n as usize)
                            .parse()
                            .expect("a formatted float reads back"),
                    )),
                    n => {
                        let scale = 10f64.powi(-n);
                        Ok(Value::Float(round_half_even(x / scale) * scale))
                    }
                },
            }
        }
        "range" => range(args),
        // xacro's: a dict with dotted access, which every dict here has.
        "dotify" => {
            arity(1)?;
            Ok(args[0].clone())
        }
        "tokenize" => tokenize(args),
        "list" => {
            arity(1)?;
            items(name, &args[0]).map(Value::List)
        }
        "tuple" => {
            arity(1)?;
            items(name, &args[0]).map(Value::Tuple)
        }
        "reversed" => {
            arity(1)?;
            let mut list = items(name, &args[0])?;
            list.reverse();
            Ok(Value::List(list))
        }
        "enumerate" => {
            arity(1)?;
            Ok(Value::List(
                items(name, &args[0])?
                    .into_iter()
                    .enumerate()
                    .map(|(i, v)| Value::Tuple(vec![Value::Int(i as i64), v]))
                    .collect(),
            ))
        }
        "zip" => {
            let lists = args
                .iter()
                .map(|a| items(name, a))
                .collect::<Result<Vec<_>, _>>()?;
            let n = lists.iter().map(Vec::len).min().unwrap_or(0);
            Ok(Value::List(
                (0..n)
                    .map(|i| Value::List(lists.iter().map(|l| l[i].clone()).collect()))
                    .collect(),
            ))
        }
        "sorted" => {
            arity(1)?;
            let mut list = items(name, &args[0])?;
            // Insertion sort by Python's `<`: stable, and an error (not a guess) where
            // two items do not compare.
            for i in 1..list.len() {
                let mut j = i;
                while j > 0 && compare(&list[j], "<", &list[j - 1])? {
                    list.swap(j, j - 1);
                    j -= 1;
                }
            }
            Ok(Value::List(list))
        }
        "sum" => {
            let mut total = args.get(1).cloned().unwrap_or(Value::Int(0));
            for item in items(name, args.first().ok_or("sum() needs a list")?)? {
                total = arithmetic(&total, "+", &item)?;
            }
            Ok(total)
        }
        "any" | "all" => {
            arity(1)?;
            let list = items(name, &args[0])?;
            Ok(Value::Bool(if name == "any" {
                list.iter().any(Value::truthy)
            } else {
                list.iter().all(Value::truthy)
            }))
        }
        other => Err(format!("'{other}' is a module, not a function")),
    }
}

/// xacro's `tokenize(s, sep=',; ', skip_empty=True)`: `s` split at any character of
/// `sep`, empty tokens left out unless `skip_empty` is false.
fn tokenize(args: &[Value]) -> Result<Value, String> {
    let (Some(Value::Str(s)), 1..=3) = (args.first(), args.len()) else {
        return Err(
            "tokenize() takes a string, then optionally the separators and skip_empty".into(),
        );
    };
    let sep = match args.get(1) {
        None => ",; ",
        Some(Value::Str(sep)) => sep.as_str(),
        Some(v) => {
            return Err(format!(
                "tokenize(): the separators are a str, not '{}'",
                v.type_name()
            ));
        }
    };
    let skip_empty = args.get(2).is_none_or(Value::truthy);
    Ok(Value::List(
        s.split(|c| sep.contains(c))
            .filter(|t| !(skip_empty && t.is_empty()))
            .map(|t| Value::Str(t.into()))
            .collect(),
    ))
}

/// The items of an iterable, as Python's `name()` (or a comprehension's `for`) iterates
/// it: a list's items, a string's characters, a dict's keys.
pub(super) fn items(name: &str, value: &Value) -> Result<Vec<Value>, String> {
    match value {
        Value::List(l) | Value::Tuple(l) => Ok(l.clone()),
        Value::Str(s) => Ok(s.chars().map(|c| Value::Str(c.to_string())).collect()),
        Value::Dict(d) => Ok(d.iter().map(|(k, _)| Value::Str(k.clone())).collect()),
        v => Err(format!(
            "{name}(): '{}' object is not iterable",
            v.type_name()
        )),
    }
}

/// Python's `range(stop)`, `range(start, stop)` and `range(start, stop, step)`, as a
/// list; ints only.
fn range(args: &[Value]) -> Result<Value, String> {
    let int = |v: &Value| match v {
        Value::Int(i) => Ok(*i),
        Value::Bool(b) => Ok(i64::from(*b)),
        v => Err(format!(
            "range(): '{}' object cannot be interpreted as an integer",
            v.type_name()
        )),
    };
    let (start, stop, step) = match args {
        [stop] => (0, int(stop)?, 1),
        [start, stop] => (int(start)?, int(stop)?, 1),
        [start, stop, step] => (int(start)?, int(stop)?, int(step)?),
        _ => {
            return Err(format!(
                "range() takes 1 to 3 arguments, {} given",
                args.len()
            ));
        }
    };
    if step == 0 {
        return Err("range() arg 3 must not be zero".into());
    }
    let count = if step > 0 {
        (stop - start + step - 1).div_euclid(step)
    } else {
        (start - stop - step - 1).div_euclid(-step)
    };
    if count > 1_000_000 {
        return Err(format!(
            "range() of {count} items: more than xacro files need"
        ));
    }
    Ok(Value::List(
        (0..count.max(0))
            .map(|k| Value::Int(start + k * step))
            .collect(),
    ))
}

/// Python's `min` and `max` (`name`) of `args`, or of the one list given.
fn extreme(name: &str, args: &[Value]) -> Result<Value, String> {
    let items: Vec<Value> = match args {
        [Value::List(items) | Value::Tuple(items)] => items.clone(),
        _ => args.to_vec(),
    };
    let mut best = items
        .first()
        .cloned()
        .ok_or(format!("{name}() of nothing"))?;
    for v in &items[1..] {
        let better = compare(v, if name == "min" { "<" } else { ">" }, &best)?;
        if better {
            best = v.clone();
        }
    }
    Ok(best)
}

/// Python's `int` and `float` (`name`) of `value`: a string parsed, a number truncated
/// (`int`) or widened.
fn convert(name: &str, value: &Value) -> Result<Value, String> {
    match (name, value) {
        ("int", Value::Str(s)) => s
            .trim()
            .parse::<i64>()
            .map(Value::Int)
            .map_err(|_| format!("invalid literal for int(): '{s}'")),
        ("int", v) => Ok(Value::Int(
            v.number().ok_or("int() needs a number")?.trunc() as i64,
        )),
        (_, Value::Str(s)) => s
            .trim()
            .parse::<f64>()
            .map(Value::Float)
            .map_err(|_| format!("could not convert string to float: '{s}'")),
        (_, v) => Ok(Value::Float(v.number().ok_or("float() needs a number")?)),
    }
}

/// Python's rounding: halves to the even neighbour.
fn round_half_even(x: f64) -> f64 {
    let r = x.round();
    if (x - x.trunc()).abs() == 0.5 && r % 2.0 != 0.0 {
        r - x.signum()
    } else {
        r
    }
}
