//! ros/xacro's own test suite (`test/test_xacro.py`, BSD licence, Copyright (c) 2015 Open
//! Source Robotics Foundation and (c) 2013 Willow Garage), ported case by case: each test
//! here keeps the name, the input and the expected output of the Python test it ports,
//! and compares them as that suite's `xml_matches` does (whitespace-only text ignored,
//! text compared with whitespace collapsed, numbers to 1e-9, dicts in any order).
//!
//! The files the suite includes are in `tests/ros_xacro/`, written to give the outputs
//! its tests expect. Where a test depends on the process (its working folder, for
//! `$(cwd)`) the port says how it is adapted. The tests that do not apply, and why, are
//! listed in the crate's documentation (`lib.rs`, "Conformance").

use loadplan_testkit::TempDir;
use loadplan_xacro::{Expansion, XacroError, expand};
use std::path::Path;

// --- the harness: xacro's quick_xacro and xml_matches ---

/// A folder holding a copy of the suite's files, where a test's source is written.
struct Suite {
    dir: TempDir,
}

impl Suite {
    fn new() -> Suite {
        let dir = TempDir::new("ros-xacro");
        copy_tree(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/ros_xacro"),
            dir.path(),
        );
        Suite { dir }
    }

    /// Expands `src` as a file of the suite's folder, with `NAME:=VALUE` arguments; the
    /// suite's folder is also where packages are found (`$(find xacro)`).
    fn run(&self, src: &str, cli: &[&str]) -> Result<Expansion, XacroError> {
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

    fn path(&self) -> &Path {
        self.dir.path()
    }
}

fn copy_tree(from: &Path, to: &Path) {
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
fn quick(src: &str, cli: &[&str]) -> String {
    match Suite::new().run(src, cli) {
        Ok(x) => x.urdf,
        Err(e) => panic!("{e}"),
    }
}

/// `assert_matches(quick_xacro(src), expected)`.
#[track_caller]
fn assert_matches(src: &str, expected: &str) {
    assert_xml(&quick(src, &[]), expected, false);
}

/// `assertRaises(XacroException, quick_xacro, src)`: the error's text.
#[track_caller]
fn assert_raises(src: &str) -> String {
    match Suite::new().run(src, &[]) {
        Ok(x) => panic!("expanded without an error:\n{}", x.urdf),
        Err(e) => e.to_string(),
    }
}

/// The expansion and the warnings (xacro's stderr).
fn with_warnings(src: &str) -> (String, String) {
    let x = Suite::new().run(src, &[]).unwrap_or_else(|e| panic!("{e}"));
    (x.urdf, x.warnings.join("\n"))
}

#[track_caller]
fn assert_xml(actual: &str, expected: &str, ignore_comments: bool) {
    let a = roxmltree::Document::parse(actual).unwrap_or_else(|e| panic!("{e}:\n{actual}"));
    let b = roxmltree::Document::parse(expected).unwrap_or_else(|e| panic!("{e}:\n{expected}"));
    if let Err(why) = nodes_match(a.root_element(), b.root_element(), ignore_comments) {
        panic!("{why}\nexpanded:\n{actual}\nexpected:\n{expected}");
    }
}

fn xml_matches(a: &str, b: &str, ignore_comments: bool) -> bool {
    let a = roxmltree::Document::parse(a).unwrap();
    let b = roxmltree::Document::parse(b).unwrap();
    nodes_match(a.root_element(), b.root_element(), ignore_comments).is_ok()
}

/// xacro's `text_values_match`.
fn text_values_match(a: &str, b: &str) -> bool {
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
fn dict_entries(text: &str) -> Option<Vec<(String, String)>> {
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
fn nodes_match(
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
fn kept<'a, 'i>(n: roxmltree::Node<'a, 'i>, ignore_comments: bool) -> Vec<roxmltree::Node<'a, 'i>> {
    n.children()
        .filter(|c| !(c.is_comment() && ignore_comments))
        .filter(|c| !(c.is_text() && c.text().unwrap_or("").trim().is_empty()))
        .filter(|c| c.is_element() || c.is_text() || c.is_comment())
        .collect()
}

// --- TestMatchXML: the matcher itself ---

#[test]
fn match_xml_normalizes_whitespace_numbers_dicts_and_comments() {
    assert!(text_values_match("", " \t\n\r"));
    assert!(text_values_match(" foo bar ", "foo \t\n\r bar"));
    assert!(text_values_match("0.123456789", "0.123456788"));
    assert!(!text_values_match("0.123456789", "0.1234567879"));
    assert!(text_values_match(
        "{'a': 1, 'b': 2, 'c': 3}",
        "{'c': 3, 'b': 2, 'a': 1}"
    ));
    assert!(!text_values_match(
        "{'a': 1, 'b': 2, 'c': 3}",
        "{'c': 3, 'b': 2, 'a': 0}"
    ));
    assert!(xml_matches("<foo/>", "<foo> \t\n\r </foo>", false));
    assert!(xml_matches("<foo> \t\n\r </foo>", "<foo/>", false));
    assert!(xml_matches("<a><b/></a>", "<a>\n<b> </b> </a>", false));
    assert!(xml_matches(
        "<a><b/><!-- foo --> <!-- bar --></a>",
        "<a><b/></a>",
        true
    ));
    assert!(!xml_matches(
        "<a><b/><!-- foo --></a>",
        "<a><b/></a>",
        false
    ));
    assert!(!xml_matches("<a x=\"1\"/>", "<a x=\"2\"/>", false));
}

// --- TestXacro ---

const NS: &str = r#"xmlns:xacro="http://www.ros.org/wiki/xacro""#;

#[test]
fn invalid_property_name() {
    assert_raises(&format!(
        r#"<a {NS}><xacro:property name="invalid.name"/></a>"#
    ));
}

#[test]
fn dynamic_macro_names() {
    let src = |var: &str| {
        format!(
            r#"<a {NS}>
  <xacro:macro name="foo"><a>foo</a></xacro:macro>
  <xacro:macro name="bar"><b>bar</b></xacro:macro>
  <xacro:property name="var" value="{var}"/>
  <xacro:call macro="${{var}}"/></a>"#
        )
    };
    assert_matches(&src("foo"), "<a><a>foo</a></a>");
    assert_matches(&src("bar"), "<a><b>bar</b></a>");
}

#[test]
fn dynamic_macro_name_clash() {
    assert_raises(&format!(
        r#"<a {NS}>
  <xacro:macro name="foo"><a name="foo"/></xacro:macro>
  <xacro:macro name="call"><a name="bar"/></xacro:macro>
  <xacro:call macro="foo"/></a>"#
    ));
}

#[test]
fn dynamic_macro_undefined() {
    assert_raises(&format!(r#"<a {NS}><xacro:call macro="foo"/></a>"#));
}

#[test]
fn macro_undefined() {
    assert_raises(&format!(
        r#"<a {NS}><xacro:undefined><foo/><bar/></xacro:undefined></a>"#
    ));
}

#[test]
fn xacro_element() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:macro name="foo" params="name"><xacro:element xacro:name="${{name}}"/></xacro:macro>
  <xacro:foo name="A"/>
  <xacro:foo name="B"/>
</a>"#
        ),
        "<a><A/><B/></a>",
    );
}

#[test]
fn xacro_attribute() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:macro name="foo" params="name value">
  <tag><xacro:attribute name="${{name}}" value="${{value}}"/></tag>
  </xacro:macro>
  <xacro:foo name="A" value="foo"/>
  <xacro:foo name="B" value="bar"/>
</a>"#
        ),
        r#"<a><tag A="foo"/><tag B="bar"/></a>"#,
    );
}

#[test]
fn inorder_processing() {
    assert_matches(
        &format!(
            r#"<xml {NS}>
  <xacro:property name="foo" value="1.0"/>
  <xacro:macro name="m" params="foo"><a foo="${{foo}}"/></xacro:macro>
  <xacro:m foo="1 ${{foo}}"/>
  <!-- now redefining the property and macro -->
  <xacro:property name="foo" value="2.0"/>
  <xacro:macro name="m" params="foo"><b bar="${{foo}}"/></xacro:macro>
  <xacro:m foo="2 ${{foo}}"/>
</xml>"#
        ),
        r#"<xml><a foo="1 1.0"/><b bar="2 2.0"/></xml>"#,
    );
}

#[test]
fn should_replace_before_macroexpand() {
    assert_matches(
        &format!(
            r#"<a {NS}>
<xacro:macro name="inner" params="*the_block">
  <in_the_inner><xacro:insert_block name="the_block" /></in_the_inner>
</xacro:macro>
<xacro:macro name="outer" params="*the_block">
  <in_the_outer><xacro:inner><xacro:insert_block name="the_block" /></xacro:inner></in_the_outer>
</xacro:macro>
<xacro:outer><woot /></xacro:outer></a>"#
        ),
        "<a><in_the_outer><in_the_inner><woot /></in_the_inner></in_the_outer></a>",
    );
}

#[test]
fn evaluate_macro_params_before_body() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:macro name="foo" params="lst">${{lst[-1]}}</xacro:macro>
  <xacro:foo lst="${{[1,2,3]}}"/></a>"#
        ),
        "<a>3</a>",
    );
}

