//! # loadplan-xacro
//!
//! A xacro processor, as ROS's own `xacro` (the ROS 2 implementation, in-order
//! processing) expands robot descriptions: properties (lazy, with `scope="parent"` and
//! `"global"`, and block properties), macros (parameters with defaults `name:=value`,
//! inherited `name:=^` and `name:=^|default`, block parameters `*name` and `**name`,
//! nested and recursive calls with dynamic scoping, namespaced macros from
//! `xacro:include ns=`, expanded in their file's scope), `xacro:include` (relative
//! paths, `$(find)`, patterns with `*`, `?` and `[...]`, `optional`), `xacro:arg` with
//! defaults, the substitutions `$(arg)`, `$(find)`, `$(env)`, `$(optenv)`, `$(dirname)`,
//! `$(cwd)` and `$(eval)`, `${...}` expressions ([`expr`], keyword arguments included),
//! `load_yaml` ([`yaml`]), `xacro:if`/`xacro:unless`, `xacro:element`,
//! `xacro:attribute`, `xacro:insert_block`, `xacro:call`, and `<!-- xacro:eval-comments -->`.
//! Comments are kept but for those just before a xacro element (consecutive ones, up to
//! a blank line), as xacro removes them. What xacro prints on its standard error (its
//! warnings, and what `xacro.message`, `warning`, `error` and `print_location` print)
//! is in [`Expansion::warnings`]; `xacro.fatal` stops the expansion with an error. As
//! xacro does: the `xmlns:xacro` declaration is dropped, and every other declaration kept
//! where it is written, names keeping their prefixes; an included file's root's
//! `xmlns:PREFIX` declarations go on the element its content lands in;
//! `xacro:targetNamespace` on the root becomes the default namespace, and `xacro:`
//! attributes of ordinary elements are dropped. Any other element in the xacro namespace
//! is an error naming it.
//!
//! Errors name the file and line, the chain of macro calls and includes that led there,
//! and, for an undefined name, the nearest defined one. A cyclic include and unbounded
//! recursion are errors.
//!
//! The crate stands alone (it is loadplan's, but depends on no other loadplan crate): its
//! YAML reader ([`yaml`], over `yaml-rust2`, every value with its line) also serves
//! loadplan's joint limits and MoveIt files, and [`packages`] finds ROS packages on disk.
//!
//! ## Conformance
//!
//! ros/xacro's own test suite (`test/test_xacro.py` of xacro 2.2.0, ROS 2) is ported as
//! this crate's tests `ros_xacro_elements`, `ros_xacro_evaluation` and `ros_xacro_text`
//! (129 cases, named as the suite names them, on the suite's own files in
//! `tests/ros_xacro_files`), with the command's cases (`-o`, `--root-dir`, an argument
//! with two `:=`) in the workspace's `tests/cli_xacro.rs`. Not ported:
//! - `TestTable`, `TestXacroFunctions` (`is_valid_name`, `resolve_macro`,
//!   `parse_macro_arg`, `tokenize`), `test_process_*`, `test_yaml_hasattr_support` and
//!   `test_error_reporting`: they call xacro's Python functions; what they parse and
//!   print is tested through documents instead.
//! - `test_pr2`: it expands a 49-file snapshot of the PR2 description (444 kB) that is
//!   not in this repository; it passes in the run below.
//! - `$(cwd)` in `test_include_from_macro` and `include-recursive.xacro` is the test
//!   process's folder, which the port cannot set: they give `$(dirname)`, the same folder
//!   there.
//!
//! Run as it is (`tests/ros_xacro_suite.py` points the file's `quick_xacro` and
//! `run_xacro` at `loadplan xacro`), 155 of its 160 tests pass. The other five: two
//! compare the exact text of xacro's `print_location`, one expects Python's
//! `ExpatError`, one sets `xacro.root_dir` from Python, and one reads the document's
//! first child, which is the banner comment that the command (as xacro's own) writes
//! before the root.
//!
//! One behaviour differs from xacro's on purpose: a `$(...)` may hold parentheses (xacro
//! ends it at the first `)`).
//!
//! ```
//! let dir = std::env::temp_dir().join(format!("xacro-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let file = dir.join("arm.urdf.xacro");
//! std::fs::write(
//!     &file,
//!     r#"<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
//!   <xacro:arg name="reach" default="0.5"/>
//!   <xacro:property name="half" value="${$(arg reach) / 2}"/>
//!   <xacro:macro name="link" params="name length">
//!     <link name="${name}"><visual><geometry><box size="${length} 0.1 0.1"/></geometry></visual></link>
//!   </xacro:macro>
//!   <xacro:link name="upper" length="${half}"/>
//! </robot>"#,
//! )?;
//! let args = [("reach".to_string(), "0.8".to_string())];
//! let urdf = loadplan_xacro::expand(&file, &args, &[])?.urdf;
//! assert!(urdf.contains(r#"<box size="0.4 0.1 0.1"/>"#));
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod builtins;
mod document;
pub mod expr;
mod format;
mod include;
mod location;
mod macros;
mod ops;
pub mod packages;
mod reading;
mod scope;
pub mod value;
pub mod yaml;

