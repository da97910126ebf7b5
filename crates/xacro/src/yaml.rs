//! The YAML that robot descriptions and ROS configuration carry (xacro's `load_yaml`,
//! `joint_limits.yaml`, MoveIt's PlanningScene and MotionPlanRequest files), read by the
//! maintained `yaml-rust2` parser into a tree where every value keeps its line, for
//! messages. What the parser gives is taken as PyYAML's `safe_load` (which xacro uses)
//! takes it: anchors and aliases, merge keys (`<<`), block scalars (`|`, `>`), multi-line
//! and escaped scalars; a repeated key keeps its last value; one document only. Plain
//! scalars are resolved as YAML 1.1 resolves them (numbers as Rust reads them), and the
//! unit tags xacro's loader adds are read: `!radians`, `!degrees` (times pi/180),
//! `!meters`, `!millimeters`, `!foot` and `!inches` (to metres), each an expression of
//! numbers, `pi` and the math functions, as xacro evaluates them (`!degrees 2*90`). Written by hand only here: the tree with lines and the resolution,
//! which no YAML crate does as PyYAML does.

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

/// Parses a YAML text of one document (none: null), as xacro's `load_yaml` (PyYAML's
/// `safe_load`) reads it: anchors and aliases, merge keys (`<<`), block and flow
/// collections, block scalars, quoted and multi-line scalars; a repeated key keeps its
/// last value, at its first place. More than one document is an error, as in PyYAML.
pub fn parse(text: &str) -> Result<Yaml, YamlError> {
    let mut parser = yaml_rust2::parser::Parser::new_from_str(text);
    let mut builder = Builder::default();
    loop {
        let (event, mark) = parser.next_token().map_err(|e| YamlError {
            line: line_of(e.marker()),
            message: e.info().to_string(),
        })?;
        if builder.take(event, line_of(&mark))? {
            break;
        }
    }
    Ok(builder.document.unwrap_or(Yaml {
        value: YamlValue::Null,
        line: 1,
    }))
}

/// A marker's 1-based line.
fn line_of(mark: &yaml_rust2::scanner::Marker) -> u32 {
    u32::try_from(mark.line().max(1)).unwrap_or(u32::MAX)
}

/// A collection being read: its entries so far, and for a mapping the key waiting for
/// its value.
enum Open {
    List {
        items: Vec<Yaml>,
        line: u32,
        anchor: usize,
        tag: Option<String>,
    },
    Map {
        entries: Vec<(String, Yaml)>,
        key: Option<(String, u32)>,
        /// What `<<` merge keys bring: taken where the mapping has no entry of its own.
        merged: Vec<(String, Yaml)>,
        line: u32,
        anchor: usize,
        tag: Option<String>,
    },
}

/// The tree built from the parser's events.
#[derive(Default)]
struct Builder {
    open: Vec<Open>,
    anchors: std::collections::HashMap<usize, Yaml>,
    document: Option<Yaml>,
    documents: usize,
}

impl Builder {
    /// Takes one event; true at the end of the stream.
    fn take(&mut self, event: yaml_rust2::Event, line: u32) -> Result<bool, YamlError> {
        use yaml_rust2::Event;
        let err = |message: String| YamlError { line, message };
        match event {
            Event::StreamEnd => return Ok(true),
            Event::DocumentStart => {
                self.documents += 1;
                if self.documents > 1 {
                    return Err(err(
                        "a second document ('---'): the file must hold one, as xacro's \
                         load_yaml reads it"
                            .into(),
                    ));
                }
            }
            Event::Alias(id) => {
                let value = self.anchors.get(&id).cloned().ok_or_else(|| {
                    err("an alias ('*') of an anchor not defined before it".into())
                })?;
                self.add(Yaml { line, ..value })?;
            }
            Event::Scalar(text, style, anchor, tag) => {
                let quoted = style != yaml_rust2::scanner::TScalarStyle::Plain;
                let value = scalar(text, quoted, tag.map(tag_name).as_deref(), line)?;
                self.finish(Yaml { value, line }, anchor)?;
            }
            Event::SequenceStart(anchor, tag) => self.open.push(Open::List {
                items: Vec::new(),
                line,
                anchor,
                tag: tag.map(tag_name),
            }),
            Event::MappingStart(anchor, tag) => self.open.push(Open::Map {
                entries: Vec::new(),
                key: None,
                merged: Vec::new(),
                line,
                anchor,
                tag: tag.map(tag_name),
            }),
            Event::SequenceEnd | Event::MappingEnd => {
                let (value, line, anchor, tag) = match self.open.pop() {
                    Some(Open::List {
                        items,
                        line,
                        anchor,
                        tag,
                    }) => (YamlValue::List(items), line, anchor, tag),
                    Some(Open::Map {
                        mut entries,
                        merged,
                        line,
                        anchor,
                        tag,
                        ..
                    }) => {
                        for (k, v) in merged {
                            if !entries.iter().any(|(e, _)| *e == k) {
                                entries.push((k, v));
                            }
                        }
                        (YamlValue::Map(entries), line, anchor, tag)
                    }
                    None => return Err(err("the end of a collection never opened".into())),
                };
                let value = collection(value, tag.as_deref(), line)?;
                self.finish(Yaml { value, line }, anchor)?;
            }
            Event::Nothing | Event::StreamStart | Event::DocumentEnd => {}
        }
        Ok(false)
    }