#[test]
fn macro_params_escaped_string() {
    assert_matches(
        &format!(
            r#"<a {NS}>
    <xacro:macro name="foo" params="a='1 -2' c=3"><bar a="${{a}}" c="${{c}}"/></xacro:macro>
    <xacro:foo/></a>"#
        ),
        r#"<a><bar a="1 -2" c="3"/></a>"#,
    );
}

#[test]
fn property_replacement() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:property name="foo" value="42" />
  <the_foo result="${{foo}}" />
</a>"#
        ),
        r#"<a><the_foo result="42"/></a>"#,
    );
}

#[test]
fn property_scope_parent() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:macro name="foo" params="factor">
  <xacro:property name="foo" value="${{21*factor}}" scope="parent"/>
  </xacro:macro>
  <xacro:foo factor="2"/><a foo="${{foo}}"/></a>"#
        ),
        r#"<a><a foo="42"/></a>"#,
    );
}

#[test]
fn property_scope_global() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:macro name="foo" params="factor">
    <xacro:macro name="bar">
      <xacro:property name="foo" value="${{21*factor}}" scope="global"/>
    </xacro:macro>
    <xacro:bar/>
  </xacro:macro>
  <xacro:foo factor="2"/><a foo="${{foo}}"/></a>"#
        ),
        r#"<a><a foo="42"/></a>"#,
    );
}

#[test]
fn math_ignores_spaces() {
    assert_matches(
        r#"<a><f v="${0.9 / 2 - 0.2}" /></a>"#,
        r#"<a><f v="0.25" /></a>"#,
    );
}

