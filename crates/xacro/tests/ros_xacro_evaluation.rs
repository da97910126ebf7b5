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
//! This part: the matcher, conditionals, evaluation, defaults and arguments.

mod ros_xacro;

use ros_xacro::*;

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
fn float_literal_if_statement() {
    assert_matches(
        &format!(
            r#"<robot {NS}>
  <xacro:if value="0.0"><a/></xacro:if>
  <xacro:if value="1.0"><b/></xacro:if>
  <xacro:unless value="0.0"><c/></xacro:unless>
</robot>"#
        ),
        "<robot><b/><c/></robot>",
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
    let error = assert_raises(&format!(
        r#"<robot {NS}>
  <xacro:property name="a" value="${{a2}}"/>
  <xacro:property name="a2" value="${{2*a}}"/>
  <a doubled="${{a2}}"/>
</robot>"#
    ));
    assert!(
        error.contains(
            "circular variable definition: a2 -> a -> a2\nConsider disabling lazy evaluation via lazy_eval=\"false\""
        ),
        "{error}"
    );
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
    assert_warns(
        &format!(
            r#"<a {NS}>
        <xacro:macro name="xacro:my_macro"><foo/></xacro:macro>
        <xacro:my_macro/>
        </a>"#
        ),
        "<a><foo/></a>",
        "macro names must not contain prefix 'xacro:'",
    );
}

#[test]
fn overwrite_globals() {
    assert_warns(
        &format!(r#"<a {NS}><xacro:property name="pi"  value="3.14"/></a>"#),
        "<a/>",
        "redefining global symbol: pi",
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