pub use location::Location;

use document::{Element, Node, parse_document, set_attributes, write_node};
use reading::{boolean, from_yaml, is_identifier, is_xml_name, literal, matching, nearest_of};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use value::Value;

/// Macro calls nested deeper than this are unbounded recursion.
const MAX_DEPTH: usize = 200;

/// An expansion of more elements than this is runaway recursion, not a robot.
const MAX_ELEMENTS: usize = 1_000_000;

/// What is wrong with a xacro document: where, what, and how it was reached.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{at}: {message}{}", chain_text(.chain))]
pub struct XacroError {
    /// The file and line of the element.
    pub at: Location,
    /// What is wrong and what to do.
    pub message: String,
    /// Innermost first: `in macro 'NAME' called at FILE:LINE`, `in FILE included at
    /// FILE:LINE`.
    pub chain: Vec<String>,
}

fn chain_text(chain: &[String]) -> String {
    chain.iter().map(|c| format!("\n  {c}")).collect()
}

/// A property: text evaluated when first used, a value, or a block of elements.
#[derive(Clone, Debug)]
enum Property {
    Lazy(String),
    Value(Value),
    Block(Vec<Node>),
}

#[derive(Clone, Debug)]
struct Param {
    name: String,
    /// 0: a value; 1: `*name`, one element; 2: `**name`, the contents of one.
    block: u8,
    /// `name:=default`: the default text; `^` and `^|default` as written.
    default: Option<String>,
}

#[derive(Clone, Debug)]
struct Macro {
    name: String,
    params: Vec<Param>,
    body: Vec<Node>,
    /// For a macro of a file included with `ns`: that file's scope (an index of
    /// [`Expander::scopes`]), which its body sees before the caller's, as xacro resolves
    /// a namespaced macro with its namespace's properties and macros.
    scope: Option<usize>,
}

#[derive(Clone, Default)]
struct Frame {
    properties: HashMap<String, Property>,
    macros: HashMap<String, Rc<Macro>>,
}

/// Removes the comments at the end of `out` (after index `kept`), as xacro removes
/// those just before a xacro element: consecutive comments, with at most a line break
/// between them; a blank line stops it.
fn drop_comments_before(out: &mut Vec<Node>, kept: usize) {
    let mut end = out.len();
    while end > kept {
        let mut i = end - 1;
        if matches!(&out[i], Node::Text(t) if t.trim().is_empty() && t.matches('\n').count() <= 1) {
            if i == kept {
                return;
            }
            i -= 1;
        }
        if !matches!(out[i], Node::Comment(_)) {
            return;
        }
        out.remove(i);
        end = i;
    }
}

/// A place in a document: the file and a line.
type Place = (Rc<PathBuf>, u32);

/// The expansion's state: scopes (the last is the innermost, a macro call's parent is its
/// caller, as in xacro), arguments, the include and call chains.
struct Expander<'p> {
    frames: Vec<Frame>,
    /// Frames a lazy property's evaluation may see: those up to the one that holds it.
    visible: usize,
    args: HashMap<String, String>,
    package_paths: &'p [PathBuf],
    /// The files being expanded, innermost last, with the line that included each.
    files: Vec<(Rc<PathBuf>, Option<Place>)>,
    /// Macro calls being expanded, innermost last: the macro and where it was called.
    calls: Vec<(String, Rc<PathBuf>, u32)>,
    /// Properties being evaluated (to refuse circular definitions).
    resolving: Vec<String>,
    /// Where errors are reported: the element being expanded.
    here: Place,
    /// Elements expanded so far.
    elements: usize,
    /// The scopes of files included with `ns`, as they were when each file ended: a macro
    /// defined in one is expanded in it (see [`Macro::scope`]).
    scopes: Vec<Rc<Frame>>,
    /// The frames (indices of `frames`) that are such a scope, pushed for a call.
    scope_frames: Vec<usize>,
    /// What the expansion reports ([`Expansion::warnings`]).
    warnings: Vec<String>,
}