/// Adapted: the suite finds its own package; here `xacro` is a folder of the suite's
/// package path.
#[test]
fn substitution_args_find() {
    let suite = Suite::new();
    let package = suite.path().join("packages/xacro");
    std::fs::create_dir_all(package.join("test")).unwrap();
    let x = suite
        .run(r#"<a><f v="$(find xacro)/test/test_xacro.py" /></a>"#, &[])
        .unwrap();
    let expected = format!(
        r#"<a><f v="{}/test/test_xacro.py" /></a>"#,
        package.canonicalize().unwrap().display()
    );
    assert_xml(&x.urdf, &expected, false);
}

#[test]
fn substitution_args_arg() {
    assert_xml(
        &quick(r#"<a><f v="$(arg sub_arg)" /></a>"#, &["sub_arg:=my_arg"]),
        r#"<a><f v="my_arg" /></a>"#,
        false,
    );
}

#[test]
fn escaping_dollar_braces() {
    assert_matches(
        r#"<a b="$${foo}" c="$$${foo}" d="text $${foo}" e="text $$${foo}" f="$$(pwd)" />"#,
        r#"<a b="${foo}" c="$${foo}" d="text ${foo}" e="text $${foo}" f="$(pwd)" />"#,
    );
}

#[test]
fn just_a_dollar_sign() {
    let src = r#"<a b="$" c="text $" d="text $ text"/>"#;
    assert_matches(src, src);
}

#[test]
fn multiple_insert_blocks() {
    assert_matches(
        &format!(
            r#"<a {NS}>
<xacro:macro name="foo" params="*block">
  <xacro:insert_block name="block" />
  <xacro:insert_block name="block" />
</xacro:macro>
<xacro:foo>
  <a_block />
</xacro:foo>
</a>"#
        ),
        "<a><a_block /><a_block /></a>",
    );
}

#[test]
fn multiple_blocks() {
    // Both orders of the blocks.
    for (a, b) in [("1", "2"), ("2", "1")] {
        assert_matches(
            &format!(
                r#"<a {NS}>
<xacro:macro name="foo" params="*block{a} *block{b}">
  <xacro:insert_block name="block1" />
  <xacro:insert_block name="block2" />
</xacro:macro>
<xacro:foo>
  <block1/>
  <block2/>
</xacro:foo>
</a>"#
            ),
            &format!("<a><block{a}/><block{b}/></a>"),
        );
    }
}

#[test]
fn integer_stays_integer() {
    assert_matches(
        &format!(
            r#"<a {NS}>
<xacro:macro name="m" params="num">
  <test number="${{num}}" />
</xacro:macro>
<xacro:m num="100" />
</a>"#
        ),
        r#"<a><test number="100" /></a>"#,
    );
}

#[test]
fn insert_block_property() {
    assert_matches(
        &format!(
            r#"<a {NS}>
<xacro:macro name="bar">bar</xacro:macro>
<xacro:property name="val" value="2" />
<xacro:property name="some_block">
  <some_block attr="${{val}}"><xacro:bar/></some_block>
</xacro:property>
<foo>
  <xacro:insert_block name="some_block" />
</foo>
</a>"#
        ),
        r#"<a><foo><some_block attr="2">bar</some_block></foo></a>"#,
    );
}

const NS_NEW: &str = r#"xmlns:xacro="http://www.ros.org/xacro""#;

#[test]
fn include() {
    assert_matches(
        &format!(r#"<a {NS_NEW}><xacro:include filename="include1.xml" /></a>"#),
        "<a><inc1/></a>",
    );
}

#[test]
fn include_glob() {
    for pattern in ["*", "?", "[1-2]"] {
        assert_matches(
            &format!(r#"<a {NS_NEW}><xacro:include filename="include{pattern}.xml"/></a>"#),
            "<a><inc1/><inc2/></a>",
        );
    }
}

#[test]
fn include_glob_matching_nothing_warns() {
    let (result, warnings) = with_warnings(&format!(
        r#"<a {NS_NEW}><xacro:include filename="nothing*.xml"/></a>"#
    ));
    assert_xml(&result, "<a/>", false);
    assert!(warnings.contains("matched no files"), "{warnings}");
}

#[test]
fn include_nonexistent() {
    assert_raises(&format!(
        r#"<a {NS_NEW}><xacro:include filename="include-nada.xml" /></a>"#
    ));
}

#[test]
fn include_deprecated() {
    // A plain <include> with content is not xacro's, and is kept without a warning.
    let src = r#"<a><include filename="nada"><tag/></include></a>"#;
    let (result, warnings) = with_warnings(src);
    assert_xml(&result, src, false);
    assert_eq!(warnings, "");
}

#[test]
fn include_from_variable() {
    assert_matches(
        &format!(
            r#"<a {NS_NEW}>
        <xacro:property name="file" value="include1.xml"/>
        <xacro:include filename="${{file}}" /></a>"#
        ),
        "<a><inc1/></a>",
    );
}

#[test]
fn include_recursive() {
    assert_matches(
        &format!(
            r#"<a {NS_NEW}>
    <xacro:include filename="include1.xml"/>
    <xacro:include filename="./include1.xml"/>
    <xacro:include filename="subdir/include-recursive.xacro"/>
</a>"#
        ),
        "<a><inc1/><inc1/><subdir_inc1/><subdir_inc1/><inc1/></a>",
    );
}

#[test]
fn include_with_namespace() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:property name="var" value="main"/>
  <xacro:include filename="include1.xacro" ns="A"/>
  <xacro:include filename="include2.xacro" ns="B"/>
  <xacro:A.foo/><xacro:B.foo/>
  <main var="${{var}}" A="${{2*A.var}}" B="${{B.var+1}}"/>
</a>"#
        ),
        r#"<a><inc1/><inc2/><main var="main" A="2" B="3"/></a>"#,
    );
}

/// A macro of a file included with `ns` sees that file's properties and macros.
#[test]
fn macro_has_new_scope() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:include filename="include3.xacro" ns="C"/><xacro:C.foo/>
</a>"#
        ),
        r#"<a><inc3 included="inner"/><inner/></a>"#,
    );
}