    /// Records a finished node under its anchor (0: none) and adds it to its parent.
    fn finish(&mut self, node: Yaml, anchor: usize) -> Result<(), YamlError> {
        if anchor != 0 {
            self.anchors.insert(anchor, node.clone());
        }
        self.add(node)
    }

    /// Adds a finished node to the open collection (as a mapping's key or value), or as
    /// the document.
    fn add(&mut self, node: Yaml) -> Result<(), YamlError> {
        let line = node.line;
        match self.open.last_mut() {
            None => self.document = Some(node),
            Some(Open::List { items, .. }) => items.push(node),
            Some(Open::Map {
                entries,
                key,
                merged,
                ..
            }) => match key.take() {
                None => {
                    let name = match &node.value {
                        YamlValue::List(_) | YamlValue::Map(_) => {
                            return Err(YamlError {
                                line,
                                message: "a collection as a mapping key: keys are read as \
                                          text"
                                    .into(),
                            });
                        }
                        other => scalar_text(other),
                    };
                    *key = Some((name, line));
                }
                Some((name, key_line)) if name == "<<" => {
                    merge(merged, node, key_line)?;
                }
                Some((name, _)) => {
                    // As PyYAML: a repeated key keeps its first place and its last value.
                    match entries.iter_mut().find(|(k, _)| *k == name) {
                        Some((_, value)) => *value = node,
                        None => entries.push((name, node)),
                    }
                }
            },
        }
        Ok(())
    }
}

/// Adds what a merge key's value brings to `merged`: a mapping's entries, or those of each
/// mapping of a list, the earlier ones first; a key already brought stays.
fn merge(merged: &mut Vec<(String, Yaml)>, node: Yaml, line: u32) -> Result<(), YamlError> {
    let maps = match node.value {
        YamlValue::Map(entries) => vec![entries],
        YamlValue::List(items) => items
            .into_iter()
            .map(|item| match item.value {
                YamlValue::Map(entries) => Ok(entries),
                _ => Err(()),
            })
            .collect::<Result<Vec<_>, ()>>()
            .map_err(|()| YamlError {
                line,
                message: "a merge key ('<<') takes a mapping or a list of mappings".into(),
            })?,
        _ => {
            return Err(YamlError {
                line,
                message: "a merge key ('<<') takes a mapping or a list of mappings".into(),
            });
        }
    };
    for entries in maps {
        for (k, v) in entries {
            if !merged.iter().any(|(m, _)| *m == k) {
                merged.push((k, v));
            }
        }
    }
    Ok(())
}

/// A tag as written: `!!str` for the core schema's (`tag:yaml.org,2002:str`), `!degrees`
/// for a local one.
fn tag_name(tag: yaml_rust2::parser::Tag) -> String {
    match tag.handle.as_str() {
        "tag:yaml.org,2002:" => format!("!!{}", tag.suffix),
        handle => format!("{handle}{}", tag.suffix),
    }
}

/// A scalar's value from its text: plain scalars resolved ([`plain`]), quoted ones text;
/// under a tag, the core schema's tags as PyYAML reads them and xacro's `!degrees` (the
/// number times pi/180) and `!radians` on a number. Any other tag is an error.
fn scalar(
    text: String,
    quoted: bool,
    tag: Option<&str>,
    line: u32,
) -> Result<YamlValue, YamlError> {
    let err = |message: String| YamlError { line, message };
    let resolved = || {
        if quoted {
            YamlValue::Str(text.clone())
        } else {
            plain(&text)
        }
    };
    let wrong = |what: &str| err(format!("'{text}' is not {what}"));
    Ok(match tag {
        None => resolved(),
        Some("!!str") => YamlValue::Str(text),
        Some("!!int") => match plain(&text) {
            YamlValue::Int(i) => YamlValue::Int(i),
            _ => return Err(wrong("an integer (!!int)")),
        },
        Some("!!float") => match plain(&text) {
            YamlValue::Int(i) => YamlValue::Float(i as f64),
            YamlValue::Float(x) => YamlValue::Float(x),
            _ => return Err(wrong("a number (!!float)")),
        },
        Some("!!bool") => match plain(&text) {
            YamlValue::Bool(b) => YamlValue::Bool(b),
            _ => return Err(wrong("a boolean (!!bool)")),
        },
        Some("!!null") => match plain(&text) {
            YamlValue::Null => YamlValue::Null,
            _ => return Err(wrong("null (!!null)")),
        },
        Some(t) if let Some(factor) = unit_factor(t) => {
            // As xacro's constructors: an expression of the global names (`pi`, the math
            // functions), its value as a float times the unit's factor.
            let x = crate::expr::evaluate(&text, &mut GlobalsOnly)
                .ok()
                .and_then(|v| match v {
                    crate::value::Value::Int(i) => Some(i as f64),
                    crate::value::Value::Float(x) => Some(x),
                    _ => None,
                })
                .ok_or_else(|| {
                    err(format!(
                        "{t} takes a number or an expression of numbers, pi and the math functions, got '{text}'"
                    ))
                })?;
            YamlValue::Float(x * factor)
        }
        Some(other) => return Err(unread_tag(other, line)),
    })
}

