//! The documents a xacro expansion reads and writes: a tree of elements, text and
//! comments with the file and line of each element, read with roxmltree (the xacro
//! namespace's elements and attributes named `xacro:...`), and written as xacro writes
//! it, an element a line, indented by two spaces.

use super::XacroError;
use crate::location::Location;
use std::path::PathBuf;
use std::rc::Rc;

/// A node of a document being expanded.
#[derive(Clone, Debug)]
pub(super) enum Node {
    Element(Element),
    Text(String),
    Comment(String),
}

#[derive(Clone, Debug)]
pub(super) struct Element {
    /// The qualified name (`xacro:` for the xacro namespace).
    pub(super) name: String,
    pub(super) attributes: Vec<(String, String)>,
    pub(super) children: Vec<Node>,
    pub(super) line: u32,
    pub(super) file: Rc<PathBuf>,
}

impl Element {
    pub(super) fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    pub(super) fn xacro(&self) -> Option<&str> {
        self.name.strip_prefix("xacro:")
    }
}

/// Whether `ns`, the namespace of a name in `node`, is xacro's: its wiki URI, or any URI
/// bound to the prefix `xacro` (ROS 2's xacro goes by the prefix alone, so files that bind
/// it to `http://www.ros.org/xacro` expand too).
pub(super) fn is_xacro_namespace(node: roxmltree::Node<'_, '_>, ns: Option<&str>) -> bool {
    ns.is_some_and(|ns| {
        ns.contains("ros.org/wiki/xacro")
            || ns.contains("wiki.ros.org/xacro")
            || node.lookup_prefix(ns) == Some("xacro")
    })
}

/// Reads `text` (the file `file`) into a tree.
pub(super) fn parse_document(text: &str, file: &Rc<PathBuf>) -> Result<Element, XacroError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| XacroError {
        at: Location::new(file, Some(e.pos().row)),
        message: format!("malformed XML: {e}"),
        chain: Vec::new(),
    })?;
    fn convert(
        doc: &roxmltree::Document<'_>,
        node: roxmltree::Node<'_, '_>,
        file: &Rc<PathBuf>,
    ) -> Element {
        // Names keep the prefix they are written with (none in a default namespace).
        let qualify = |ns: Option<&str>, local: &str| match ns {
            _ if is_xacro_namespace(node, ns) => format!("xacro:{local}"),
            Some(uri) => match node.lookup_prefix(uri) {
                Some(prefix) => format!("{prefix}:{local}"),
                None => local.to_string(),
            },
            None => local.to_string(),
        };
        // The namespaces this element declares (not its parent), but xacro's: written
        // first, as xacro keeps every declaration but its own.
        let inherited: Vec<_> = node
            .parent_element()
            .map(|p| p.namespaces().map(|n| (n.name(), n.uri())).collect())
            .unwrap_or_default();
        let declared = node
            .namespaces()
            .filter(|n| n.name() != Some("xml") && !inherited.contains(&(n.name(), n.uri())))
            .filter(|n| !is_xacro_namespace(node, Some(n.uri())))
            .map(|n| {
                let name = n
                    .name()
                    .map_or("xmlns".to_string(), |p| format!("xmlns:{p}"));
                (name, n.uri().to_string())
            });
        Element {
            name: qualify(node.tag_name().namespace(), node.tag_name().name()),
            attributes: declared
                .chain(
                    node.attributes()
                        .map(|a| (qualify(a.namespace(), a.name()), a.value().to_string())),
                )
                .collect(),
            children: node
                .children()
                .filter_map(|c| match c.node_type() {
                    roxmltree::NodeType::Element => Some(Node::Element(convert(doc, c, file))),
                    roxmltree::NodeType::Text => {
                        Some(Node::Text(c.text().unwrap_or("").to_string()))
                    }
                    roxmltree::NodeType::Comment => {
                        Some(Node::Comment(c.text().unwrap_or("").to_string()))
                    }
                    _ => None,
                })
                .collect(),
            line: doc.text_pos_at(node.range().start).row,
            file: file.clone(),
        }
    }
    Ok(convert(&doc, doc.root_element(), file))
}

/// Sets `added` on `element`: an attribute replaces one of its name; a namespace
/// declaration (`xmlns:PREFIX`, lifted from an included file's root) is added only where
/// the element does not declare that prefix already (where it binds it otherwise, its own
/// stays, as in xacro).
pub(super) fn set_attributes(element: &mut Element, added: Vec<(String, String)>) {
    for (name, value) in added {
        match element.attributes.iter_mut().find(|(n, _)| *n == name) {
            Some(_) if name.starts_with("xmlns:") => {}
            Some(slot) => slot.1 = value,
            None => element.attributes.push((name, value)),
        }
    }
}

/// `text` escaped as xacro (Python's minidom) writes it: `&`, `<` and `>` (quick-xml's
/// partial escape), and in an attribute `"` too; an apostrophe stays as it is, where
/// quick-xml's full escape would write `&apos;`.
fn escape(text: &str, attribute: bool) -> String {
    let escaped = quick_xml::escape::partial_escape(text);
    if attribute {
        escaped.replace('"', "&quot;")
    } else {
        escaped.into_owned()
    }
}

/// Writes `node` indented by `depth` (two spaces a level): one element a line, text
/// inside its element, whitespace between elements dropped.
pub(super) fn write_node(node: &Node, depth: usize, out: &mut String) {
    let indent = "  ".repeat(depth);
    match node {
        Node::Text(t) if t.trim().is_empty() => {}
        Node::Text(t) => {
            out.push_str(&format!("{indent}{}\n", escape(t.trim(), false)));
        }
        Node::Comment(c) => out.push_str(&format!("{indent}<!--{c}-->\n")),
        Node::Element(e) => {
            out.push_str(&format!("{indent}<{}", e.name));
            for (n, v) in &e.attributes {
                out.push_str(&format!(" {n}=\"{}\"", escape(v, true)));
            }
            let children: Vec<&Node> = e
                .children
                .iter()
                .filter(|c| !matches!(c, Node::Text(t) if t.trim().is_empty()))
                .collect();
            match children.as_slice() {
                [] => out.push_str("/>\n"),
                [Node::Text(t)] => {
                    out.push_str(&format!(">{}</{}>\n", escape(t.trim(), false), e.name))
                }
                _ => {
                    out.push_str(">\n");
                    for c in children {
                        write_node(c, depth + 1, out);
                    }
                    out.push_str(&format!("{indent}</{}>\n", e.name));
                }
            }
        }
    }
}