/// `scope="parent"` in a file included with `ns` sets the property in the including
/// file's scope (A.xacro includes B.xacro as B).
#[test]
fn property_scope_parent_namespaced() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:property name="prop" value="root"/>
  <xacro:include filename="A.xacro" ns="A"/>
  <root prop="${{prop}}" A.prop="${{A.prop}}" A.B.prop="${{A.B.prop}}"/>
</a>"#
        ),
        r#"<a><A prop="B"/><root prop="root" A.prop="B" A.B.prop="b"/></a>"#,
    );
}

#[test]
fn boolean_if_statement() {
    assert_matches(
        &format!(
            r#"<robot {NS}>
  <xacro:if value="false">
    <a />
  </xacro:if>
  <xacro:if value="true">
    <b />
  </xacro:if>
</robot>"#
        ),
        "<robot><b /></robot>",
    );
}

#[test]
fn invalid_if_statement() {
    assert_raises(&format!(
        r#"<a {NS}><xacro:if value="nonsense"><foo/></xacro:if></a>"#
    ));
}

#[test]
fn integer_if_statement() {
    assert_matches(
        &format!(
            r#"<robot {NS}>
  <xacro:if value="${{0*42}}"><a /></xacro:if>
  <xacro:if value="0"><b /></xacro:if>
  <xacro:if value="${{0}}"><c /></xacro:if>
  <xacro:if value="${{1*2+3}}"><d /></xacro:if>
</robot>"#
        ),
        "<robot><d /></robot>",
    );
}

#[test]
fn float_if_statement() {
    assert_matches(
        &format!(
            r#"<robot {NS}>
  <xacro:if value="${{3*0.0}}"><a /></xacro:if>
  <xacro:if value="${{3*0.1}}"><b /></xacro:if>
</robot>"#
        ),
        "<robot><b /></robot>",
    );
}

#[test]
fn property_if_statement() {
    assert_matches(
        &format!(
            r#"<robot {NS}>
  <xacro:property name="condT" value="${{True}}"/>
  <xacro:property name="condF" value="${{False}}"/>
  <xacro:if value="${{condF}}"><a /></xacro:if>
  <xacro:if value="${{condT}}"><b /></xacro:if>
  <xacro:if value="${{True}}"><c /></xacro:if>
</robot>"#
        ),
        "<robot><b /><c /></robot>",
    );
}

#[test]
fn consecutive_if() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:if value="1"><xacro:if value="0"><a>bar</a></xacro:if></xacro:if>
</a>"#
        ),
        "<a/>",
    );
}

#[test]
fn equality_expression_in_if_statement() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:property name="var" value="useit"/>
  <xacro:if value="${{var == 'useit'}}"><foo>bar</foo></xacro:if>
  <xacro:if value="${{'use' in var}}"><bar>foo</bar></xacro:if>
</a>"#
        ),
        "<a><foo>bar</foo><bar>foo</bar></a>",
    );
}

#[test]
fn no_evaluation() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:property name="xyz" value="5 -2"/>
  <foo>${{xyz}}</foo>
</a>"#
        ),
        "<a><foo>5 -2</foo></a>",
    );
}

#[test]
fn math_expressions() {
    assert_matches(
        &format!(r#"<a {NS}><foo function="${{1. + sin(pi)}}"/></a>"#),
        r#"<a><foo function="1.0"/></a>"#,
    );
}

#[test]
fn consider_non_elements_if() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:if value="1"><!-- comment --> text <b>bar</b></xacro:if>
</a>"#
        ),
        "<a><!-- comment --> text <b>bar</b></a>",
    );
}

#[test]
fn consider_non_elements_block() {
    assert_matches(
        &format!(
            r#"<a {NS}>
<xacro:macro name="foo" params="*block">
  <!-- comment -->
  foo
  <xacro:insert_block name="block" />
</xacro:macro>
<xacro:foo>
  <!-- ignored comment -->
  ignored text
  <a_block />
</xacro:foo>
</a>"#
        ),
        "<a><!-- comment -->\n  foo\n  <a_block /></a>",
    );
}

#[test]
fn ignore_xacro_comments() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <!-- A -->

  <!-- ignore multiline comments before any xacro tag -->
  <!-- ignored -->
  <xacro:property name="foo" value="1"/>
  <!-- ignored -->
  <xacro:if value="1"><!-- B --></xacro:if>
  <!-- ignored -->
  <xacro:macro name="foo"><!-- C --></xacro:macro>
  <!-- ignored -->
  <xacro:foo/>
</a>"#
        ),
        "<a><!-- A --><!-- B --><!-- C --></a>",
    );
}

#[test]
fn recursive_evaluation() {
    assert_matches(
        &format!(
            r#"<robot {NS}>
  <xacro:property name="a" value=" 42 "/>
  <xacro:property name="a2" value="${{ 2 * a }}"/>
  <a doubled="${{a2}}"/>
</robot>"#
        ),
        r#"<robot><a doubled="84"/></robot>"#,
    );
}

#[test]
fn recursive_evaluation_wrong_order() {
    assert_matches(
        &format!(
            r#"<robot {NS}>
  <xacro:property name="a2" value="${{2*a}}"/>
  <xacro:property name="a" value="42"/>
  <a doubled="${{a2}}"/>
</robot>"#
        ),
        r#"<robot><a doubled="84"/></robot>"#,
    );
}

