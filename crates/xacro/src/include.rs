//! `xacro:include`: the included file's content expanded where the include stands, in
//! its own scope with `ns`, its root's namespace declarations lifted.

use super::document::{Element, Node, parse_document};
use super::reading::boolean;
use super::value::Value;
use super::{Expander, Frame, Property, XacroError};
use std::path::{Path, PathBuf};
use std::rc::Rc;

impl Expander<'_> {
    pub(super) fn include(
        &mut self,
        e: &Element,
        out: &mut Vec<Node>,
    ) -> Result<Vec<(String, String)>, XacroError> {
        let name = self.eval_text(self.required(e, "filename")?)?.to_string();
        let file = self.current_file();
        let dir = file.parent().unwrap_or(Path::new("."));
        let path = if Path::new(&name).is_absolute() {
            PathBuf::from(&name)
        } else {
            dir.join(&name)
        };
        if self.files.iter().any(|(f, _)| same_file(f, &path)) {
            return Err(self.error(format!(
                "cyclic include: {} includes itself through the files above",
                path.display()
            )));
        }
        // `optional="true"`: a file that is not there is left out, as xacro leaves it.
        let optional = match e.attribute("optional") {
            None => false,
            Some(text) => {
                let value = self.eval_text(text)?;
                boolean(&value).ok_or_else(|| {
                    self.error(format!(
                        "optional=\"{text}\" evaluated to \"{value}\", which is not a boolean"
                    ))
                })?
            }
        };
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(err) if optional && err.kind() == std::io::ErrorKind::NotFound => {
                return Ok(Vec::new());
            }
            Err(err) => {
                return Err(self.error(format!(
                    "cannot include '{name}' ({}): {err}",
                    path.display()
                )));
            }
        };
        let included = Rc::new(path);
        let root = parse_document(&text, &included)?;
        let ns = e.attribute("ns").map(str::to_string);
        self.files.push((included, Some((e.file.clone(), e.line))));
        if ns.is_some() {
            self.frames.push(Frame::default());
            self.visible = self.frames.len();
        }
        let result = self.process(&root.children, out);
        let result = match (&ns, result) {
            (Some(ns), Ok(_)) => self.close_namespace(ns),
            (Some(_), Err(e)) => {
                self.frames.pop();
                Err(e)
            }
            (None, r) => r.map(|_| ()),
        };
        self.files.pop();
        result?;
        // The included root's prefixed namespace declarations go on the element its
        // content lands in.
        Ok(root
            .attributes
            .into_iter()
            .filter(|(n, _)| n.starts_with("xmlns:"))
            .collect())
    }

    /// Ends the scope of a file included with `ns`: its macros become `NS.NAME`, its
    /// properties the entries of a dict `NS`.
    fn close_namespace(&mut self, ns: &str) -> Result<(), XacroError> {
        let index = self.frames.len() - 1;
        let names: Vec<String> = self.frames[index]
            .properties
            .iter()
            .filter(|(_, p)| !matches!(p, Property::Block(_)))
            .map(|(k, _)| k.clone())
            .collect();
        let mut entries = Vec::with_capacity(names.len());
        for k in names {
            entries.push((k.clone(), self.resolve(&k, index)?));
        }
        entries.sort_by(|a, b| a.0.cmp(&b.0));
        let frame = self.frames.pop().expect("the namespace's frame");
        self.visible = self.frames.len();
        let top = self.frames.len() - 1;
        for (m, body) in frame.macros {
            self.frames[top].macros.insert(format!("{ns}.{m}"), body);
        }
        self.frames[top]
            .properties
            .insert(ns.to_string(), Property::Value(Value::Dict(entries)));
        Ok(())
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}