/// A xacro document expanded.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Expansion {
    /// The expanded document: an XML declaration, a comment naming the source, the root.
    pub urdf: String,
    /// What xacro prints on its standard error while expanding, in order: its warnings
    /// (a redefined global symbol, a macro name with the `xacro:` prefix, an include
    /// pattern that matches no file) and what `xacro.message`, `xacro.warning`,
    /// `xacro.error` and `xacro.print_location` print. Each entry is one report; where
    /// it has a location, its further lines name the file and line, then the macro calls
    /// and includes that led there.
    pub warnings: Vec<String>,
}

/// Expands the xacro file at `path` with `args` (`NAME:=VALUE` pairs given on the
/// command line), finding packages in `package_paths`.
pub fn expand(
    path: &Path,
    args: &[(String, String)],
    package_paths: &[PathBuf],
) -> Result<Expansion, XacroError> {
    let file = Rc::new(path.to_path_buf());
    let text = std::fs::read_to_string(path).map_err(|e| XacroError {
        at: Location::new(path, None),
        message: format!("cannot read the file: {e}"),
        chain: Vec::new(),
    })?;
    let mut root = parse_document(&text, &file)?;
    // `xacro:targetNamespace` on the root becomes the output's default namespace.
    if let Some(target) = root
        .attribute("xacro:targetNamespace")
        .filter(|t| !t.is_empty())
        .map(str::to_string)
    {
        set_attributes(&mut root, vec![("xmlns".into(), target)]);
    }
    let mut x = Expander {
        frames: vec![Frame::default()],
        visible: 1,
        args: args.iter().cloned().collect(),
        package_paths,
        files: vec![(file.clone(), None)],
        calls: Vec::new(),
        resolving: Vec::new(),
        here: (file.clone(), root.line),
        elements: 0,
        scopes: Vec::new(),
        scope_frames: Vec::new(),
        warnings: Vec::new(),
    };
    // The document's arguments with their defaults first, so that its root element may
    // use them (xacro reads them as it meets them).
    for child in &root.children {
        if let Node::Element(e) = child
            && e.name == "xacro:arg"
            && !e.attribute("name").is_some_and(|n| n.contains('$'))
        {
            x.define_arg(e)?;
        }
    }
    let mut out = Vec::new();
    x.process(&[Node::Element(root)], &mut out)?;
    let mut text = String::from("<?xml version=\"1.0\" ?>\n");
    text.push_str(&format!(
        "<!-- This document was expanded by loadplan's xacro processor from {} -->\n",
        path.display()
    ));
    for node in &out {
        write_node(node, 0, &mut text);
    }
    Ok(Expansion {
        urdf: text,
        warnings: x.warnings,
    })
}