#[test]
fn recursive_definition() {
    assert_raises(&format!(
        r#"<robot {NS}>
  <xacro:property name="a" value="${{a2}}"/>
  <xacro:property name="a2" value="${{2*a}}"/>
  <a doubled="${{a2}}"/>
</robot>"#
    ));
}

#[test]
fn multiple_recursive_evaluation() {
    assert_matches(
        &format!(
            r#"<robot {NS}>
  <xacro:property name="a" value="1"/>
  <xacro:property name="b" value="2"/>
  <xacro:property name="c" value="3"/>
  <xacro:property name="product" value="${{a*b*c}}"/>
  <answer product="${{product}}"/>
</robot>"#
        ),
        r#"<robot><answer product="6"/></robot>"#,
    );
}

#[test]
fn multiple_definition_and_evaluation() {
    assert_matches(
        &format!(
            r#"<robot {NS}>
  <xacro:property name="a" value="42"/>
  <xacro:property name="b" value="${{a}}"/>
  <xacro:property name="b" value="${{-a}}"/>
  <xacro:property name="b" value="${{a}}"/>
  <answer b="${{b}} ${{b}} ${{b}}"/>
</robot>"#
        ),
        r#"<robot><answer b="42 42 42"/></robot>"#,
    );
}

#[test]
fn transitive_evaluation() {
    assert_matches(
        &format!(
            r#"<robot {NS}>
  <xacro:property name="a" value="42"/>
  <xacro:property name="b" value="${{a}}"/>
  <xacro:property name="c" value="${{b}}"/>
  <xacro:property name="d" value="${{c}}"/>
  <answer d="${{d}}"/>
</robot>"#
        ),
        r#"<robot><answer d="42"/></robot>"#,
    );
}

#[test]
fn multi_tree_evaluation() {
    assert_matches(
        &format!(
            r#"<robot {NS}>
  <xacro:property name="a" value="42"/>
  <xacro:property name="b" value="2.1"/>
  <xacro:property name="c" value="${{a}}"/>
  <xacro:property name="d" value="${{b}}"/>
  <xacro:property name="f" value="${{c*d}}"/>
  <answer f="${{f}}"/>
</robot>"#
        ),
        r#"<robot><answer f="88.2"/></robot>"#,
    );
}

#[test]
fn from_issue() {
    assert_matches(
        &format!(
            r#"<robot {NS}>
  <xacro:property name="x" value="42"/>
  <xacro:property name="wheel_width" value="${{x}}"/>
  <link name="my_link">
    <origin xyz="0 0 ${{wheel_width/2}}"/>
  </link>
</robot>"#
        ),
        r#"<robot><link name="my_link"><origin xyz="0 0 21.0"/></link></robot>"#,
    );
}

#[test]
fn recursive_bad_math() {
    assert_raises(&format!(
        r#"<robot {NS}>
  <xacro:property name="x" value="0"/>
  <tag badness="${{1/x}}"/>
</robot>"#
    ));
}

const FIXED_LINK: &str = r#"<xacro:macro name="fixed_link" params="parent_link:=base_link child_link *joint_pose">
    <link name="${child_link}"/>
    <joint name="${child_link}_joint" type="fixed">
      <xacro:insert_block name="joint_pose" />
      <parent link="${parent_link}"/>
      <child link="${child_link}" />
    </joint>
  </xacro:macro>"#;

#[test]
fn default_param() {
    assert_matches(
        &format!(
            r#"<robot {NS}>
  {FIXED_LINK}
  <xacro:fixed_link child_link="foo">
    <origin xyz="0 0 0" rpy="0 0 0" />
  </xacro:fixed_link >
</robot>"#
        ),
        r#"<robot>
  <link name="foo"/>
  <joint name="foo_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <parent link="base_link"/>
    <child link="foo"/>
  </joint>
</robot>"#,
    );
}

#[test]
fn default_param_override() {
    assert_matches(
        &format!(
            r#"<robot {NS}>
  {FIXED_LINK}
  <xacro:fixed_link child_link="foo" parent_link="bar">
    <origin xyz="0 0 0" rpy="0 0 0" />
  </xacro:fixed_link >
</robot>"#
        ),
        r#"<robot>
  <link name="foo"/>
  <joint name="foo_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <parent link="bar"/>
    <child link="foo"/>
  </joint>
</robot>"#,
    );
}

#[test]
fn param_missing() {
    let missing = FIXED_LINK.replace("parent_link:=base_link", "parent_link");
    assert_raises(&format!(
        r#"<robot {NS}>
  {missing}
  <xacro:fixed_link child_link="foo">
    <origin xyz="0 0 0" rpy="0 0 0" />
  </xacro:fixed_link >
</robot>"#
    ));
}

const DEFAULT_ARG: &str = r#"<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="foo" default="2"/>
  <link name="my_link">
    <origin xyz="0 0 $(arg foo)"/>
  </link>
</robot>"#;

#[test]
fn default_arg() {
    assert_matches(
        DEFAULT_ARG,
        r#"<robot><link name="my_link"><origin xyz="0 0 2"/></link></robot>"#,
    );
}

#[test]
fn default_arg_override() {
    assert_xml(
        &quick(DEFAULT_ARG, &["foo:=4"]),
        r#"<robot><link name="my_link"><origin xyz="0 0 4"/></link></robot>"#,
        false,
    );
}

