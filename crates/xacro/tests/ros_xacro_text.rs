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
//! This part: namespaces, includes and YAML in expressions, text, errors and messages.

mod ros_xacro;

use ros_xacro::*;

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
    let pi = std::f64::consts::PI;
    assert_matches(
        &format!(
            r#"<a {NS}>
  <xacro:property name="values" value="${{xacro.load_yaml('constructors.yaml')}}"/>
  <values no_tag="${{values.no_tag}}" angles="${{values.angles}}" lengths="${{values.lengths}}"/>
</a>"#
        ),
        &format!(
            r#"<a><values no_tag="42" angles="[{pi:?}, {pi:?}]" lengths="[25.0, 25.0, 25.0, 25.0]"/></a>"#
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

/// `${xacro.print_location()}` prints where it is, and expands to nothing (the suite
/// compares xacro's exact text; this asserts what it names).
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

/// `test_comments`: after `<!-- xacro:eval-comments -->` (or `:on`; `:off` ends it),
/// which is dropped, comments are evaluated until an element or text that is not
/// whitespace.
#[test]
fn comments() {
    let original = "<!-- ${name} -->";
    let processed = "<!-- foo -->";
    let disabler = "<!-- xacro:eval-comments:off -->";
    for enable in [false, true] {
        for suffix in ["", ":on", ":off"] {
            for text in ["", " ", " text ", "<tag/>", disabler] {
                let enabler = if enable {
                    format!("<!-- xacro:eval-comments{suffix} -->")
                } else {
                    String::new()
                };
                let src = format!(
                    r#"<a {NS}>
        <xacro:property name="name" value="foo"/>
        {enabler}{original}{text}{original}</a>"#
                );
                let enabled = enable && suffix != ":off";
                let c1 = if enabled { processed } else { original };
                let c2 = if enabled && text.trim().is_empty() && text != disabler {
                    processed
                } else {
                    original
                };
                let shown = if text == disabler { "" } else { text };
                assert_matches(&src, &format!("<a>{c1}{shown}{c2}</a>"));
            }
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

/// `test_xml_namespace_lifting`: an include in a macro lifts its root's declarations to
/// the element the call's content lands in.
#[test]
fn xml_namespace_lifting() {
    assert_matches(
        &format!(
            r#"<a {NS} xmlns:a="http://www.ros.org/a">
  <xacro:macro name="test">
    <xacro:include filename="namespace.xml"></xacro:include>
  </xacro:macro>
  <xacro:test />
</a>"#
        ),
        r#"<a xmlns:a="http://www.ros.org/a" xmlns:b="http://www.ros.org/b" />"#,
    );
}

/// `test_dynamic_arg_default` and `test_dynamic_arg_specified`.
#[test]
fn dynamic_arg_default() {
    let src = format!(
        r#"<a {NS}>
<xacro:property name="name" value="foo"/>
<xacro:arg name="${{name}}_arg" default="none"/>
$(arg ${{name}}_arg)</a>"#
    );
    assert_xml(&quick(&src, &[]), "<a>none</a>", false);
    assert_xml(&quick(&src, &["foo_arg:=test"]), "<a>test</a>", false);
}

/// `test_xacro_element_attribute_invalid_names`.
#[test]
fn xacro_element_attribute_invalid_names() {
    for body in [
        r#"<xacro:element xacro:name="${1}"/>"#,
        r#"<xacro:element xacro:name="a b"/>"#,
        r#"<xacro:element xacro:name="a&lt;b"/>"#,
        r#"<b><xacro:attribute name="${1}" value="v"/></b>"#,
        r#"<b><xacro:attribute name="a b" value="v"/></b>"#,
    ] {
        assert_raises(&format!("<a {NS}>{body}</a>"));
    }
}

/// `test_empty_extension`.
#[test]
fn empty_extension() {
    let error = assert_raises(r#"<a b="$( )"/>"#);
    assert!(error.contains("Empty substitution arg"), "{error}");
}

#[test]
fn arg_function() {
    assert_matches(
        &format!(r#"<a {NS}><xacro:arg name="foo" default="bar"/>${{xacro.arg('foo')}}</a>"#),
        "<a>bar</a>",
    );
}

#[test]
fn cli_empty_arg_value() {
    let src = format!(r#"<a {NS}><xacro:arg name="foo" default="bar"/>$(arg foo)</a>"#);
    assert_xml(&quick(&src, &["foo:="]), "<a/>", false);
}

#[test]
fn dotify() {
    assert_matches(
        &format!(
            r#"<a {NS_NEW}>
      <xacro:property name="settings" value="${{xacro.dotify(dict(a=1, b=2))}}"/>
      ${{settings.a + settings.b}}
    </a>"#
        ),
        "<a>3</a>",
    );
}

#[test]
fn multiple_dollar_signs() {
    let src = r#"<a b="$$" c="text $$" d="$$5" e="text $$$ text"/>"#;
    assert_matches(src, src);
}

#[test]
fn property_in_comprehension() {
    assert_matches(
        &format!(
            r#"<a {NS}>
          <xacro:property name="abc" value="${{[1,2,3]}}"/>
          <xacro:property name="xyz" value="${{[abc[i]*abc[i] for i in [0,1,2]]}}"/>
          ${{xyz}}
        </a>"#
        ),
        "<a>[1, 4, 9]</a>",
    );
}

#[test]
fn redefine_global_symbol() {
    assert_warns(
        &format!(r#"<a {NS}><xacro:property name="str" value="sin"/>${{str}}</a>"#),
        "<a>sin</a>",
        "redefining global symbol: str",
    );
}

#[test]
fn restricted_builtins() {
    assert_raises(&format!(r#"<a {NS}>${{__import__('math')}}</a>"#));
    assert_raises(&format!(
        r#"<a {NS}>
<xacro:macro name="foo" params="arg">
  <xacro:property name="prop" value="${{arg}}"/>
  ${{__import__('math')}}
</xacro:macro>
<xacro:foo/>
</a>"#
    ));
}

#[test]
fn tokenize_keep_empty() {
    assert_matches(
        &format!(
            r#"<a {NS}>${{len(xacro.tokenize('ab   cd ef', sep=' ', skip_empty=False))}}</a>"#
        ),
        "<a>5</a>",
    );
}

#[test]
fn yaml_support_dotted_list_iterator() {
    assert_matches(
        &format!(r#"<a {NS}>${{[2*item.val.x for item in xacro.load_yaml('list2.yaml')]}}</a>"#),
        "<a>[2, 4]</a>",
    );
}

/// Bare `load_yaml`, `abs_filename`, `dotify`, `sorted` and `range` are read with xacro's
/// deprecation warning; `python.NAME` reaches the built-ins.
#[test]
fn deprecated_bare_functions_warn() {
    let (result, warnings) = with_warnings(&format!(
        r#"<a {NS}>${{sorted([2, 1])}} ${{python.sorted([2, 1])}}</a>"#
    ));
    assert_xml(&result, "<a>[1, 2] [1, 2]</a>", false);
    assert_eq!(
        warnings,
        "warning: Using sorted() directly is deprecated. Use python.sorted() instead."
    );
}
