//! The harness of the ros/xacro suite's port: its `quick_xacro` (a source expanded in a
//! copy of the suite's files, `tests/ros_xacro_files/`) and `xml_matches`. Each of the
//! three test files uses part of it.
#![allow(dead_code)]

use loadplan_testkit::TempDir;
pub use loadplan_xacro::{Expansion, XacroError, expand};
use std::path::Path;

/// A folder holding a copy of the suite's files, where a test's source is written.
pub struct Suite {
    dir: TempDir,
}

impl Suite {
    pub fn new() -> Suite {
        let dir = TempDir::new("ros-xacro");
        copy_tree(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/ros_xacro_files"),
            dir.path(),
        );
        Suite { dir }
    }

    /// Expands `src` as a file of the suite's folder, with `NAME:=VALUE` arguments; the
    /// suite's folder is also where packages are found (`$(find xacro)`).
    pub fn run(&self, src: &str, cli: &[&str]) -> Result<Expansion, XacroError> {
        let file = self.dir.write("test.xacro", src);
        let args: Vec<(String, String)> = cli
            .iter()
            .map(|a| {
                let (k, v) = a.split_once(":=").expect("NAME:=VALUE");
                (k.to_string(), v.to_string())
            })
            .collect();
        expand(&file, &args, &[self.dir.path().join("packages")])
    }

    pub fn path(&self) -> &Path {
        self.dir.path()
    }
}

pub fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_tree(&path, &target);
        } else {
            std::fs::copy(&path, &target).unwrap();
        }
    }
}

/// `quick_xacro(src, cli)`: the expansion, or a panic with xacro's error.
pub fn quick(src: &str, cli: &[&str]) -> String {
    match Suite::new().run(src, cli) {
        Ok(x) => x.urdf,
        Err(e) => panic!("{e}"),
    }
}

/// `assert_matches(quick_xacro(src), expected)`.
#[track_caller]
pub fn assert_matches(src: &str, expected: &str) {
    assert_xml(&quick(src, &[]), expected, false);
}

/// `assertRaises(XacroException, quick_xacro, src)`: the error's text.
#[track_caller]
pub fn assert_raises(src: &str) -> String {
    match Suite::new().run(src, &[]) {
        Ok(x) => panic!("expanded without an error:\n{}", x.urdf),
        Err(e) => e.to_string(),
    }
}

/// The expansion and the warnings (xacro's stderr).
pub fn with_warnings(src: &str) -> (String, String) {
    let x = Suite::new().run(src, &[]).unwrap_or_else(|e| panic!("{e}"));
    (x.urdf, x.warnings.join("\n"))
}

/// Asserts that `src` expands to `expected` (as [`assert_xml`], comments compared) with a
/// warning that contains `warning`.
#[track_caller]
pub fn assert_warns(src: &str, expected: &str, warning: &str) {
    let (result, warnings) = with_warnings(src);
    assert_xml(&result, expected, false);
    assert!(warnings.contains(warning), "{warnings}");
}

#[track_caller]
pub fn assert_xml(actual: &str, expected: &str, ignore_comments: bool) {
    let a = roxmltree::Document::parse(actual).unwrap_or_else(|e| panic!("{e}:\n{actual}"));
    let b = roxmltree::Document::parse(expected).unwrap_or_else(|e| panic!("{e}:\n{expected}"));
    if let Err(why) = nodes_match(a.root_element(), b.root_element(), ignore_comments) {
        panic!("{why}\nexpanded:\n{actual}\nexpected:\n{expected}");
    }
}

pub fn xml_matches(a: &str, b: &str, ignore_comments: bool) -> bool {
    let a = roxmltree::Document::parse(a).unwrap();
    let b = roxmltree::Document::parse(b).unwrap();
    nodes_match(a.root_element(), b.root_element(), ignore_comments).is_ok()
}

/// xacro's `text_values_match`.
pub fn text_values_match(a: &str, b: &str) -> bool {
    let (sa, sb): (Vec<&str>, Vec<&str>) = (
        a.split_whitespace().collect(),
        b.split_whitespace().collect(),
    );
    if sa == sb {
        return true;
    }
    if let (Some(da), Some(db)) = (dict_entries(a), dict_entries(b))
        && da == db
    {
        return true;
    }
    sa.len() == sb.len()
        && sa.iter().zip(&sb).all(|(x, y)| {
            x == y
                || matches!((x.parse::<f64>(), y.parse::<f64>()), (Ok(p), Ok(q)) if (p - q).abs() <= 1e-9)
        })
}