#[test]
fn default_arg_missing() {
    assert_raises(&format!(r#"<a {NS}><a arg="$(arg foo)"/></a>"#));
}

#[test]
fn default_arg_empty() {
    assert_matches(
        &format!(r#"<a {NS}><xacro:arg name="foo" default=""/>$(arg foo)</a>"#),
        "<a/>",
    );
}

#[test]
fn iterable_literals_plain() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:property name="list" value="[0, 1+1, 2]"/>
  <xacro:property name="tuple" value="(0,1+1,2)"/>
  <xacro:property name="dict" value="{{'a':0, 'b':1+1, 'c':2}}"/>
  <a list="${{list}}" tuple="${{tuple}}" dict="${{dict}}"/>
</a>"#
        ),
        r#"<a><a list="[0, 1+1, 2]" tuple="(0,1+1,2)" dict="{'a':0, 'b':1+1, 'c':2}"/></a>"#,
    );
}

#[test]
fn iterable_literals_eval() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:property name="list" value="${{[0, 1+1, 2]}}"/>
  <xacro:property name="tuple" value="${{(0,1+1,2)}}"/>
  <xacro:property name="dic" value="${{dict(a=0, b=1+1, c=2)}}"/>
  <a list="${{list}}" tuple="${{tuple}}" dict="${{dic}}"/>
</a>"#
        ),
        r#"<a><a list="[0, 2, 2]" tuple="(0, 2, 2)" dict="{'a': 0, 'c': 2, 'b': 2}"/></a>"#,
    );
}

#[test]
fn literals_eval() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:property name="f" value="1.23"/>
  <xacro:property name="i" value="123"/>
  <xacro:property name="s" value="1_2_3"/>
  float=${{f+1}} int=${{i+1}} string=${{s}}
</a>"#
        ),
        "<a>float=2.23 int=124 string=1_2_3</a>",
    );
}

/// Elements without the xacro prefix are not xacro's, whatever their names.
#[test]
fn enforce_xacro_ns() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <arg name="foo" value="bar"/>
  <include filename="foo"/>
</a>"#
        ),
        r#"<a><arg name="foo" value="bar"/><include filename="foo"/></a>"#,
    );
}

#[test]
fn issue_68_numeric_arg() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:arg name="foo" default="0.5"/>
  <xacro:property name="prop" value="$(arg foo)" />
  <a prop="${{prop-0.3}}"/>
</a>"#
        ),
        r#"<a><a prop="0.2"/></a>"#,
    );
}

#[test]
fn transitive_arg_evaluation() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:arg name="foo" default="0.5"/>
  <xacro:arg name="bar" default="$(arg foo)"/>
  <xacro:property name="prop" value="$(arg bar)" />
  <a prop="${{prop-0.3}}"/>
</a>"#
        ),
        r#"<a><a prop="0.2"/></a>"#,
    );
}

#[test]
fn macro_name_with_colon() {
    let (result, warnings) = with_warnings(&format!(
        r#"<a {NS}>
        <xacro:macro name="xacro:my_macro"><foo/></xacro:macro>
        <xacro:my_macro/>
        </a>"#
    ));
    assert_xml(&result, "<a><foo/></a>", false);
    assert!(
        warnings.contains("macro names must not contain prefix 'xacro:'"),
        "{warnings}"
    );
}

#[test]
fn overwrite_globals() {
    let (result, warnings) = with_warnings(&format!(
        r#"<a {NS}><xacro:property name="pi"  value="3.14"/></a>"#
    ));
    assert_xml(&result, "<a/>", false);
    assert!(
        warnings.contains("redefining global symbol: pi"),
        "{warnings}"
    );
}

#[test]
fn no_double_evaluation() {
    assert_matches(
        &format!(
            r#"<a {NS_NEW}>
  <xacro:macro name="foo" params="a b:=${{a}} c:=$${{a}}"> a=${{a}} b=${{b}} c=${{c}} </xacro:macro>
  <xacro:property name="a" value="1"/>
  <xacro:property name="d" value="$${{a}}"/>
  <d d="${{d}}"><xacro:foo a="2"/></d>
</a>"#
        ),
        r#"<a><d d="${a}"> a=2 b=1 c=${a} </d></a>"#,
    );
}

#[test]
fn property_forwarding() {
    for forward in ["", "|", "|6"] {
        assert_matches(
            &format!(
                r#"<a {NS}>
        <xacro:property name="arg" value="42"/>
        <xacro:macro name="foo" params="arg:=^{forward}">${{arg}}</xacro:macro>
        <xacro:foo/>
        </a>"#
            ),
            "<a>42</a>",
        );
    }
}