/// The factor of one of xacro's unit tags (to radians, or to metres), as xacro's
/// `ConstructUnits` gives it.
fn unit_factor(tag: &str) -> Option<f64> {
    Some(match tag {
        "!radians" | "!meters" => 1.0,
        "!degrees" => std::f64::consts::PI / 180.0,
        "!millimeters" => 0.001,
        "!foot" => 0.3048,
        "!inches" => 0.0254,
        _ => return None,
    })
}

/// What a unit tag's expression sees: the global names, no property.
struct GlobalsOnly;

impl crate::expr::Context for GlobalsOnly {
    fn lookup(&mut self, name: &str) -> Result<crate::value::Value, String> {
        Err(format!("name '{name}' is not defined"))
    }
    fn file(&mut self, function: &str, _: &str) -> Result<crate::value::Value, String> {
        Err(format!("{function} is not available here"))
    }
    fn substitution(
        &mut self,
        name: &str,
        _: &[crate::value::Value],
    ) -> Result<crate::value::Value, String> {
        Err(format!("{name}() is not available here"))
    }
    fn report(&mut self, function: &str, _: &str, _: bool) -> Result<(), String> {
        Err(format!("{function}() is not available here"))
    }
}

/// A collection under its tag: none, `!!map` or `!!seq`; any other is an error.
fn collection(value: YamlValue, tag: Option<&str>, line: u32) -> Result<YamlValue, YamlError> {
    match tag {
        None | Some("!!map" | "!!seq" | "!!omap") => Ok(value),
        Some(other) => Err(unread_tag(other, line)),
    }
}

fn unread_tag(tag: &str, line: u32) -> YamlError {
    YamlError {
        line,
        message: format!(
            "the tag {tag} is not read (the core schema's and xacro's unit tags !radians, \
             !degrees, !meters, !millimeters, !foot and !inches are)"
        ),
    }
}

