//! ros/xacro's own test suite (`test/test_xacro.py`, BSD licence, Copyright (c) 2015 Open
//! Source Robotics Foundation and (c) 2013 Willow Garage), ported case by case: each test
//! here keeps the name, the input and the expected output of the Python test it ports,
//! and compares them as that suite's `xml_matches` does (whitespace-only text ignored,
//! text compared with whitespace collapsed, numbers to 1e-9, dicts in any order).
//!
//! The files the suite includes are its own (xacro 2.2.0's `test/`), in
//! `tests/ros_xacro_files/` with their licence. Where a test depends on the process (its
//! working folder, for `$(cwd)`) the port says how it is adapted. The tests that do not apply, and why, are
//! listed in the crate's documentation (`lib.rs`, "Conformance").
//!
//! This part: macros, properties, blocks and includes.

mod ros_xacro;

use ros_xacro::*;

#[test]
fn invalid_property_name() {
    assert_raises(&format!(
        r#"<a {NS}><xacro:property name="invalid.name"/></a>"#
    ));
}

#[test]
fn double_underscore_property_name_raises() {
    let error = assert_raises(&format!(r#"<a {NS}><xacro:property name="__hidden"/></a>"#));
    assert!(
        error.contains("Property names must not start with double underscore:__hidden"),
        "{error}"
    );
}

#[test]
fn invalid_property_definitions() {
    for attributes in [
        r#"value="" default="""#,
        r#"value="" remove="true""#,
        r#"default="" remove="true""#,
    ] {
        let error = assert_raises(&format!(
            r#"<a {NS}><xacro:property name="p" {attributes} /> ${{p}} </a>"#
        ));
        assert!(
            error.contains(
                "Property attributes default, value, and remove are mutually exclusive: p"
            ),
            "{error}"
        );
    }
    assert_matches(
        &format!(r#"<a {NS}><xacro:property name="p" default="42" remove="false" /> ${{p}} </a>"#),
        "<a>42</a>",
    );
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
    assert_warns(
        &format!(r#"<a {NS_NEW}><xacro:include filename="nothing*.xml"/></a>"#),
        "<a/>",
        "matched no files",
    );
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
/// file's scope (A.xacro includes B.xacro as B); in a macro of such a file, in the
/// caller's scope, past the namespaces.
#[test]
fn property_scope_parent_namespaced() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:property name="prop" value="root"/>
  <root prop="${{prop}}"/>

  <xacro:include filename="A.xacro" ns="A"/>
  <root prop="${{prop}}" A.prop="${{A.prop}}" A.B.prop="${{A.B.prop}}" />

  <xacro:A.B.set/>
  <root prop="${{prop}}"/>
</a>"#
        ),
        r#"<a>
  <root prop="root"/>
  <A prop="B"/>
  <root A.B.prop="b" A.prop="B" prop="root"/>
  <root prop="macro"/>
</a>"#,
    );
}

#[test]
fn namespace_propagation() {
    assert_matches(
        &format!(r#"<a {NS}><xacro:include filename="include3.xacro" ns="C"/><xacro:C.foo/></a>"#),
        r#"<a><inc3 included="inner"/><inner/></a>"#,
    );
}

#[test]
fn property_resolution_with_namespaced_include() {
    assert_matches(
        &format!(
            r#"<a version="1.0" {NS}>
  <xacro:include filename="./include2.xacro" ns="B"/>
  <xacro:property name="ext" value="main"/>
  <xacro:property name="var" value="main"/>
  <xacro:B.bar arg="${{ext}}"/>
  <xacro:B.bar arg="${{var}}"/>
</a>"#
        ),
        r#"<a version="1.0">
  <a arg="main" ext="main" var="2"/>
  <a arg="main" ext="main" var="2"/>
</a>"#,
    );
}

#[test]
fn property_scope_parent_at_global_scope() {
    assert_warns(
        &format!(r#"<a {NS}><xacro:property name="foo" value="42" scope="parent"/></a>"#),
        "<a/>",
        "no parent scope at global scope",
    );
}

#[test]
fn greedy_property_evaluation() {
    assert_matches(
        &format!(
            r#"<a {NS}>
        <xacro:property name="s" value="AbCd"/>
        <xacro:property name="s" value="${{s.lower()}}" lazy_eval="false"/>
        ${{s}}</a>"#
        ),
        "<a>abcd</a>",
    );
}

#[test]
fn remove_property() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:property name="p" default="1st" />
  <xacro:property name="p" remove="true" />
  <xacro:property name="p" default="2nd" />
  ${{p}}</a>"#
        ),
        "<a>2nd</a>",
    );
}

#[test]
fn macro_params_whitespace_only() {
    assert_matches(
        &format!(
            r#"<a {NS}><xacro:macro name="foo" params=" "><b/></xacro:macro><xacro:foo/></a>"#
        ),
        "<a><b/></a>",
    );
}

#[test]
fn xacro_attribute_non_string_value() {
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:property name="mass" value="2.5"/>
  <tag><xacro:attribute name="mass" value="${{mass}}"/><xacro:attribute name="count" value="${{2 * 3}}"/></tag>
</a>"#
        ),
        r#"<a><tag mass="2.5" count="6"/></a>"#,
    );
}

#[test]
fn xacro_element_attribute_non_string_names() {
    assert_matches(
        &format!(
            r#"<a {NS}><xacro:element xacro:name="${{True}}"><xacro:attribute name="${{False}}" value="1"/></xacro:element></a>"#
        ),
        r#"<a><True False="1"/></a>"#,
    );
}

#[test]
fn xacro_exist_required() {
    assert_raises(&format!(
        r#"<a {NS}><xacro:include filename="non-existent.xacro"/></a>"#
    ));
}

#[test]
fn xacro_exist_optional() {
    assert_matches(
        &format!(r#"<a {NS}><xacro:include filename="non-existent.xacro" optional="True"/></a>"#),
        "<a></a>",
    );
}