#[test]
fn extension_in_expression() {
    assert_xml(
        &quick(
            &format!(r#"<a {NS}>${{2*'$(arg var)'}}</a>"#),
            &["var:=xacro"],
        ),
        "<a>xacroxacro</a>",
        false,
    );
}

#[test]
fn expression_in_extension() {
    assert_xml(
        &quick(
            &format!(r#"<a {NS}>$(arg ${{'v'+'ar'}})</a>"#),
            &["var:=xacro"],
        ),
        "<a>xacro</a>",
        false,
    );
}

#[test]
fn target_namespace() {
    assert_matches(
        &format!(r#"<a {NS} xacro:targetNamespace="http://www.ros.org"/>"#),
        r#"<a xmlns="http://www.ros.org"/>"#,
    );
}

#[test]
fn target_namespace_only_from_root() {
    assert_matches(
        &format!(r#"<a {NS}><b xacro:targetNamespace="http://www.ros.org"/></a>"#),
        "<a><b/></a>",
    );
}

#[test]
fn include_lazy() {
    assert_matches(
        &format!(
            r#"<a {NS_NEW}>
        <xacro:if value="false"><xacro:include filename="non-existent"/></xacro:if></a>"#
        ),
        "<a/>",
    );
}

#[test]
fn issue_63_fixed_with_inorder_processing() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:arg name="has_stuff" default="false"/>
  <xacro:if value="$(arg has_stuff)">
    <xacro:include file="$(find nonexistent_package)/stuff.urdf" />
  </xacro:if>
</a>"#
        ),
        "<a/>",
    );
}

/// Adapted: the last call gives `$(dirname)` (this file's folder), where the suite gives
/// `$(cwd)` (its working folder, which is that folder).
#[test]
fn include_from_macro() {
    assert_matches(
        &format!(
            r#"<a {NS_NEW}>
      <xacro:macro name="foo" params="file:=include1.xml"><xacro:include filename="${{file}}"/></xacro:macro>
      <xacro:foo/>
      <xacro:foo file="${{xacro.abs_filename('include1.xml')}}"/>
      <xacro:include filename="subdir/foo.xacro"/>
      <xacro:foo file="$(dirname)/subdir/include1.xml"/>
    </a>"#
        ),
        "<a><inc1/><inc1/><subdir_inc1/><subdir_inc1/></a>",
    );
}

#[test]
fn yaml_support() {
    for dotted in [false, true] {
        let (file, m) = if dotted {
            ("settings.arms[type].file", "settings.arms[type].macro")
        } else {
            (
                "settings['arms'][type]['file']",
                "settings['arms'][type]['macro']",
            )
        };
        for (arg, tag) in [("inc1", "inc1"), ("inc2", "inc2")] {
            let src = format!(
                r#"<a {NS}>
  <xacro:property name="settings" value="${{load_yaml('settings.yaml')}}"/>
  <xacro:property name="type" value="$(arg type)"/>
  <xacro:include filename="${{{file}}}"/>
  <xacro:call macro="${{{m}}}"/>
</a>"#
            );
            assert_xml(
                &quick(&src, &[&format!("type:={arg}")]),
                &format!("<a><{tag}/></a>"),
                false,
            );
        }
    }
}

#[test]
fn yaml_support_dotted_key_error() {
    assert_raises(&format!(
        r#"<a {NS}>
  <xacro:property name="settings" value="${{load_yaml('settings.yaml')}}"/>
  <xacro:property name="bar" value="${{settings.baz}}"/>
  ${{bar}}
</a>"#
    ));
}

#[test]
fn yaml_support_dotted_arith() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:property name="settings" value="${{load_yaml('settings.yaml')}}"/>
  <xacro:property name="bar" value="${{settings.arms.inc2.props.port + 1}}"/>
  ${{bar}}
</a>"#
        ),
        "<a>4243</a>",
    );
}

#[test]
fn yaml_support_key_in_dict() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:property name="settings" value="${{load_yaml('settings.yaml')}}"/>
  ${{'arms' in settings}} ${{'baz' in settings}}
</a>"#
        ),
        "<a>True False</a>",
    );
}

#[test]
fn yaml_support_list_of_x() {
    assert_matches(
        &format!(
            r#"<a {NS}>
      <xacro:property name="list" value="${{load_yaml('list.yaml')}}"/>
      ${{list[0][1]}} ${{list[1][0]}} ${{list[2].a.A}} ${{list[2].a.B[0]}} ${{list[2].a.B[1]}} ${{list[2].b[0]}}
    </a>"#
        ),
        "<a>A2 B1 1 2 3 4</a>",
    );
}

#[test]
fn yaml_custom_constructors() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:property name="values" value="${{load_yaml('constructors.yaml')}}"/>
  <values a="${{values.a}}" b="${{values.b}}" c="${{values.c}}"/>
</a>"#
        ),
        &format!(
            r#"<a><values a="{}" b="{}" c="42"/></a>"#,
            std::f64::consts::PI,
            0.5 * std::f64::consts::PI
        ),
    );
}

#[test]
fn yaml_custom_constructors_illegal_expr() {
    for file in ["constructors_bad1.yaml", "constructors_bad2.yaml"] {
        assert_raises(&format!(
            r#"<a {NS}>
  <xacro:property name="values" value="${{load_yaml('{file}')}}"/>
  <values a="${{values.a}}" />
</a>"#
        ));
    }
}

#[test]
fn macro_default_param_evaluation_order() {
    assert_matches(
        &format!(
            r#"<a {NS}>
<xacro:macro name="foo" params="arg:=${{2*foo}}">
    <xacro:property name="foo" value="-"/>
    <f val="${{arg}}"/>
</xacro:macro>
<xacro:property name="foo" value="${{3*7}}"/>
<xacro:foo/>
<xacro:property name="foo" value="*"/>
<xacro:foo/>
</a>"#
        ),
        r#"<a><f val="42"/><f val="**"/></a>"#,
    );
}

#[test]
fn default_property() {
    assert_matches(
        &format!(
            r#"<a {NS_NEW}>
            <xacro:property name="prop" default="false"/>
            <xacro:unless value="${{prop}}">
                <foo/>
                <xacro:property name="prop" value="true"/>
            </xacro:unless>

            <!-- second foo should be ignored -->
            <xacro:unless value="${{prop}}">
                <foo/>
                <xacro:property name="prop" value="true"/>
            </xacro:unless>
        </a>"#
        ),
        "<a><foo/></a>",
    );
}

#[test]
fn unicode_literal_parsing() {
    assert_matches(&format!("<a {NS}>🍔 </a>"), "<a>🍔 </a>");
}

