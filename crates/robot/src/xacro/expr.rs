//! xacro's `${...}` expressions: the Python subset that robot descriptions use, with
//! Python's meaning. Numbers (int and float kept apart, as Python does), strings, `True`,
//! `False`, `None`, lists, dicts; `+ - * / // % **`, comparisons, `and`, `or`, `not`,
//! `in`, `x if c else y`; indexing, attribute access on dicts (as xacro's YAML wrapper
//! allows), calls of `pi`, `e` and the math functions (bare or as `math.NAME`), `abs`,
//! `min`, `max`, `len`, `int`, `float`, `str`, `bool`, `round`, `load_yaml` and
//! `xacro.load_yaml`; the `str` methods `split`, `strip`, `lstrip`, `rstrip`, `lower`,
//! `upper`, `replace`, `startswith`, `endswith` and `join`. An expression's own text is
//! expanded (`$(...)`, `${...}`) before it is evaluated, as xacro does.

use super::ops::{
    arithmetic, attribute, builtin, call_builtin, call_method, compare, slice, subscript,
};
use super::value::Value;

/// What an expression needs from its surroundings: the value of a name, and YAML files.
pub trait Context {
    /// The value of a property; `Err` with the message when it is undefined.
    fn lookup(&mut self, name: &str) -> Result<Value, String>;
    /// One of xacro's functions of a file named in the document: `load_yaml` (its
    /// contents) or `abs_filename` (its path, relative to the current file's folder).
    fn file(&mut self, function: &str, file: &str) -> Result<Value, String>;
    /// One of the [`SUBSTITUTION_FUNCTIONS`] (`arg`, `find`, `env`, `optenv`, `dirname`)
    /// called with `args`: `$(eval ...)` has them, `${...}` does not.
    fn substitution(&mut self, name: &str, args: &[Value]) -> Result<Value, String>;
}

/// The functions of `$(eval ...)`, as roslaunch's substitution arguments give them.
pub const SUBSTITUTION_FUNCTIONS: [&str; 5] = ["arg", "find", "env", "optenv", "dirname"];

