//! Macros: their definitions (parameters with defaults, block parameters) and their
//! calls, each expanded in a new scope whose parent is the caller's (xacro's dynamic
//! scoping), or, for a macro of a file included with `ns`, that file's scope first.

use super::document::{Element, Node};
use super::reading::{literal, macro_params, nearest_of};
use super::{Expander, Frame, MAX_DEPTH, Macro, Param, Property, XacroError};
use std::rc::Rc;

impl Expander<'_> {
    pub(super) fn define_macro(&mut self, e: &Element) -> Result<(), XacroError> {
        let mut name = self.required(e, "name")?.to_string();
        if let Some(bare) = name.strip_prefix("xacro:") {
            // As xacro: a warning, and the macro named without the prefix.
            name = bare.to_string();
            self.report(
                "warning",
                "macro names must not contain prefix 'xacro:'",
                true,
            );
        }
        if name == "call" {
            return Err(self.error(
                "a macro cannot be named 'call' (xacro:call calls a macro by name)".into(),
            ));
        }
        if name.contains('.') {
            return Err(self.error(format!(
                "macro name '{name}': macro names must not contain '.' (it separates namespaces)"
            )));
        }
        let mut params = Vec::new();
        for (token, head, default) in macro_params(e.attribute("params").unwrap_or("")) {
            let (token, head) = (token.as_str(), head.as_str());
            let block = head.chars().take_while(|c| *c == '*').count() as u8;
            if block > 2 {
                return Err(self.error(format!(
                    "macro '{name}': '{token}': a block parameter has one or two '*'"
                )));
            }
            if block > 0 && default.is_some() {
                return Err(self.error(format!(
                    "macro '{name}': the block parameter '{head}' cannot have a default"
                )));
            }
            params.push(Param {
                name: head.trim_start_matches('*').to_string(),
                block,
                default,
            });
        }
        let top = self.frames.len() - 1;
        self.frames[top].macros.insert(
            name.clone(),
            Rc::new(Macro {
                name,
                params,
                body: e.children.clone(),
                scope: None,
            }),
        );
        Ok(())
    }

    pub(super) fn block(&mut self, name: &str) -> Result<Vec<Node>, XacroError> {
        for frame in self.frames.iter().rev() {
            if let Some(Property::Block(nodes)) = frame.properties.get(name) {
                return Ok(nodes.clone());
            }
        }
        Err(self.error(format!("undefined block '{name}'{}", self.nearest(name))))
    }

    fn find_macro(&self, name: &str) -> Option<Rc<Macro>> {
        self.frames
            .iter()
            .rev()
            .find_map(|f| f.macros.get(name).cloned())
    }

    pub(super) fn call(
        &mut self,
        name: &str,
        e: &Element,
        out: &mut Vec<Node>,
    ) -> Result<Vec<(String, String)>, XacroError> {
        let Some(m) = self.find_macro(name) else {
            let known: Vec<&str> = self
                .frames
                .iter()
                .flat_map(|f| f.macros.keys().map(String::as_str))
                .collect();
            let hint = nearest_of(name, known.iter().copied())
                .map(|n| format!(" (the nearest defined macro is '{n}')"))
                .unwrap_or_default();
            return Err(self.error(format!(
                "<xacro:{name}> is neither a xacro construct nor a defined macro{hint}"
            )));
        };
        if self.calls.len() >= MAX_DEPTH {
            return Err(self.error(format!(
                "macro '{name}' nests more than {MAX_DEPTH} calls deep: unbounded recursion"
            )));
        }
        let mut frame = Frame::default();
        for (attr, value) in e
            .attributes
            .iter()
            .filter(|(n, _)| !n.starts_with("xacro:"))
        {
            if !m.params.iter().any(|p| p.block == 0 && p.name == *attr) {
                return Err(self.error(format!("macro '{name}' has no parameter '{attr}'")));
            }
            let value = literal(self.eval_text(value)?);
            frame
                .properties
                .insert(attr.clone(), Property::Value(value));
        }
        // Block arguments, expanded where the call is.
        let mut blocks = Vec::new();
        self.process(&e.children, &mut blocks)?;
        let mut blocks = blocks.into_iter().filter_map(|n| match n {
            Node::Element(b) => Some(b),
            _ => None,
        });
        for p in &m.params {
            match p.block {
                1 | 2 => {
                    let b = blocks.next().ok_or_else(|| {
                        self.error(format!(
                            "macro '{name}': no block for the parameter '{}'",
                            p.name
                        ))
                    })?;
                    let nodes = if p.block == 1 {
                        vec![Node::Element(b)]
                    } else {
                        b.children
                    };
                    frame
                        .properties
                        .insert(p.name.clone(), Property::Block(nodes));
                }
                _ if frame.properties.contains_key(&p.name) => {}
                _ => {
                    let value = match p.default.as_deref() {
                        None => {
                            return Err(self.error(format!("macro '{name}': the parameter '{}' is not given and has no default", p.name)));
                        }
                        Some(d) if d == "^" || d.starts_with("^|") => {
                            match self.lookup_property(&p.name) {
                                Some(v) => v?,
                                None if d.len() > 2 => literal(self.eval_text(&d[2..])?),
                                None => {
                                    return Err(self.error(format!(
                                    "macro '{name}': the parameter '{}' inherits (:=^) a property that is not defined{}",
                                    p.name,
                                    self.nearest(&p.name)
                                )));
                                }
                            }
                        }
                        Some(d) => literal(self.eval_text(d)?),
                    };
                    frame
                        .properties
                        .insert(p.name.clone(), Property::Value(value));
                }
            }
        }
        if let Some(extra) = blocks.next() {
            return Err(self.error(format!(
                "macro '{name}': the block <{}> is one too many",
                extra.name
            )));
        }
        self.calls.push((m.name.clone(), e.file.clone(), e.line));
        let pushed = match m.scope {
            Some(i) => {
                self.scope_frames.push(self.frames.len());
                self.frames.push(Frame::clone(&self.scopes[i]));
                2
            }
            None => 1,
        };
        self.frames.push(frame);
        self.visible = self.frames.len();
        let result = self.process(&m.body, out);
        self.frames.truncate(self.frames.len() - pushed);
        if pushed == 2 {
            self.scope_frames.pop();
        }
        self.visible = self.frames.len();
        self.calls.pop();
        // The namespace declarations of files included in the body go up to the element
        // the call's content lands in, as xacro lifts them.
        let (namespaces, added): (Vec<_>, Vec<_>) = result?
            .into_iter()
            .partition(|(n, _)| n.starts_with("xmlns:"));
        if !added.is_empty() {
            return Err(self.error(format!(
                "macro '{name}' sets attributes (xacro:attribute) outside any element"
            )));
        }
        Ok(namespaces)
    }
}