impl Expander<'_> {
    fn error(&self, message: String) -> XacroError {
        let mut chain = Vec::new();
        for (name, file, line) in self.calls.iter().rev() {
            chain.push(format!(
                "in macro '{name}' called at {}:{line}",
                file.display()
            ));
        }
        for (file, from) in self.files.iter().rev() {
            if let Some((by, line)) = from {
                chain.push(format!(
                    "in {} included at {}:{line}",
                    file.display(),
                    by.display()
                ));
            }
        }
        XacroError {
            at: Location::new(&self.here.0, Some(self.here.1)),
            message,
            chain,
        }
    }

    /// Adds a report to [`Expansion::warnings`]: `text`, then where the expansion is
    /// when `location` holds (or only where, for `print_location`).
    fn report(&mut self, function: &str, text: &str, location: bool) {
        let mut lines: Vec<String> = match function {
            "print_location" => Vec::new(),
            "message" => vec![text.to_string()],
            kind => vec![format!("{kind}: {text}")],
        };
        if location || function == "print_location" {
            let at = self.error(String::new());
            lines.push(format!("  at {}", at.at));
            lines.extend(at.chain.iter().map(|c| format!("  {c}")));
        }
        self.warnings.push(lines.join("\n"));
    }

    fn current_file(&self) -> Rc<PathBuf> {
        self.files
            .last()
            .expect("a file is being expanded")
            .0
            .clone()
    }

    fn define_arg(&mut self, e: &Element) -> Result<(), XacroError> {
        let name = e
            .attribute("name")
            .ok_or_else(|| self.error("<xacro:arg> needs a name".into()))?;
        // The name may be computed (`${prefix}_arg`): those are defined when met.
        let name = self.eval_text(name)?.to_string();
        if !self.args.contains_key(&name)
            && let Some(default) = e.attribute("default")
        {
            let value = self.eval_text(default)?.to_string();
            self.args.insert(name, value);
        }
        Ok(())
    }

    /// Expands `nodes` into `out`; returns the attributes that `xacro:attribute` elements
    /// among them set on the enclosing element.
    fn process(
        &mut self,
        nodes: &[Node],
        out: &mut Vec<Node>,
    ) -> Result<Vec<(String, String)>, XacroError> {
        let mut attributes = Vec::new();
        // After a comment `<!-- xacro:eval-comments -->` (or `:on`; `:off` ends it), which is
        // dropped, comments are evaluated until the next element or text that is not
        // whitespace, as xacro evaluates them.
        let mut eval_comments = false;
        // What a xacro element put out stays, whatever comes after it.
        let mut kept = out.len();
        for node in nodes {
            match node {
                Node::Text(t) => {
                    let value = self.eval_text(t)?.to_string();
                    eval_comments &= value.trim().is_empty();
                    out.push(Node::Text(value));
                }
                Node::Comment(c) if c.contains("xacro:eval-comments") => {
                    eval_comments = !c.contains("xacro:eval-comments:off");
                }
                Node::Comment(c) if eval_comments => {
                    let value = self.eval_text(c)?;
                    out.push(Node::Comment(value.to_string()));
                }
                Node::Comment(c) => out.push(Node::Comment(c.clone())),
                Node::Element(e) => {
                    eval_comments = false;
                    self.here = (e.file.clone(), e.line);
                    self.elements += 1;
                    if self.elements > MAX_ELEMENTS {
                        return Err(self.error(format!(
                            "the expansion exceeds {MAX_ELEMENTS} elements: runaway macro recursion"
                        )));
                    }
                    match e.xacro() {
                        Some(tag) => {
                            drop_comments_before(out, kept);
                            attributes.extend(self.xacro_element(tag, e, out)?);
                            kept = out.len();
                        }
                        None => {
                            let mut element = Element {
                                name: e.name.clone(),
                                attributes: Vec::with_capacity(e.attributes.len()),
                                children: Vec::new(),
                                line: e.line,
                                file: e.file.clone(),
                            };
                            // Attributes of the xacro namespace are dropped, as xacro
                            // drops them (`xacro:targetNamespace` is read on the root).
                            for (name, value) in &e.attributes {
                                if name.starts_with("xacro:") {
                                    continue;
                                }
                                let value = self.eval_text(value)?.to_string();
                                element.attributes.push((name.clone(), value));
                            }
                            let added = self.process(&e.children, &mut element.children)?;
                            set_attributes(&mut element, added);
                            out.push(Node::Element(element));
                        }
                    }
                }
            }
        }
        Ok(attributes)
    }

    /// The boolean attribute `name` of `e`, evaluated (`default` where it is absent).
    fn flag(&mut self, e: &Element, name: &str, default: bool) -> Result<bool, XacroError> {
        let Some(text) = e.attribute(name) else {
            return Ok(default);
        };
        let value = self.eval_text(text)?;
        boolean(&value).ok_or_else(|| {
            self.error(format!(
                "{name}=\"{text}\" evaluated to \"{value}\", which is not a boolean"
            ))
        })
    }

    /// The attribute `name` of `e`, evaluated: an element's or attribute's name, which
    /// must be an XML name.
    fn xml_name(&mut self, e: &Element, name: &str) -> Result<String, XacroError> {
        let value = self.eval_text(self.required(e, name)?)?.to_string();
        if is_xml_name(&value) {
            Ok(value)
        } else {
            Err(self.error(format!(
                "<{}> {name}=\"{value}\" is not an XML name",
                e.name
            )))
        }
    }

    fn required<'e>(&self, e: &'e Element, name: &str) -> Result<&'e str, XacroError> {
        e.attribute(name)
            .ok_or_else(|| self.error(format!("<{}> needs the '{name}' attribute", e.name)))
    }

    /// One element of the xacro namespace; what it sets on the enclosing element: the
    /// attribute of `xacro:attribute`, the namespace declarations of an included file's
    /// root (`xmlns:PREFIX`, as xacro lifts them).
    fn xacro_element(
        &mut self,
        tag: &str,
        e: &Element,
        out: &mut Vec<Node>,
    ) -> Result<Vec<(String, String)>, XacroError> {
        match tag {
            "property" => self.define_property(e)?,
            "macro" => self.define_macro(e)?,
            "arg" => self.define_arg(e)?,
            "include" => return self.include(e, out),
            "if" | "unless" => {
                let condition = self.required(e, "value")?;
                let value = self.eval_text(condition)?;
                let holds = boolean(&value).ok_or_else(|| {
                    self.error(format!(
                        "the condition \"{condition}\" evaluated to \"{value}\", which is not a boolean expression"
                    ))
                })?;
                if holds == (tag == "if") {
                    let mut attributes = self.process(&e.children, out)?;
                    // Namespaces of files included here are dropped, as xacro drops them.
                    attributes.retain(|(n, _)| !n.starts_with("xmlns:"));
                    if !attributes.is_empty() {
                        return Err(self.error("<xacro:attribute> inside a conditional at the top of an element is not read".into()));
                    }
                }
            }
            "insert_block" => {
                let name = self.eval_text(self.required(e, "name")?)?.to_string();
                let block = self.block(&name)?;
                self.process(&block, out)?;
            }
            "element" => {
                let name = self.xml_name(e, "xacro:name")?;
                let mut element = Element {
                    name,
                    attributes: Vec::new(),
                    children: Vec::new(),
                    line: e.line,
                    file: e.file.clone(),
                };
                for (n, v) in e
                    .attributes
                    .iter()
                    .filter(|(n, _)| !n.starts_with("xacro:"))
                {
                    let value = self.eval_text(v)?.to_string();
                    element.attributes.push((n.clone(), value));
                }
                let added = self.process(&e.children, &mut element.children)?;
                set_attributes(&mut element, added);
                out.push(Node::Element(element));
            }
            "attribute" => {
                let name = self.xml_name(e, "name")?;
                let value = self.eval_text(self.required(e, "value")?)?.to_string();
                return Ok(vec![(name, value)]);
            }
            "call" => {
                let name = self.eval_text(self.required(e, "macro")?)?.to_string();
                let mut call = e.clone();
                call.attributes.retain(|(n, _)| n != "macro");
                return self.call(&name, &call, out);
            }
            other => return self.call(other, e, out),
        }
        Ok(Vec::new())
    }

    fn define_property(&mut self, e: &Element) -> Result<(), XacroError> {
        // The name may be computed, as xacro evaluates it.
        let name = self.eval_text(self.required(e, "name")?)?.to_string();
        if !is_identifier(&name) {
            return Err(self.error(format!(
                "property name '{name}': property names must be valid Python identifiers (and not keywords)"
            )));
        }
        if name.starts_with("__") {
            return Err(self.error(format!(
                "Property names must not start with double underscore:{name}"
            )));
        }
        if expr::is_global(&name) {
            // As xacro: allowed (the property shadows it), with a warning.
            self.report(
                "warning",
                &format!("redefining global symbol: {name}"),
                true,
            );
        }
        let scope = e.attribute("scope");
        let target = match scope {
            None | Some("local") => self.frames.len() - 1,
            Some("parent") if self.frames.len() < 2 => {
                // As xacro: nowhere to store it, and a warning.
                self.report(
                    "warning",
                    &format!("{name}: no parent scope at global scope"),
                    true,
                );
                return Ok(());
            }
            // In a macro of a file included with `ns`, past that file's scope to the
            // caller's, as xacro skips namespaces.
            Some("parent") => {
                let mut target = self.frames.len() - 2;
                while target > 0 && self.scope_frames.contains(&target) {
                    target -= 1;
                }
                target
            }
            Some("global") => 0,
            Some(other) => {
                return Err(self.error(format!("scope=\"{other}\": use parent or global")));
            }
        };
        let remove = self.flag(e, "remove", false)?;
        let (value, default) = (e.attribute("value"), e.attribute("default"));
        if [value.is_some(), default.is_some(), remove]
            .iter()
            .filter(|given| **given)
            .count()
            > 1
        {
            return Err(self.error(format!(
                "Property attributes default, value, and remove are mutually exclusive: {name}"
            )));
        }
        if remove {
            // Gone from every scope that sees it, as xacro removes it (a name defined
            // nowhere stays undefined).
            let top = self.visible.min(self.frames.len());
            for frame in &mut self.frames[..top] {
                frame.properties.remove(&name);
            }
            return Ok(());
        }
        let lazy = scope.is_none() && self.flag(e, "lazy_eval", true)?;
        let property = match value.or(default) {
            Some(v) => {
                if default.is_some() && self.lookup_property(&name).is_some() {
                    return Ok(());
                }
                if lazy {
                    Property::Lazy(v.to_string())
                } else {
                    Property::Value(literal(self.eval_text(v)?))
                }
            }
            None => Property::Block(e.children.clone()),
        };
        self.frames[target].properties.insert(name, property);
        Ok(())
    }

    /// The value of property `name` seen from the innermost scope, if defined.
    fn lookup_property(&mut self, name: &str) -> Option<Result<Value, XacroError>> {
        let top = self.visible.min(self.frames.len());
        let index = (0..top).rev().find(|&i| {
            self.frames[i]
                .properties
                .get(name)
                .is_some_and(|p| !matches!(p, Property::Block(_)))
        })?;
        Some(self.resolve(name, index))
    }

    /// The value of the property `name` of frame `index`, evaluated now if it is lazy
    /// (seeing only that frame and those outside it).
    fn resolve(&mut self, name: &str, index: usize) -> Result<Value, XacroError> {
        match self.frames[index].properties.get(name) {
            Some(Property::Value(v)) => Ok(v.clone()),
            Some(Property::Lazy(text)) => {
                let text = text.clone();
                if self.resolving.iter().any(|r| r == name) {
                    return Err(self.error(format!(
                        "circular variable definition: {} -> {name}\nConsider disabling lazy evaluation via lazy_eval=\"false\"",
                        self.resolving.join(" -> ")
                    )));
                }
                self.resolving.push(name.to_string());
                let saved = self.visible;
                self.visible = index + 1;
                let value = self.eval_text(&text).map(literal);
                self.visible = saved;
                self.resolving.pop();
                let value = value?;
                self.frames[index]
                    .properties
                    .insert(name.to_string(), Property::Value(value.clone()));
                Ok(value)
            }
            _ => Err(self.error(format!("'{name}' is a block, not a value"))),
        }
    }

    /// `(the nearest defined name is 'x')`, or nothing.
    fn nearest(&self, name: &str) -> String {
        let names: Vec<&str> = self
            .frames
            .iter()
            .flat_map(|f| f.properties.keys().map(String::as_str))
            .collect();
        nearest_of(name, names.iter().copied())
            .map(|n| format!(" (the nearest defined name is '{n}')"))
            .unwrap_or_default()
    }

    /// Evaluates a text with `${...}` expressions and `$(...)` substitutions: a lone
    /// expression gives its value, anything else the text with each part's `str`.
    fn eval_text(&mut self, text: &str) -> Result<Value, XacroError> {
        let mut parts: Vec<Value> = Vec::new();
        let mut literal_text = String::new();
        let mut rest = text;
        while let Some(i) = rest.find('$') {
            literal_text.push_str(&rest[..i]);
            let after = &rest[i + 1..];
            if let Some(escaped) = after
                .strip_prefix('$')
                .filter(|a| a.starts_with('{') || a.starts_with('('))
            {
                literal_text.push('$');
                rest = escaped;
                continue;
            }
            let (open, close) = match after.chars().next() {
                Some('{') => ('{', '}'),
                Some('(') => ('(', ')'),
                _ => {
                    literal_text.push('$');
                    rest = after;
                    continue;
                }
            };
            // An expression ends at its first `}`, as xacro's lexer reads it
            // (`\$\{[^\}]*\}`: no `}` inside, so `${{}}` is an error there and here).
            let end = if open == '{' {
                after.find('}')
            } else {
                matching(after, open, close)
            };
            let end = end.ok_or_else(|| {
                self.error(format!("'${open}' without its '{close}' in \"{text}\""))
            })?;
            let inner = &after[1..end];
            if !literal_text.is_empty() {
                parts.push(Value::Str(std::mem::take(&mut literal_text)));
            }
            parts.push(if open == '{' {
                // As xacro does: the expression's own text is expanded first, so that
                // `${xacro.load_yaml('$(find pkg)/f.yaml')}` reads the file found.
                if inner.contains('$') {
                    let expanded = self.eval_text(inner)?.to_string();
                    self.evaluate(&expanded)?
                } else {
                    self.evaluate(inner)?
                }
            } else {
                Value::Str(self.substitute(inner)?)
            });
            rest = &after[end + 1..];
        }
        literal_text.push_str(rest);
        if !literal_text.is_empty() {
            parts.push(Value::Str(literal_text));
        }
        Ok(match parts.len() {
            0 => Value::Str(String::new()),
            1 => parts.pop().expect("one part"),
            _ => Value::Str(parts.iter().map(|p| p.to_string()).collect()),
        })
    }
}