/// A flat dict literal's entries, sorted: `{'a': 1, 'b': 2}` (as `ast.literal_eval` reads
/// it, for the flat dicts the suite compares).
pub fn dict_entries(text: &str) -> Option<Vec<(String, String)>> {
    let inner = text.trim().strip_prefix('{')?.strip_suffix('}')?;
    let mut entries: Vec<(String, String)> = inner
        .split(',')
        .map(|kv| {
            let (k, v) = kv.split_once(':')?;
            Some((k.trim().to_string(), v.trim().to_string()))
        })
        .collect::<Option<_>>()?;
    entries.sort();
    Some(entries)
}

/// xacro's `nodes_match`: the first difference, if any.
pub fn nodes_match(
    a: roxmltree::Node,
    b: roxmltree::Node,
    ignore_comments: bool,
) -> Result<(), String> {
    if a.node_type() != b.node_type() {
        return Err(format!("different node types: {a:?} and {b:?}"));
    }
    if a.is_text() || a.is_comment() {
        let (ta, tb) = (a.text().unwrap_or(""), b.text().unwrap_or(""));
        return if text_values_match(ta, tb) {
            Ok(())
        } else {
            Err(format!("different text values: '{ta}' and '{tb}'"))
        };
    }
    if a.tag_name() != b.tag_name() {
        return Err(format!(
            "different element names: {:?} and {:?}",
            a.tag_name(),
            b.tag_name()
        ));
    }
    let declared = |n: roxmltree::Node| {
        let mut d: Vec<(Option<String>, String)> = n
            .namespaces()
            .map(|ns| (ns.name().map(str::to_string), ns.uri().to_string()))
            .collect();
        d.sort();
        d
    };
    if declared(a) != declared(b) {
        return Err(format!(
            "different namespaces on <{}>: {:?} and {:?}",
            a.tag_name().name(),
            declared(a),
            declared(b)
        ));
    }
    let attributes = |n: roxmltree::Node| {
        let mut v: Vec<(String, String)> = n
            .attributes()
            .map(|x| {
                (
                    format!("{:?}{}", x.namespace(), x.name()),
                    x.value().to_string(),
                )
            })
            .collect();
        v.sort();
        v
    };
    let (aa, ba) = (attributes(a), attributes(b));
    if aa.len() != ba.len()
        || aa
            .iter()
            .zip(&ba)
            .any(|(x, y)| x.0 != y.0 || !text_values_match(&x.1, &y.1))
    {
        return Err(format!(
            "different attributes on <{}>: {aa:?} and {ba:?}",
            a.tag_name().name()
        ));
    }
    let (ca, cb) = (kept(a, ignore_comments), kept(b, ignore_comments));
    if ca.len() != cb.len() {
        return Err(format!(
            "<{}> has {} children, expected {}",
            a.tag_name().name(),
            ca.len(),
            cb.len()
        ));
    }
    for (x, y) in ca.into_iter().zip(cb) {
        nodes_match(x, y, ignore_comments)?;
    }
    Ok(())
}

/// The children `nodes_match` compares: elements, text that is not whitespace, and
/// comments unless they are ignored.
pub fn kept<'a, 'i>(
    n: roxmltree::Node<'a, 'i>,
    ignore_comments: bool,
) -> Vec<roxmltree::Node<'a, 'i>> {
    n.children()
        .filter(|c| !(c.is_comment() && ignore_comments))
        .filter(|c| !(c.is_text() && c.text().unwrap_or("").trim().is_empty()))
        .filter(|c| c.is_element() || c.is_text() || c.is_comment())
        .collect()
}

/// The xacro namespace as most of the suite declares it.
pub const NS: &str = r#"xmlns:xacro="http://www.ros.org/wiki/xacro""#;

/// The xacro namespace as the suite's include tests declare it.
pub const NS_NEW: &str = r#"xmlns:xacro="http://www.ros.org/xacro""#;
