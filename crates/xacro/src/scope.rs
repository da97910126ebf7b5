//! How expressions and substitutions see the expansion: `${...}` sees properties (and
//! YAML files relative to the current file), `$(eval ...)` sees arguments and the
//! substitution functions, as roslaunch's eval does; the `$(...)` substitutions.

use super::reading::nearest_of;
use super::value::Value;
use super::{Expander, XacroError, expr, from_yaml};
use crate::yaml;
use std::path::Path;

impl Expander<'_> {
    pub(super) fn evaluate(&mut self, expression: &str) -> Result<Value, XacroError> {
        let mut ctx = Scope {
            x: self,
            failure: None,
        };
        let result = expr::evaluate(expression, &mut ctx);
        if let Some(e) = ctx.failure {
            return Err(e);
        }
        result.map_err(|m| self.error(format!("in ${{{expression}}}: {m}")))
    }

    /// A `$(...)` substitution.
    pub(super) fn substitute(&mut self, inner: &str) -> Result<String, XacroError> {
        let inner = self.eval_text(inner)?.to_string();
        let (command, rest) = inner
            .trim()
            .split_once(char::is_whitespace)
            .unwrap_or((inner.trim(), ""));
        let rest = rest.trim();
        match command {
            "" => Err(self.error(format!(
                "Empty substitution arg: $({inner}) names no substitution (arg, find, env, optenv, dirname, cwd or eval)"
            ))),
            "arg" => self.args.get(rest).cloned().ok_or_else(|| {
                let hint = nearest_of(rest, self.args.keys().map(String::as_str))
                    .map(|n| format!(" (the nearest defined argument is '{n}')"))
                    .unwrap_or_default();
                self.error(format!(
                    "undefined argument '{rest}'{hint}: give it as {rest}:=VALUE (--xacro-arg), or declare it with <xacro:arg name=\"{rest}\" default=\"...\"/>"
                ))
            }),
            "find" => crate::packages::package_folder(rest, self.package_paths)
                .map(|p| p.canonicalize().unwrap_or(p).display().to_string())
                .ok_or_else(|| {
                    self.error(format!(
                        "$(find {rest}): package '{rest}' not found; give the folder that holds it with --package-path DIR or add it to ROS_PACKAGE_PATH"
                    ))
                }),
            "env" => std::env::var(rest)
                .map_err(|_| self.error(format!("$(env {rest}): the environment variable is not set"))),
            "optenv" => {
                let (var, default) = rest.split_once(char::is_whitespace).unwrap_or((rest, ""));
                Ok(std::env::var(var).unwrap_or_else(|_| default.trim().to_string()))
            }
            "cwd" => std::env::current_dir()
                .map(|d| d.display().to_string())
                .map_err(|e| self.error(format!("$(cwd): {e}"))),
            "dirname" => Ok(self
                .current_file()
                .parent()
                .map(|d| d.display().to_string())
                .unwrap_or_default()),
            "eval" => {
                if rest.contains("__") {
                    return Err(self.error(format!(
                        "$(eval {rest}): double underscores are not allowed in $(eval ...)"
                    )));
                }
                let mut ctx = EvalScope { x: self };
                let result = expr::evaluate(rest, &mut ctx);
                result
                    .map(|v| v.to_string())
                    .map_err(|m| self.error(format!("in $(eval {rest}): {m}")))
            }
            other => Err(self.error(format!(
                "$({other} ...) is not a substitution xacro reads here: use arg, find, env, optenv, dirname, cwd or eval"
            ))),
        }
    }
}

/// An expression's view of the expansion: properties (then arguments, for `$(eval)`),
/// and YAML files relative to the current file.
struct Scope<'a, 'p> {
    x: &'a mut Expander<'p>,
    failure: Option<XacroError>,
}

impl expr::Context for Scope<'_, '_> {
    fn lookup(&mut self, name: &str) -> Result<Value, String> {
        match self.x.lookup_property(name) {
            Some(Ok(v)) => Ok(v),
            Some(Err(e)) => {
                let message = e.message.clone();
                self.failure.get_or_insert(e);
                Err(message)
            }
            None => match self.x.args.get(name) {
                Some(a) if !self.x.calls.is_empty() || self.x.frames.len() > 1 => Err(format!(
                    "undefined property '{name}' (an argument of that name is $(arg {name}), '{a}')"
                )),
                _ => Err(format!(
                    "undefined property '{name}'{}",
                    self.x.nearest(name)
                )),
            },
        }
    }

