//! xacro's `${...}` expressions: the Python subset that robot descriptions use, with
//! Python's meaning. Numbers (int and float kept apart, as Python does), strings (with
//! the `u`, `r` and `f` prefixes: f-strings format their `{EXPR}` and `{EXPR:SPEC}`
//! fields), `True`, `False`, `None`, lists, tuples, dicts; `+ - * / // % **` (`%` of a
//! string formats it, printf-style, as Python's), comparisons, `and`, `or`, `not`, `in`,
//! `x if c else y`; list comprehensions (`[f(x) for x in items if c]`, nested in their
//! elements too); indexing and slices, attribute access on dicts (as xacro's YAML wrapper
//! allows); calls with positional and keyword arguments of `pi`, `e` and the math
//! functions (bare or as `math.NAME`), `abs`, `min`, `max`, `len`, `int`, `float`, `str`,
//! `bool`, `round`, `range`, `list`, `tuple`, `dict`, `zip`, `sorted`, `reversed`,
//! `enumerate`, `sum`, `any`, `all` (bare or as `python.NAME`), `load_yaml`, and
//! `xacro.load_yaml`, `xacro.abs_filename`, `xacro.dotify`, `xacro.tokenize`,
//! `xacro.arg` and xacro's message functions ([`MESSAGE_FUNCTIONS`]); the `str` methods
//! `split`, `strip`, `lstrip`, `rstrip`, `lower`, `upper`, `replace`, `startswith`,
//! `endswith` and `join`. A bare `load_yaml`, `abs_filename`, `dotify`, `sorted` or
//! `range` gets xacro's deprecation warning. An expression's own text is expanded
//! (`$(...)`, `${...}`) before it is evaluated, as xacro does.

use super::builtins::{builtin, call_builtin, deprecated_bare, dict, parameters};
use super::ops::{arithmetic, attribute, call_method, compare, slice, subscript};
use super::value::Value;
use lex::{Token, lex, top_level};

mod lex;

/// What an expression needs from its surroundings: the value of a name, and YAML files.
pub trait Context {
    /// The value of a property; `Err` with the message when it is undefined.
    fn lookup(&mut self, name: &str) -> Result<Value, String>;
    /// One of xacro's functions of a file named in the document: `load_yaml` (its
    /// contents) or `abs_filename` (its path, relative to the current file's folder).
    fn file(&mut self, function: &str, file: &str) -> Result<Value, String>;
    /// One of the [`SUBSTITUTION_FUNCTIONS`] (`arg`, `find`, `env`, `optenv`, `dirname`)
    /// called with `args`: `$(eval ...)` has them, `${...}` does not; or `xacro.arg`
    /// (an argument's text), which `${...}` has.
    fn substitution(&mut self, name: &str, args: &[Value]) -> Result<Value, String>;
    /// One of the [`MESSAGE_FUNCTIONS`]: `message`, `warning` and `error` print `text`
    /// (followed by where the expansion is when `location` is true), `print_location`
    /// prints where it is, `fatal` stops the expansion with `text` (as an `Err`).
    fn report(&mut self, function: &str, text: &str, location: bool) -> Result<(), String>;
}

/// xacro's message functions (`xacro.NAME(...)`); each but `fatal` expands to `''`.
pub const MESSAGE_FUNCTIONS: [&str; 5] = ["message", "warning", "error", "print_location", "fatal"];

/// The functions of `$(eval ...)`, as roslaunch's substitution arguments give them.
pub const SUBSTITUTION_FUNCTIONS: [&str; 5] = ["arg", "find", "env", "optenv", "dirname"];

/// Whether `name` is one of the names an expression sees when no property has it: the
/// constants (`pi`, `e`, `inf`, `nan`), the math functions, Python's built-ins and the
/// `math` and `xacro` modules. xacro warns when a property redefines one.
pub fn is_global(name: &str) -> bool {
    matches!(name, "pi" | "e" | "inf" | "nan") || builtin(name).is_some()
}

