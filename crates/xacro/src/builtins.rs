//! Python's built-in functions and xacro's modules as expressions call them: their
//! names (bare, or as `math.NAME`, `python.NAME` and `xacro.NAME`), their parameters'
//! names for keyword arguments, and their values.

use super::ops::{arithmetic, compare};
use super::value::Value;

/// Python's `math` functions that xacro's expressions reach, bare or as `math.NAME`.
pub(super) const MATH: &[&str] = &[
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
pub(super) const PYTHON: &[&str] = &[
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
pub(super) const XACRO_FUNCTIONS: [&str; 10] = [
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
pub(super) fn member(module: &str, names: &[&'static str], name: &str) -> Result<Value, String> {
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

/// `dict()`, `dict(mapping)`, `dict(pairs)` and `dict(name=value, ...)`, as Python's.
pub(super) fn dict(args: Vec<Value>, keywords: Vec<(String, Value)>) -> Result<Value, String> {
    let mut entries: Vec<(String, Value)> = match args.as_slice() {
        [] => Vec::new(),
        [Value::Dict(d)] => d.clone(),
        [Value::List(l) | Value::Tuple(l)] => l
            .iter()
            .map(|pair| match pair {
                Value::List(kv) | Value::Tuple(kv) if kv.len() == 2 => {
                    Ok((kv[0].to_string(), kv[1].clone()))
                }
                _ => Err("dict(): each item of the sequence must be a pair".to_string()),
            })
            .collect::<Result<_, _>>()?,
        [other] => {
            return Err(format!(
                "dict(): '{}' object is not iterable",
                other.type_name()
            ));
        }
        _ => {
            return Err(format!(
                "dict expected at most 1 argument, got {}",
                args.len()
            ));
        }
    };
    for (k, v) in keywords {
        match entries.iter_mut().find(|(e, _)| *e == k) {
            Some(entry) => entry.1 = v,
            None => entries.push((k, v)),
        }
    }
    Ok(Value::Dict(entries))
}