#[derive(Clone, Debug, PartialEq)]
enum Token {
    Number(Value),
    Str(String),
    Name(String),
    Op(&'static str),
}

const OPERATORS: &[&str] = &[
    "**", "//", "==", "!=", "<=", ">=", "+", "-", "*", "/", "%", "<", ">", "(", ")", "[", "]", ",",
    ".", ":", "{", "}",
];

fn lex(text: &str) -> Result<Vec<Token>, String> {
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
            let mut s = String::new();
            i += 1;
            loop {
                match chars.get(i) {
                    None => return Err("a string without its closing quote".into()),
                    Some(&q) if q == c => break,
                    Some('\\') => {
                        s.push(*chars.get(i + 1).unwrap_or(&'\\'));
                        i += 2;
                    }
                    Some(&ch) => {
                        s.push(ch);
                        i += 1;
                    }
                }
            }
            i += 1;
            out.push(Token::Str(s));
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push(Token::Name(chars[start..i].iter().collect()));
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

/// Evaluates `text`, an expression, in `ctx`.
pub fn evaluate(text: &str, ctx: &mut dyn Context) -> Result<Value, String> {
    let tokens = lex(text)?;
    let mut p = Parser {
        skip: 0,
        tokens: &tokens,
        at: 0,
        ctx,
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
                let mut args = Vec::new();
                if !self.eat_op(")") {
                    loop {
                        args.push(self.ternary()?);
                        if self.eat_op(")") {
                            break;
                        }
                        self.expect(",")?;
                    }
                }
                if self.skip == 0 {
                    value = self.call(&value, &args)?;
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
            Token::Name(name) => match name.as_str() {
                "True" | "true" => Ok(Value::Bool(true)),
                "False" | "false" => Ok(Value::Bool(false)),
                "None" => Ok(Value::None),
                _ if self.skip > 0 => Ok(Value::None),
                // A property first, then Python's globals: a property named `pi` or `e`
                // shadows the constant, as in xacro.
                other => match self.ctx.lookup(other) {
                    Ok(v) => Ok(v),
                    Err(undefined) => match other {
                        "pi" => Ok(Value::Float(std::f64::consts::PI)),
                        "e" => Ok(Value::Float(std::f64::consts::E)),
                        "inf" => Ok(Value::Float(f64::INFINITY)),
                        "nan" => Ok(Value::Float(f64::NAN)),
                        _ => builtin(other)
                            .or_else(|| {
                                SUBSTITUTION_FUNCTIONS.iter().copied().find(|f| *f == other)
                            })
                            .map(Value::Builtin)
                            .ok_or(undefined),
                    },
                },
            },
            Token::Op("(") => {
                let v = self.ternary()?;
                self.expect(")")?;
                Ok(v)
            }
            Token::Op("[") => {
                let mut items = Vec::new();
                if !self.eat_op("]") {
                    loop {
                        items.push(self.ternary()?);
                        if self.eat_op("]") {
                            break;
                        }
                        self.expect(",")?;
                        if self.eat_op("]") {
                            break;
                        }
                    }
                }
                Ok(Value::List(items))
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

    fn call(&mut self, function: &Value, args: &[Value]) -> Result<Value, String> {
        if let Value::Method(receiver, name) = function {
            return call_method(receiver, name, args);
        }
        let Value::Builtin(name) = function else {
            return Err(format!("'{}' object is not callable", function.type_name()));
        };
        if SUBSTITUTION_FUNCTIONS.contains(name) {
            return self.ctx.substitution(name, args);
        }
        if matches!(*name, "load_yaml" | "abs_filename") {
            let [Value::Str(file)] = args else {
                return Err(format!("{name} takes one file name"));
            };
            return self.ctx.file(name, file);
        }
        call_builtin(name, args)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Names(Vec<(&'static str, Value)>);

    impl Context for Names {
        fn lookup(&mut self, name: &str) -> Result<Value, String> {
            self.0
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| v.clone())
                .ok_or_else(|| format!("undefined '{name}'"))
        }
        fn file(&mut self, _: &str, _: &str) -> Result<Value, String> {
            Err("no files".into())
        }
        fn substitution(&mut self, name: &str, _: &[Value]) -> Result<Value, String> {
            Err(format!("no {name}()"))
        }
    }

    fn eval(text: &str) -> Value {
        let mut names = Names(vec![
            ("a", Value::Int(3)),
            (
                "d",
                Value::Dict(vec![(
                    "k".into(),
                    Value::List(vec![Value::Int(1), Value::Float(2.5)]),
                )]),
            ),
            ("s", Value::Str("arm".into())),
        ]);
        evaluate(text, &mut names).unwrap_or_else(|e| panic!("{text}: {e}"))
    }

    #[test]
    fn expressions_mean_what_python_computes() {
        // Values checked by hand with Python 3.
        for (text, expected) in [
            ("1 + 2 * 3", "7"),
            ("7 / 2", "3.5"),
            ("7 // 2", "3"),
            ("-7 // 2", "-4"),
            ("-7 % 3", "2"),
            ("2 ** 10", "1024"),
            ("2 ** -1", "0.5"),
            ("pi / 2", "1.5707963267948966"),
            ("-pi", "-3.141592653589793"),
            ("math.cos(0)", "1.0"),
            ("sqrt(16) + fabs(-1)", "5.0"),
            ("atan2(1, 1) * 4", "3.141592653589793"),
            ("radians(180)", "3.141592653589793"),
            ("1e-05 * 1", "1e-05"),
            ("1.5e16", "1.5e+16"),
            ("0.1 + 0.2", "0.30000000000000004"),
            ("a > 2 and a < 4", "True"),
            ("not a == 3", "False"),
            ("1 < a <= 3", "True"),
            ("'x' if a == 3 else 'y'", "x"),
            ("s + '_link'", "arm_link"),
            ("d['k'][1]", "2.5"),
            ("d.k[-1]", "2.5"),
            ("len(d['k'])", "2"),
            ("[1, 2] + [3]", "[1, 2, 3]"),
            ("{'a': 1}", "{'a': 1}"),
            ("'k' in d", "True"),
            ("int('4') + float('0.5')", "4.5"),
            ("round(2.5)", "2"),
            ("max(1, 2.5, -1)", "2.5"),
            ("str(0.5)", "0.5"),
            ("True + 1", "2"),
            ("0 or 'default'", "default"),
            ("floor(-1.5)", "-2"),
            // Python 3 with range and zip made lists (printed directly, Python shows a
            // range and tuples).
            ("range(3)", "[0, 1, 2]"),
            ("range(1, 7, 2)", "[1, 3, 5]"),
            ("range(5, 0, -2)", "[5, 3, 1]"),
            ("range(0)", "[]"),
            ("list('ab')", "['a', 'b']"),
            ("zip([1, 2, 3], ['a', 'b'])", "[[1, 'a'], [2, 'b']]"),
            ("sorted([3, 1.5, 2])", "[1.5, 2, 3]"),
            ("sorted(['b', 'a'])", "['a', 'b']"),
            ("sum([1, 2, 3.5])", "6.5"),
            ("sum(range(4))", "6"),
            ("any([0, '', 1])", "True"),
            ("all([1, 'x'])", "True"),
            ("all([])", "True"),
            ("len(range(10))", "10"),
            ("list({'a': 1, 'b': 2})", "['a', 'b']"),
            ("max(range(4))", "3"),
            ("[1, 2, 3, 4][1:3]", "[2, 3]"),
            ("[1, 2, 3, 4][::-1]", "[4, 3, 2, 1]"),
            ("[1, 2, 3, 4][-2:]", "[3, 4]"),
            ("'abcdef'[1:5:2]", "bd"),
            ("'abcdef'[:-1]", "abcde"),
            ("[1, 2, 3][5:]", "[]"),
            ("[1, 2, 3][::2]", "[1, 3]"),
            ("'abc'[::-2]", "ca"),
            ("[1, 2, 3, 4][3:0:-1]", "[4, 3, 2]"),
            ("[1,2,3][-10:2]", "[1, 2]"),
        ] {
            assert_eq!(eval(text).to_string(), expected, "{text}");
        }
    }

    #[test]
    fn bad_expressions_say_what_is_wrong() {
        let mut names = Names(Vec::new());
        for (text, fragment) in [
            ("b + 1", "undefined 'b'"),
            ("1 +", "ends too soon"),
            ("1 / 0", "division by zero"),
            ("'a' - 1", "unsupported operand"),
            ("(1", "expected ')'"),
            ("1 $ 2", "'$' is not part"),
            ("sin(1, 2)", "takes 1 argument"),
            ("range(1.5)", "cannot be interpreted as an integer"),
            ("range(1, 2, 0)", "must not be zero"),
            ("sorted([1, 'a'])", "'<'"),
            ("list(3)", "not iterable"),
            ("[1, 2][::0]", "cannot be zero"),
            ("[1, 2][0.5:]", "must be integers"),
        ] {
            let e = evaluate(text, &mut names).unwrap_err();
            assert!(e.contains(fragment), "{text}: {e}");
        }
    }
}