#[test]
fn unicode_property() {
    assert_matches(
        &format!("<a {NS}>\n<xacro:property name=\"burger\" value=\"🍔\"/>\n${{burger}}</a>"),
        "<a>🍔</a>",
    );
}

#[test]
fn unicode_property_attribute() {
    assert_matches(
        &format!(
            "<a {NS}>\n<xacro:property name=\"burger\" value=\"🍔\"/>\n<b c=\"${{burger}}\"/></a>"
        ),
        "<a><b c=\"🍔\"/></a>",
    );
}

#[test]
fn unicode_property_block() {
    assert_matches(
        &format!(
            "<a {NS}>\n<xacro:property name=\"burger\">\n🍔\n</xacro:property>\n<xacro:insert_block name=\"burger\"/></a>"
        ),
        "<a>🍔</a>",
    );
}

#[test]
fn unicode_conditional() {
    assert_matches(
        &format!(
            "<a {NS}>\n<xacro:property name=\"burger\" value=\"🍔\"/>\n<xacro:if value=\"${{burger == u'🍔'}}\">\n🍟\n</xacro:if>\n</a>"
        ),
        "<a>🍟</a>",
    );
}

#[test]
fn unicode_macro() {
    assert_matches(
        &format!(
            "<a {NS}>\n<xacro:macro name=\"burger\" params=\"how_many\">\n${{u'🍔' * how_many}}\n</xacro:macro>\n<xacro:burger how_many=\"4\"/>\n</a>"
        ),
        "<a>🍔🍔🍔🍔</a>",
    );
}

#[test]
fn unicode_file() {
    let suite = Suite::new();
    let x = expand(&suite.path().join("emoji.xacro"), &[], &[]).unwrap();
    assert_xml(&x.urdf, "<robot>🍔</robot>", false);
}

#[test]
fn invalid_syntax() {
    for src in [
        "<a>a${</a>",
        "<a>${b</a>",
        "<a>${{}}</a>",
        "<a>a$(</a>",
        "<a>$(b</a>",
    ] {
        assert_raises(src);
    }
}

/// ROS 2: a plain `<foo/>` is never a macro call, whatever macros are defined.
#[test]
fn macro_name_clash() {
    assert_matches(
        &format!(r#"<a {NS}><xacro:macro name="foo"><bar/></xacro:macro><foo/></a>"#),
        "<a><foo/></a>",
    );
}

/// An error inside nested macros names each macro, innermost first (xacro's "when
/// instantiating macro" trace).
#[test]
fn macro_call_trace() {
    let error = assert_raises(&format!(
        r#"<a {NS}><xacro:include filename="raise.xacro"/><xacro:outer/></a>"#
    ));
    let inner = error.find("macro 'inner'").expect(&error);
    let outer = error.find("macro 'outer'").expect(&error);
    assert!(inner < outer, "{error}");
    assert!(error.contains("undefined"), "{error}");
}

/// `${xacro.print_location()}` prints where it is, and expands to nothing.
#[test]
fn print_location() {
    let suite = Suite::new();
    let x = expand(&suite.path().join("location.xacro"), &[], &[]).unwrap();
    assert_xml(&x.urdf, "<a/>", false);
    assert!(
        x.warnings.join("\n").contains("location.xacro"),
        "{:?}",
        x.warnings
    );
}

/// `<xacro:eval-comments/>` evaluates the comments after it, until an element or text
/// that is not whitespace; `value="false"` turns it off.
#[test]
fn eval_comments() {
    let head = format!(r#"<a {NS}><xacro:property name="name" value="foo"/>"#);
    let original = "<!-- ${name} -->";
    let processed = "<!-- foo -->";
    let enabler = "<xacro:eval-comments/>";
    let disabler = r#"<xacro:eval-comments value="false"/>"#;
    for enable in ["", enabler] {
        for text in ["", "text", " ", "<tag/>", disabler] {
            let src = format!("{head}{enable}{original}{text}{original}</a>");
            let first = if enable.is_empty() {
                original
            } else {
                processed
            };
            let second = if !enable.is_empty() && text.trim().is_empty() {
                processed
            } else {
                original
            };
            let shown = if text == disabler { "" } else { text };
            assert_matches(&src, &format!("<a>{first}{shown}{second}</a>"));
        }
    }
}

/// `xacro.message`, `xacro.warning` and `xacro.error` print their arguments and expand to
/// nothing; `xacro.fatal` stops with them.
#[test]
fn message_functions() {
    let (result, warnings) = with_warnings(&format!(
        r#"<a {NS}>${{xacro.message('hello', 42)}}${{xacro.warning('careful')}}${{xacro.error('bad', print_location=False)}}</a>"#
    ));
    assert_xml(&result, "<a/>", false);
    assert!(warnings.contains("hello 42"), "{warnings}");
    assert!(
        warnings.contains("careful") && warnings.contains("test.xacro"),
        "{warnings}"
    );
    assert!(warnings.contains("bad"), "{warnings}");
    let error = assert_raises(&format!(r#"<a {NS}>${{xacro.fatal('stop', 'here')}}</a>"#));
    assert!(error.contains("stop here"), "{error}");
}

/// `xacro.tokenize(text, sep=',; ', skip_empty=True)`.
#[test]
fn tokenize() {
    assert_matches(
        &format!(
            r#"<a {NS}>${{xacro.tokenize('a, b;c  d')}} ${{xacro.tokenize('a,,b', sep=',', skip_empty=False)}}</a>"#
        ),
        "<a>['a', 'b', 'c', 'd'] ['a', '', 'b']</a>",
    );
}