/// A plain scalar's value, resolved as PyYAML's `safe_load` resolves it (YAML 1.1, which
/// xacro reads), but for numbers: null (`~`, `null`, nothing), a boolean (`true`,
/// `false`, `yes`, `no`, `on`, `off`, in lower, title or upper case), a number (as Rust
/// reads it: `1e3` too, which PyYAML leaves text but ROS's C++ readers take as a number),
/// `.inf` and `.nan`, or the text.
fn plain(text: &str) -> YamlValue {
    match text {
        "" | "~" | "null" | "Null" | "NULL" => return YamlValue::Null,
        "true" | "True" | "TRUE" | "yes" | "Yes" | "YES" | "on" | "On" | "ON" => {
            return YamlValue::Bool(true);
        }
        "false" | "False" | "FALSE" | "no" | "No" | "NO" | "off" | "Off" | "OFF" => {
            return YamlValue::Bool(false);
        }
        ".inf" | "+.inf" | ".Inf" | "+.Inf" | ".INF" | "+.INF" => {
            return YamlValue::Float(f64::INFINITY);
        }
        "-.inf" | "-.Inf" | "-.INF" => return YamlValue::Float(f64::NEG_INFINITY),
        ".nan" | ".NaN" | ".NAN" => return YamlValue::Float(f64::NAN),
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
    fn angle_tags_take_expressions() {
        let y =
            parse("a: !degrees 2*90\nb: !radians pi/4\nc: !radians 1\nd: !inches 2*5\n").unwrap();
        let YamlValue::Map(entries) = &y.value else {
            panic!("{y:?}")
        };
        let values: Vec<f64> = entries
            .iter()
            .map(|(_, v)| match v.value {
                YamlValue::Float(x) => x,
                ref other => panic!("{other:?}"),
            })
            .collect();
        assert_eq!(
            values,
            [
                std::f64::consts::PI,
                std::f64::consts::FRAC_PI_4,
                1.0,
                0.254
            ]
        );
    }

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
            ("a: [1, 2\n", 2, "flow sequence"),
            ("a: !weird 1\n", 1, "the tag !weird"),
            ("a: 1\n---\nb: 2\n", 2, "a second document"),
            ("a: *nothing\n", 1, "anchor"),
            ("a: !degrees ninety\n", 1, "!degrees takes a number"),
            (
                "a: !radians os.system('clear')\n",
                1,
                "!radians takes a number",
            ),
            ("<<: 3\n", 1, "merge key"),
            ("a: !!int 1.5\n", 1, "not an integer"),
        ] {
            let e = parse(text).unwrap_err();
            assert_eq!(e.line, line, "{text}: {e}");
            assert!(e.message.contains(fragment), "{text}: {e}");
        }
    }

    fn list(y: &Yaml) -> &[Yaml] {
        match &y.value {
            YamlValue::List(items) => items,
            other => panic!("not a list: {other:?}"),
        }
    }

    /// What the hand-written reader misread, read as PyYAML reads it (each value here
    /// checked against `yaml.safe_load`'s).
    #[test]
    fn what_was_misread_reads_as_pyyaml_reads_it() {
        // `- - 1` is a list in a list.
        let y = parse("- - 1\n  - 2\n- 3\n").unwrap();
        let outer = list(&y);
        assert_eq!(list(&outer[0])[1].value, YamlValue::Int(2));
        assert_eq!(outer[1].value, YamlValue::Int(3));
        // An apostrophe inside a plain value starts no quote: the comment after it goes.
        let y = parse("name: robot's arm # a comment\n").unwrap();
        assert_eq!(
            y.get("name").unwrap().value,
            YamlValue::Str("robot's arm".into())
        );
        // Escapes in double quotes.
        let y = parse("unit: \"\\u00b0\"\n").unwrap();
        assert_eq!(
            y.get("unit").unwrap().value,
            YamlValue::Str("\u{b0}".into())
        );
        // A repeated key: its last value, at its first place.
        let y = parse("wrist_1: 1\nwrist_2: 2\nwrist_1: 3\n").unwrap();
        let YamlValue::Map(entries) = &y.value else {
            panic!()
        };
        assert_eq!(entries[0].0, "wrist_1");
        assert_eq!(entries[0].1.value, YamlValue::Int(3));
        assert_eq!(entries.len(), 2);
    }

    /// Anchors, aliases and merge keys (PyYAML's safe_load: the mapping's own keys win,
    /// then the merged mappings in order), block scalars, multi-line plain scalars and
    /// YAML 1.1 booleans.
    #[test]
    fn the_rest_of_yaml_that_pyyaml_reads() {
        let y = parse(
            "base: &base {velocity: 1.0, effort: 5}\nother: &other {effort: 9, jerk: 3}\njoint:\n  <<: [*base, *other]\n  effort: 7\ncopy: *base\ntext: |\n  two\n  lines\nfolded: >\n  one\n  line\nlong: a plain\n  scalar\nflags: [yes, No, on, OFF]\n",
        )
        .unwrap();
        let joint = y.get("joint").unwrap();
        assert_eq!(joint.get("velocity").unwrap().value, YamlValue::Float(1.0));
        assert_eq!(joint.get("effort").unwrap().value, YamlValue::Int(7));
        assert_eq!(joint.get("jerk").unwrap().value, YamlValue::Int(3));
        assert_eq!(
            y.get("copy").unwrap().get("effort").unwrap().value,
            YamlValue::Int(5)
        );
        assert_eq!(y.get("copy").unwrap().line, 6);
        assert_eq!(
            y.get("text").unwrap().value,
            YamlValue::Str("two\nlines\n".into())
        );
        assert_eq!(
            y.get("folded").unwrap().value,
            YamlValue::Str("one line\n".into())
        );
        assert_eq!(
            y.get("long").unwrap().value,
            YamlValue::Str("a plain scalar".into())
        );
        let flags: Vec<_> = list(y.get("flags").unwrap())
            .iter()
            .map(|f| f.value.clone())
            .collect();
        assert_eq!(
            flags,
            [true, false, true, false].map(YamlValue::Bool).to_vec()
        );
        // Quoted text stays text; core tags convert.
        let y = parse("a: '1'\nb: !!str 1.50\nc: !!float 2\nd: \"true\"\n").unwrap();
        assert_eq!(y.get("a").unwrap().value, YamlValue::Str("1".into()));
        assert_eq!(y.get("b").unwrap().value, YamlValue::Str("1.50".into()));
        assert_eq!(y.get("c").unwrap().value, YamlValue::Float(2.0));
        assert_eq!(y.get("d").unwrap().value, YamlValue::Str("true".into()));
        // Nothing at all is null.
        assert_eq!(parse("# only a comment\n").unwrap().value, YamlValue::Null);
    }
}