    fn substitution(&mut self, name: &str, args: &[Value]) -> Result<Value, String> {
        match (name, args) {
            ("xacro.arg", [Value::Str(arg)]) => self
                .x
                .substitute(&format!("arg {arg}"))
                .map(Value::Str)
                .map_err(|e| e.message),
            ("xacro.arg", _) => Err("xacro.arg() takes one argument name".into()),
            _ => Err(format!(
                "{name}() is a function of $(eval ...); in ${{...}} write $({name} ...) instead"
            )),
        }
    }

    fn report(&mut self, function: &str, text: &str, location: bool) -> Result<(), String> {
        if function == "fatal" {
            return Err(text.to_string());
        }
        self.x.report(function, text, location);
        Ok(())
    }

    fn file(&mut self, function: &str, file: &str) -> Result<Value, String> {
        let current = self.x.current_file();
        let path = current.parent().unwrap_or(Path::new(".")).join(file);
        if function == "abs_filename" {
            // As xacro's abs_filename_spec: the current file's folder before a relative
            // name (an absolute one is kept, as `join` keeps it).
            return Ok(Value::Str(path.display().to_string()));
        }
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("load_yaml: cannot read {}: {e}", path.display()))?;
        let y = yaml::parse(&text).map_err(|e| format!("load_yaml: {}: {e}", path.display()))?;
        Ok(from_yaml(&y.value))
    }
}

/// `$(eval ...)`'s view, as roslaunch's: a name is an argument (its text), and the
/// substitutions are functions (`arg(NAME)` typed as roslaunch types it, `find(PKG)`,
/// `env(NAME)`, `optenv(NAME, DEFAULT)`, `dirname()`); properties are not seen.
struct EvalScope<'a, 'p> {
    x: &'a mut Expander<'p>,
}

impl expr::Context for EvalScope<'_, '_> {
    fn lookup(&mut self, name: &str) -> Result<Value, String> {
        self.x
            .args
            .get(name)
            .map(|a| Value::Str(a.clone()))
            .ok_or_else(|| {
                format!("name '{name}' is not defined (in $(eval ...), names are arguments)")
            })
    }

    fn file(&mut self, function: &str, _file: &str) -> Result<Value, String> {
        Err(format!("{function} is not available in $(eval ...)"))
    }

    fn report(&mut self, function: &str, _text: &str, _location: bool) -> Result<(), String> {
        Err(format!("xacro.{function} is not available in $(eval ...)"))
    }

    fn substitution(&mut self, name: &str, args: &[Value]) -> Result<Value, String> {
        let text = |i: usize| -> Result<String, String> {
            match args.get(i) {
                Some(Value::Str(s)) => Ok(s.clone()),
                Some(other) => Ok(other.to_string()),
                None => Err(format!("{name}() needs argument {}", i + 1)),
            }
        };
        let substituted = match name {
            "dirname" => self.x.substitute("dirname"),
            "optenv" => self.x.substitute(&format!(
                "optenv {} {}",
                text(0)?,
                args.get(1).map(|v| v.to_string()).unwrap_or_default()
            )),
            _ => self.x.substitute(&format!("{name} {}", text(0)?)),
        }
        .map_err(|e| e.message)?;
        Ok(if name == "arg" {
            auto_value(&substituted)
        } else {
            Value::Str(substituted)
        })
    }
}

/// An argument's text typed as roslaunch's `convert_value(..., 'auto')` types it: a float
/// when it has a `.` and reads as one, else an int when it reads as one, then `true` or
/// `false` in any case as a bool, else the text.
fn auto_value(text: &str) -> Value {
    let parsed = if text.contains('.') {
        text.trim().parse::<f64>().ok().map(Value::Float)
    } else {
        text.trim().parse::<i64>().ok().map(Value::Int)
    };
    parsed.unwrap_or_else(|| match text.to_lowercase().as_str() {
        "true" => Value::Bool(true),
        "false" => Value::Bool(false),
        _ => Value::Str(text.to_string()),
    })
}