/// Evaluates `text`, an expression, in `ctx`.
pub fn evaluate(text: &str, ctx: &mut dyn Context) -> Result<Value, String> {
    let tokens = lex(text)?;
    let mut p = Parser {
        skip: 0,
        tokens: &tokens,
        at: 0,
        ctx,
        locals: Vec::new(),
    };
    let value = p.ternary()?;
    if p.at != tokens.len() {
        return Err(format!("unexpected {:?} in '{text}'", tokens[p.at]));
    }
    Ok(value)
}

/// A recursive-descent evaluator (Python's precedence), evaluating as it parses; both
/// sides of `and`, `or` and `if`/`else` are evaluated (descriptions have no side
/// effects).
struct Parser<'t, 'c> {
    tokens: &'t [Token],
    at: usize,
    ctx: &'c mut dyn Context,
    /// Above 0 while parsing a part that Python does not evaluate (the other side of a
    /// short-circuit `and` / `or`, the branch of a conditional not taken): its syntax is
    /// checked, its operations give `None` instead of being done.
    skip: u32,
    /// The names a comprehension binds, innermost last: seen before the context's.
    locals: Vec<(String, Value)>,
}

impl Parser<'_, '_> {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.at)
    }

    fn eat_op(&mut self, op: &str) -> bool {
        if matches!(self.peek(), Some(Token::Op(o)) if *o == op) {
            self.at += 1;
            true
        } else {
            false
        }
    }

    fn eat_name(&mut self, name: &str) -> bool {
        if matches!(self.peek(), Some(Token::Name(n)) if n == name) {
            self.at += 1;
            true
        } else {
            false
        }
    }

    fn expect(&mut self, op: &str) -> Result<(), String> {
        if self.eat_op(op) {
            Ok(())
        } else {
            Err(format!("expected '{op}'"))
        }
    }

    /// Parses with `part`, not evaluating what it parses (see [`Parser::skip`]).
    fn skipping(
        &mut self,
        part: impl FnOnce(&mut Self) -> Result<Value, String>,
    ) -> Result<(), String> {
        self.skip += 1;
        let parsed = part(self);
        self.skip -= 1;
        parsed.map(|_| ())
    }

    /// `operation`'s value, or `None` while skipping.
    fn apply(&self, operation: impl FnOnce() -> Result<Value, String>) -> Result<Value, String> {
        if self.skip > 0 {
            Ok(Value::None)
        } else {
            operation()
        }
    }

    /// `x if c else y`, evaluated as Python does: the condition first, then the branch it
    /// picks only (the value before `if` is parsed once unevaluated, to find the `if`).
    fn ternary(&mut self) -> Result<Value, String> {
        let start = self.at;
        self.skipping(Self::or)?;
        if !self.eat_name("if") {
            self.at = start;
            return self.or();
        }
        let condition = self.or()?;
        if !self.eat_name("else") {
            return Err("expected 'else' in a conditional expression".into());
        }
        if !condition.truthy() || self.skip > 0 {
            if self.skip > 0 {
                self.skipping(Self::ternary)?;
                return Ok(Value::None);
            }
            return self.ternary();
        }
        self.skipping(Self::ternary)?;
        let end = self.at;
        self.at = start;
        let value = self.or()?;
        self.at = end;
        Ok(value)
    }

    /// `a or b`: `b` is evaluated only when `a` is false.
    fn or(&mut self) -> Result<Value, String> {
        let mut value = self.and()?;
        while self.eat_name("or") {
            if value.truthy() {
                self.skipping(Self::and)?;
            } else {
                value = self.and()?;
            }
        }
        Ok(value)
    }

    /// `a and b`: `b` is evaluated only when `a` is true.
    fn and(&mut self) -> Result<Value, String> {
        let mut value = self.not()?;
        while self.eat_name("and") {
            if value.truthy() {
                value = self.not()?;
            } else {
                self.skipping(Self::not)?;
            }
        }
        Ok(value)
    }

    fn not(&mut self) -> Result<Value, String> {
        if self.eat_name("not") {
            return Ok(Value::Bool(!self.not()?.truthy()));
        }
        self.comparison()
    }

    fn comparison(&mut self) -> Result<Value, String> {
        let mut left = self.sum()?;
        let mut result = None;
        loop {
            let op = match self.peek() {
                Some(Token::Op(o)) if ["==", "!=", "<", "<=", ">", ">="].contains(o) => *o,
                Some(Token::Name(n)) if n == "in" => "in",
                Some(Token::Name(n)) if n == "not" => {
                    if matches!(self.tokens.get(self.at + 1), Some(Token::Name(m)) if m == "in") {
                        self.at += 1;
                        "not in"
                    } else {
                        break;
                    }
                }
                _ => break,
            };
            self.at += 1;
            let right = self.sum()?;
            let holds = self.skip == 0 && compare(&left, op, &right)?;
            result = Some(result.unwrap_or(true) && holds);
            left = right;
        }
        Ok(result.map_or(left, Value::Bool))
    }

    fn sum(&mut self) -> Result<Value, String> {
        let mut value = self.product()?;
        loop {
            if self.eat_op("+") {
                let r = self.product()?;
                value = self.apply(|| arithmetic(&value, "+", &r))?;
            } else if self.eat_op("-") {
                let r = self.product()?;
                value = self.apply(|| arithmetic(&value, "-", &r))?;
            } else {
                return Ok(value);
            }
        }
    }

    fn product(&mut self) -> Result<Value, String> {
        let mut value = self.unary()?;
        loop {
            let op = match self.peek() {
                Some(Token::Op(o)) if ["*", "/", "//", "%"].contains(o) => *o,
                _ => return Ok(value),
            };
            self.at += 1;
            let r = self.unary()?;
            value = self.apply(|| arithmetic(&value, op, &r))?;
        }
    }

    fn unary(&mut self) -> Result<Value, String> {
        if self.eat_op("-") {
            let v = self.unary()?;
            if self.skip > 0 {
                return Ok(Value::None);
            }
            return match v {
                Value::Int(i) => Ok(Value::Int(-i)),
                Value::Bool(b) => Ok(Value::Int(-i64::from(b))),
                Value::Float(x) => Ok(Value::Float(-x)),
                other => Err(format!(
                    "bad operand type for unary -: '{}'",
                    other.type_name()
                )),
            };
        }
        if self.eat_op("+") {
            return self.unary();
        }
        self.power()
    }

    fn power(&mut self) -> Result<Value, String> {
        let base = self.postfix()?;
        if self.eat_op("**") {
            let exponent = self.unary()?;
            return self.apply(|| arithmetic(&base, "**", &exponent));
        }
        Ok(base)
    }

    fn postfix(&mut self) -> Result<Value, String> {
        let mut value = self.atom()?;
        loop {
            if self.eat_op("[") {
                // An index, or a slice `[start:stop:step]` with any part left out.
                let part = |p: &mut Self, ends: &[&str]| -> Result<Option<Value>, String> {
                    match p.peek() {
                        Some(Token::Op(op)) if ends.contains(op) => Ok(None),
                        _ => p.ternary().map(Some),
                    }
                };
                let start = part(self, &[":"])?;
                if self.eat_op(":") {
                    let stop = part(self, &[":", "]"])?;
                    let step = if self.eat_op(":") {
                        part(self, &["]"])?
                    } else {
                        None
                    };
                    self.expect("]")?;
                    value = self.apply(|| slice(&value, [&start, &stop, &step]))?;
                    continue;
                }
                let index = start.ok_or("expected an index inside '[]'")?;
                self.expect("]")?;
                value = self.apply(|| subscript(&value, &index))?;
            } else if self.eat_op(".") {
                let Some(Token::Name(name)) = self.peek().cloned() else {
                    return Err("expected a name after '.'".into());
                };
                self.at += 1;
                value = self.apply(|| attribute(&value, &name))?;
            } else if self.eat_op("(") {
                let (args, keywords) = self.arguments()?;
                if self.skip == 0 {
                    value = self.call(&value, args, keywords)?;
                }
            } else {
                return Ok(value);
            }
        }
    }

    fn atom(&mut self) -> Result<Value, String> {
        let Some(token) = self.peek().cloned() else {
            return Err("the expression ends too soon".into());
        };
        self.at += 1;
        match token {
            Token::Number(v) => Ok(v),
            Token::Str(s) => {
                // Adjacent string literals join, as in Python.
                let mut s = s;
                while let Some(Token::Str(more)) = self.peek().cloned() {
                    self.at += 1;
                    s.push_str(&more);
                }
                Ok(Value::Str(s))
            }
            Token::FString(s) => self.f_string(&s).map(Value::Str),
            Token::Name(name) => match name.as_str() {
                "True" | "true" => Ok(Value::Bool(true)),
                "False" | "false" => Ok(Value::Bool(false)),
                "None" => Ok(Value::None),
                _ if self.skip > 0 => Ok(Value::None),
                // A property first, then Python's globals: a property named `pi` or `e`
                // shadows the constant, as in xacro.
                other if self.locals.iter().any(|(n, _)| n == other) => Ok(self
                    .locals
                    .iter()
                    .rev()
                    .find(|(n, _)| n == other)
                    .map(|(_, v)| v.clone())
                    .expect("a bound name")),
                other => match self.ctx.lookup(other) {
                    Ok(v) => Ok(v),
                    Err(undefined) => match other {
                        "pi" => Ok(Value::Float(std::f64::consts::PI)),
                        "e" => Ok(Value::Float(std::f64::consts::E)),
                        "inf" => Ok(Value::Float(f64::INFINITY)),
                        "nan" => Ok(Value::Float(f64::NAN)),
                        _ => {
                            if let Some(module) = deprecated_bare(other) {
                                // As xacro: still read, with a warning.
                                self.ctx.report(
                                    "warning",
                                    &format!("Using {other}() directly is deprecated. Use {module}.{other}() instead."),
                                    false,
                                )?;
                            }
                            builtin(other)
                                .or_else(|| {
                                    SUBSTITUTION_FUNCTIONS.iter().copied().find(|f| *f == other)
                                })
                                .map(Value::Builtin)
                                .ok_or(undefined)
                        }
                    },
                },
            },
            Token::Op("(") => {
                // A parenthesised expression, or a tuple: `()`, `(a,)`, `(a, b)`.
                if self.eat_op(")") {
                    return Ok(Value::Tuple(Vec::new()));
                }
                let first = self.ternary()?;
                if self.eat_op(")") {
                    return Ok(first);
                }
                let mut items = vec![first];
                while self.eat_op(",") {
                    if self.eat_op(")") {
                        return Ok(Value::Tuple(items));
                    }
                    items.push(self.ternary()?);
                }
                self.expect(")")?;
                Ok(Value::Tuple(items))
            }
            Token::Op("[") => {
                if let Some(for_at) = self.comprehension_for() {
                    return self.comprehension(for_at);
                }
                self.sequence("]").map(Value::List)
            }
            Token::Op("{") => {
                let mut entries = Vec::new();
                if !self.eat_op("}") {
                    loop {
                        let key = self.ternary()?.to_string();
                        self.expect(":")?;
                        entries.push((key, self.ternary()?));
                        if self.eat_op("}") {
                            break;
                        }
                        self.expect(",")?;
                    }
                }
                Ok(Value::Dict(entries))
            }
            Token::Op(op) => Err(format!("unexpected '{op}'")),
        }
    }

    /// Comma-separated values up to `close` (a trailing comma allowed, as Python allows
    /// it in lists and calls), just after the opening bracket.
    fn sequence(&mut self, close: &'static str) -> Result<Vec<Value>, String> {
        let mut items = Vec::new();
        while !self.eat_op(close) {
            items.push(self.ternary()?);
            if !self.eat_op(",") {
                self.expect(close)?;
                break;
            }
        }
        Ok(items)
    }

    /// An f-string's value: its text, with `{{` and `}}` as braces and each `{EXPR}` or
    /// `{EXPR:SPEC}` replaced by the expression's `str` (formatted by `SPEC` as `%` formats
    /// by `%SPEC`: `{x:.3f}`, `{n:03d}`).
    fn f_string(&mut self, text: &str) -> Result<String, String> {
        let mut out = String::new();
        let mut rest = text;
        while let Some(i) = rest.find(['{', '}']) {
            out.push_str(&rest[..i]);
            let (brace, after) = (&rest[i..i + 1], &rest[i + 1..]);
            if after.starts_with(brace) {
                out.push_str(brace);
                rest = &after[1..];
                continue;
            }
            if brace == "}" {
                return Err("f-string: single '}' is not allowed".into());
            }
            let end = top_level(after, '}').ok_or("f-string: expecting '}'")?;
            let field = &after[..end];
            let (expression, spec) = match top_level(field, ':') {
                Some(c) => (&field[..c], Some(&field[c + 1..])),
                None => (field, None),
            };
            let tokens = lex(expression)?;
            let mut inner = Parser {
                tokens: &tokens,
                at: 0,
                ctx: &mut *self.ctx,
                skip: self.skip,
                locals: self.locals.clone(),
            };
            let value = inner.ternary()?;
            if inner.at != tokens.len() {
                return Err(format!(
                    "f-string: unexpected {:?} in '{expression}'",
                    tokens[inner.at]
                ));
            }
            // While skipping, the field's syntax is checked, not its value formatted.
            out.push_str(&match spec {
                _ if self.skip > 0 => String::new(),
                None | Some("") => value.to_string(),
                Some(spec) => crate::format::percent(&format!("%{spec}"), &value)?,
            });
            rest = &after[end + 1..];
        }
        out.push_str(rest);
        Ok(out)
    }

    /// A call's arguments, just after its `(`: the positional ones, then the keyword ones
    /// (`name=value`), which come last, as Python requires.
    #[allow(clippy::type_complexity)]
    fn arguments(&mut self) -> Result<(Vec<Value>, Vec<(String, Value)>), String> {
        let (mut args, mut keywords) = (Vec::new(), Vec::<(String, Value)>::new());
        while !self.eat_op(")") {
            if let (Some(Token::Name(name)), Some(Token::Op("="))) =
                (self.tokens.get(self.at), self.tokens.get(self.at + 1))
            {
                let name = name.clone();
                self.at += 2;
                if keywords.iter().any(|(k, _)| *k == name) {
                    return Err(format!("keyword argument repeated: {name}"));
                }
                keywords.push((name, self.ternary()?));
            } else if keywords.is_empty() {
                args.push(self.ternary()?);
            } else {
                return Err("positional argument follows keyword argument".into());
            }
            if !self.eat_op(",") {
                self.expect(")")?;
                break;
            }
        }
        Ok((args, keywords))
    }

    /// Just after a `[`: where its `for` is, when the brackets hold a list comprehension
    /// (a `for` outside any inner brackets before the closing `]`).
    fn comprehension_for(&self) -> Option<usize> {
        let mut depth = 0usize;
        for (i, token) in self.tokens.iter().enumerate().skip(self.at) {
            match token {
                Token::Op("(" | "[" | "{") => depth += 1,
                Token::Op(")" | "]" | "}") if depth == 0 => return None,
                Token::Op(")" | "]" | "}") => depth -= 1,
                Token::Name(n) if n == "for" && depth == 0 => return Some(i),
                _ => {}
            }
        }
        None
    }

    /// `[element for name in iterable]`, with an optional `if condition`: the element
    /// (at `self.at`, up to the `for` at `for_at`) evaluated with `name` bound to each
    /// item the condition keeps. The iterable and the condition are Python's `or_test`s.
    fn comprehension(&mut self, for_at: usize) -> Result<Value, String> {
        let element = self.at;
        self.at = for_at + 1;
        let Some(Token::Name(name)) = self.peek().cloned() else {
            return Err("expected a name after 'for'".into());
        };
        self.at += 1;
        if !matches!(self.peek(), Some(Token::Name(n)) if n == "in") {
            return Err("expected 'in' in a comprehension".into());
        }
        self.at += 1;
        let iterable = self.or()?;
        let condition = match self.peek() {
            Some(Token::Name(n)) if n == "if" => Some(self.at + 1),
            _ => None,
        };
        // The end: after the condition, parsed once without evaluating it.
        if let Some(at) = condition {
            self.at = at;
            self.skip += 1;
            let parsed = self.or();
            self.skip -= 1;
            parsed?;
        }
        self.expect("]")?;
        let end = self.at;
        let items = if self.skip > 0 {
            Vec::new()
        } else {
            crate::builtins::items("for", &iterable)?
        };
        let mut out = Vec::new();
        for item in items {
            self.locals.push((name.clone(), item));
            let keep = match condition {
                Some(at) => {
                    self.at = at;
                    self.or().map(|c| c.truthy())
                }
                None => Ok(true),
            };
            let value = keep.and_then(|keep| {
                self.at = element;
                let value = self.ternary()?;
                Ok(keep.then_some(value))
            });
            self.locals.pop();
            out.extend(value?);
        }
        if out.is_empty() {
            // Check the element's syntax even where nothing was evaluated.
            self.at = element;
            self.skip += 1;
            let parsed = self.ternary();
            self.skip -= 1;
            parsed?;
        }
        self.at = end;
        Ok(Value::List(out))
    }

    fn call(
        &mut self,
        function: &Value,
        args: Vec<Value>,
        keywords: Vec<(String, Value)>,
    ) -> Result<Value, String> {
        if let Value::Method(receiver, name) = function {
            let args = bind(name, args, keywords)?;
            return call_method(receiver, name, &args);
        }
        let Value::Builtin(name) = function else {
            return Err(format!("'{}' object is not callable", function.type_name()));
        };
        if *name == "dict" {
            return dict(args, keywords);
        }
        if MESSAGE_FUNCTIONS.contains(name) {
            // Python's print: the arguments' str, joined by spaces.
            let mut location = matches!(*name, "warning" | "error" | "print_location");
            for (k, v) in keywords {
                match k.as_str() {
                    "print_location" => location = v.truthy(),
                    "file" => {}
                    _ => return Err(format!("{name}() got an unexpected keyword argument '{k}'")),
                }
            }
            let text: Vec<String> = args.iter().map(Value::to_string).collect();
            self.ctx.report(name, &text.join(" "), location)?;
            return Ok(Value::Str(String::new()));
        }
        let args = bind(name, args, keywords)?;
        if SUBSTITUTION_FUNCTIONS.contains(name) || *name == "xacro.arg" {
            return self.ctx.substitution(name, &args);
        }
        if matches!(*name, "load_yaml" | "abs_filename") {
            let [Value::Str(file)] = args.as_slice() else {
                return Err(format!("{name} takes one file name"));
            };
            return self.ctx.file(name, file);
        }
        call_builtin(name, &args)
    }
}

/// `args` with `keywords` put in the places that `name`'s parameters give them, as
/// Python binds them; a function without named parameters here takes none.
fn bind(
    name: &str,
    mut args: Vec<Value>,
    keywords: Vec<(String, Value)>,
) -> Result<Vec<Value>, String> {
    if keywords.is_empty() {
        return Ok(args);
    }
    let names = parameters(name);
    let mut placed: Vec<Option<Value>> = args.drain(..).map(Some).collect();
    for (k, v) in keywords {
        let Some(i) = names.iter().position(|n| *n == k) else {
            return Err(if names.is_empty() {
                format!("{name}() takes no keyword arguments")
            } else {
                format!(
                    "{name}() got an unexpected keyword argument '{k}' (it takes {})",
                    names.join(", ")
                )
            });
        };
        if placed.len() <= i {
            placed.resize(i + 1, None);
        }
        if placed[i].is_some() {
            return Err(format!("{name}() got multiple values for argument '{k}'"));
        }
        placed[i] = Some(v);
    }
    placed
        .into_iter()
        .enumerate()
        .map(|(i, v)| v.ok_or_else(|| format!("{name}() is missing its argument '{}'", names[i])))
        .collect()
}

#[cfg(test)]
mod tests;
