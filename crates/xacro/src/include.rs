//! `xacro:include`: the included file's content expanded where the include stands, in
//! its own scope with `ns`, its root's namespace declarations lifted.

use super::document::{Element, Node, parse_document};
use super::value::Value;
use super::{Expander, Frame, Macro, Property, XacroError};
use std::collections::HashMap;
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
        // A name with `*`, `?` or `[` is a pattern: the files it matches, in sorted
        // order, as xacro globs them (a warning when it matches none).
        let paths = if name.contains(['*', '?', '[']) {
            let pattern = path.display().to_string();
            let matched = glob::glob(&pattern)
                .map_err(|err| self.error(format!("the include pattern '{name}': {err}")))?;
            let mut paths: Vec<PathBuf> = matched.filter_map(Result::ok).collect();
            paths.sort();
            if paths.is_empty() {
                self.report(
                    "warning",
                    &format!("Include tag's filename spec \"{pattern}\" matched no files."),
                    true,
                );
            }
            paths
        } else {
            vec![path]
        };
        // `optional="true"`: a file that is not there is left out, as xacro leaves it.
        let optional = self.flag(e, "optional", false)?;
        let ns = e.attribute("ns").map(str::to_string);
        if ns.is_some() {
            self.frames.push(Frame::default());
            self.visible = self.frames.len();
        }
        let mut namespaces = Vec::new();
        let mut result = Ok(());
        for path in paths {
            match self.include_file(&name, path, optional, e, out) {
                Ok(declared) => namespaces.extend(declared),
                Err(err) => {
                    result = Err(err);
                    break;
                }
            }
        }
        let result = match (&ns, result) {
            (Some(ns), Ok(())) => self.close_namespace(ns),
            (Some(_), Err(e)) => {
                self.frames.pop();
                self.visible = self.frames.len();
                Err(e)
            }
            (None, r) => r,
        };
        result.map(|()| namespaces)
    }

    /// Expands the file at `path` (named `name` in the document) into `out`: the root's
    /// prefixed namespace declarations, which go on the element its content lands in.
    fn include_file(
        &mut self,
        name: &str,
        path: PathBuf,
        optional: bool,
        e: &Element,
        out: &mut Vec<Node>,
    ) -> Result<Vec<(String, String)>, XacroError> {
        if self.files.iter().any(|(f, _)| same_file(f, &path)) {
            return Err(self.error(format!(
                "cyclic include: {} includes itself through the files above",
                path.display()
            )));
        }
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
        self.files.push((included, Some((e.file.clone(), e.line))));
        let result = self.process(&root.children, out);
        self.files.pop();
        result?;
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
        // The file's scope as it ends, which its macros are expanded in (a macro of a
        // file it included with its own `ns` keeps that file's).
        let scope = self.scopes.len();
        let macros: HashMap<String, Rc<Macro>> = frame
            .macros
            .into_iter()
            .map(|(name, m)| {
                let m = match m.scope {
                    Some(_) => m,
                    None => Rc::new(Macro {
                        scope: Some(scope),
                        ..Macro::clone(&m)
                    }),
                };
                (name, m)
            })
            .collect();
        self.scopes.push(Rc::new(Frame {
            properties: entries
                .iter()
                .map(|(k, v)| (k.clone(), Property::Value(v.clone())))
                .collect(),
            macros: macros.clone(),
        }));
        let top = self.frames.len() - 1;
        for (m, body) in macros {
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
