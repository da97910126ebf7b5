//! One test per xacro construct, each written from the behaviour that ROS's xacro
//! documents (wiki.ros.org/xacro and the ROS 2 implementation's README): the expansion's
//! elements and attributes, or the error.

use loadplan_testkit::TempDir;
use loadplan_xacro::expand;

const HEAD: &str = r#"<robot name="t" xmlns:xacro="http://www.ros.org/wiki/xacro">"#;

/// Expands `body` (inside a robot element) with `args`; `files` are written beside it.
fn run(body: &str, args: &[(&str, &str)], files: &[(&str, &str)]) -> Result<String, String> {
    let dir = TempDir::new("xacro-construct");
    for (name, text) in files {
        dir.write(name, text);
    }
    let main = dir.write("main.urdf.xacro", format!("{HEAD}\n{body}\n</robot>\n"));
    let args: Vec<(String, String)> = args
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    expand(&main, &args, &[dir.path().to_path_buf()])
        .map(|x| x.urdf)
        .map_err(|e| e.to_string())
}

/// The expansion without its first two lines (declaration, banner), whitespace collapsed.
fn body(text: &str) -> String {
    text.lines()
        .skip(2)
        .map(str::trim)
        .collect::<Vec<_>>()
        .join("")
}

fn ok(body_text: &str) -> String {
    body(&run(body_text, &[], &[]).unwrap_or_else(|e| panic!("{e}")))
}

#[test]
fn properties_are_lazy_scoped_and_typed_as_literals() {
    assert_eq!(
        ok(
            r#"<xacro:property name="w" value="${2*h}"/><xacro:property name="h" value="0.25"/>
              <link name="a" w="${w}" s="${h} m" q="${'x' + str(h)}"/>"#
        ),
        r#"<robot name="t"><link name="a" w="0.5" s="0.25 m" q="x0.25"/></robot>"#
    );
    // A property set in a macro is local, unless scope="parent" or "global".
    assert_eq!(
        ok(r#"<xacro:property name="p" value="outer"/>
              <xacro:macro name="m"><xacro:property name="p" value="inner"/><xacro:property name="q" value="up" scope="parent"/></xacro:macro>
              <xacro:m/><link name="${p}" q="${q}"/>"#),
        r#"<robot name="t"><link name="outer" q="up"/></robot>"#
    );
    // A default does not replace a value already defined.
    assert_eq!(
        ok(
            r#"<xacro:property name="a" value="1"/><xacro:property name="a" default="2"/><xacro:property name="b" default="3"/><link name="${a}${b}"/>"#
        ),
        r#"<robot name="t"><link name="13"/></robot>"#
    );
    let e = run(r#"<xacro:property name="a" value="${b}"/><xacro:property name="b" value="${a}"/><link name="${a}"/>"#, &[], &[]).unwrap_err();
    assert!(
        e.contains("circular variable definition: a -> b -> a"),
        "{e}"
    );
}

#[test]
fn block_properties_are_inserted_where_named() {
    assert_eq!(
        ok(
            r#"<xacro:property name="geom"><box size="1 1 1"/></xacro:property>
              <link name="a"><collision><geometry><xacro:insert_block name="geom"/></geometry></collision></link>"#
        ),
        r#"<robot name="t"><link name="a"><collision><geometry><box size="1 1 1"/></geometry></collision></link></robot>"#
    );
}

#[test]
fn macro_parameters_take_defaults_and_inherit() {
    assert_eq!(
        ok(r#"<xacro:property name="side" value="left"/>
              <xacro:macro name="m" params="a b:=2 side:=^ other:=^|fallback">
                <link name="${a}_${b}_${side}_${other}"/>
              </xacro:macro>
              <xacro:m a="x"/><xacro:m a="y" b="3" side="right"/>"#),
        r#"<robot name="t"><link name="x_2_left_fallback"/><link name="y_3_right_fallback"/></robot>"#
    );
    let e = run(
        r#"<xacro:macro name="m" params="a:=^"><link name="${a}"/></xacro:macro><xacro:m/>"#,
        &[],
        &[],
    )
    .unwrap_err();
    assert!(
        e.contains("inherits (:=^) a property that is not defined"),
        "{e}"
    );
    let e = run(
        r#"<xacro:macro name="m" params="a"><link/></xacro:macro><xacro:m b="1"/>"#,
        &[],
        &[],
    )
    .unwrap_err();
    assert!(e.contains("macro 'm' has no parameter 'b'"), "{e}");
}

#[test]
fn block_parameters_take_one_element_or_the_contents_of_one() {
    assert_eq!(
        ok(r#"<xacro:macro name="m" params="*origin **body">
                <joint name="j"><xacro:insert_block name="origin"/></joint><link name="l"><xacro:insert_block name="body"/></link>
              </xacro:macro>
              <xacro:m><origin xyz="1 2 3"/><stuff><a/><b/></stuff></xacro:m>"#),
        r#"<robot name="t"><joint name="j"><origin xyz="1 2 3"/></joint><link name="l"><a/><b/></link></robot>"#
    );
}

#[test]
fn macros_nest_and_recurse_and_unbounded_recursion_is_an_error() {
    assert_eq!(
        ok(r#"<xacro:macro name="chain" params="n">
                <link name="l${n}"/>
                <xacro:if value="${n > 1}"><xacro:chain n="${n-1}"/></xacro:if>
              </xacro:macro>
              <xacro:macro name="outer"><xacro:macro name="inner"><link name="in"/></xacro:macro><xacro:inner/></xacro:macro>
              <xacro:chain n="3"/><xacro:outer/>"#),
        r#"<robot name="t"><link name="l3"/><link name="l2"/><link name="l1"/><link name="in"/></robot>"#
    );
    let e = run(
        r#"<xacro:macro name="f"><xacro:f/></xacro:macro><xacro:f/>"#,
        &[],
        &[],
    )
    .unwrap_err();
    assert!(e.contains("unbounded recursion"), "{e}");
    assert!(
        e.contains("in macro 'f' called at"),
        "the chain of calls: {e}"
    );
}

#[test]
fn includes_are_relative_found_and_namespaced() {
    let part = format!(
        r#"{HEAD}<xacro:property name="len" value="0.5"/><xacro:macro name="arm" params="n"><link name="arm_${{n}}" l="${{len}}"/></xacro:macro></robot>"#
    );
    let files = [
        ("parts/arm.xacro", part.as_str()),
        ("pkg/package.xml", "<package><name>my_pkg</name></package>"),
        (
            "pkg/urdf/more.xacro",
            &format!(r#"{HEAD}<link name="found"/></robot>"#),
        ),
    ];
    let text = run(
        r#"<xacro:include filename="parts/arm.xacro"/><xacro:arm n="1"/>
           <xacro:include filename="parts/arm.xacro" ns="second"/><xacro:second.arm n="2"/><link name="x" l="${second.len}"/>
           <xacro:include filename="$(find my_pkg)/urdf/more.xacro"/>"#,
        &[],
        &files,
    )
    .unwrap();
    assert_eq!(
        body(&text),
        r#"<robot name="t"><link name="arm_1" l="0.5"/><link name="arm_2" l="0.5"/><link name="x" l="0.5"/><link name="found"/></robot>"#
    );
    let e = run(r#"<xacro:include filename="missing.xacro"/>"#, &[], &[]).unwrap_err();
    assert!(e.contains("cannot include 'missing.xacro'"), "{e}");
    let cyclic = format!(r#"{HEAD}<xacro:include filename="b.xacro"/></robot>"#);
    let back = format!(r#"{HEAD}<xacro:include filename="a.xacro"/></robot>"#);
    let e = run(
        r#"<xacro:include filename="a.xacro"/>"#,
        &[],
        &[("a.xacro", &cyclic), ("b.xacro", &back)],
    )
    .unwrap_err();
    assert!(
        e.contains("cyclic include") && e.contains("included at"),
        "{e}"
    );
}

#[test]
fn arguments_and_substitutions_read_as_roslaunch_reads_them() {
    // SAFETY of the test: the variable is set for this process only and read back here.
    unsafe { std::env::set_var("LOADPLAN_XACRO_TEST", "from_env") };
    let text = run(
        r#"<xacro:arg name="a" default="one"/><xacro:arg name="b" default="$(arg a)_two"/>
           <link name="$(arg a)" b="$(arg b)" e="$(env LOADPLAN_XACRO_TEST)" o="$(optenv LOADPLAN_UNSET fallback)"
                 v="$(eval 1 + 2)" lit="$${not} $$(this)" d="$(dirname)"/>"#,
        &[("a", "given")],
        &[],
    )
    .unwrap();
    let b = body(&text);
    assert!(
        b.starts_with(r#"<robot name="t"><link name="given" b="given_two" e="from_env" o="fallback" v="3" lit="${not} $(this)" d="/"#),
        "{b}"
    );
    let e = run(r#"<link name="$(arg nope)"/>"#, &[("nop", "1")], &[]).unwrap_err();
    assert!(
        e.contains("undefined argument 'nope'") && e.contains("'nop'"),
        "{e}"
    );
}

#[test]
fn yaml_files_are_read_with_indexing_and_attribute_access() {
    let yaml = "limits:\n  j1: {max: !degrees 90}\n  names: [a, b]\n";
    assert_eq!(
        body(&run(
            r#"<xacro:property name="c" value="${xacro.load_yaml('c.yaml')}"/>
               <xacro:property name="d" value="${load_yaml('c.yaml')}"/>
               <link name="${c['limits']['names'][1]}" m="${c.limits.j1.max}" n="${len(d['limits']['names'])}"/>"#,
            &[],
            &[("c.yaml", yaml)],
        )
        .unwrap()),
        r#"<robot name="t"><link name="b" m="1.5707963267948966" n="2"/></robot>"#
    );
}

#[test]
fn conditionals_take_booleans_numbers_and_expressions() {
    assert_eq!(
        ok(r#"<xacro:property name="on" value="true"/>
              <xacro:if value="true"><a/></xacro:if><xacro:if value="0"><b/></xacro:if>
              <xacro:unless value="false"><c/></xacro:unless><xacro:if value="${on and 2 > 1}"><d/></xacro:if>
              <xacro:if value="1"><e/></xacro:if>"#),
        r#"<robot name="t"><a/><c/><d/><e/></robot>"#
    );
    let e = run(r#"<xacro:if value="maybe"><a/></xacro:if>"#, &[], &[]).unwrap_err();
    assert!(e.contains("not a boolean expression"), "{e}");
}

#[test]
fn elements_and_attributes_are_built_with_computed_names() {
    assert_eq!(
        ok(r#"<xacro:property name="tag" value="sphere"/>
              <link name="a"><xacro:attribute name="type" value="${tag}"/><xacro:element xacro:name="${tag}" radius="0.1"/></link>"#),
        r#"<robot name="t"><link name="a" type="sphere"><sphere radius="0.1"/></link></robot>"#
    );
}

#[test]
fn comments_stay_but_for_those_before_xacro_elements_and_the_namespace_goes() {
    let text = run(
        r#"<!-- kept --><link name="a"/>
           <!-- goes with the property --><xacro:property name="p" value="1"/>"#,
        &[],
        &[],
    )
    .unwrap();
    assert!(text.contains("<!-- kept -->"), "{text}");
    assert!(!text.contains("goes with"), "{text}");
    assert!(!text.contains("xmlns:xacro"), "{text}");
}

#[test]
fn what_the_reference_supports_and_this_does_not_is_named() {
    for (body_text, fragment) in [
        (
            r#"<xacro:frobnicate/>"#,
            "<xacro:frobnicate> is neither a xacro construct nor a defined macro",
        ),
        (
            r#"<link name="$(anon x)"/>"#,
            "$(anon ...) is not a substitution",
        ),
        (
            r#"<link name="${undefined_thing}"/>"#,
            "undefined property 'undefined_thing'",
        ),
        (
            r#"<xacro:property name="radius" value="1"/><link name="${radius2}"/>"#,
            "the nearest defined name is 'radius'",
        ),
        (r#"<link name="${1 +}"/>"#, "in ${1 +}"),
    ] {
        let e = run(body_text, &[], &[]).unwrap_err();
        assert!(e.contains(fragment), "{body_text}: {e}");
        assert!(e.contains("main.urdf.xacro:"), "the file and line: {e}");
    }
}

/// A macro parameter's default may hold single-quoted text with spaces, as franka's
/// and Universal Robots' ROS 1 descriptions write it (`xyz:='0 0 0'`): xacro's parameter
/// pattern keeps the quoted part whole, and the value drops its quotes as a property's
/// does. An empty default (`c:=`) is none.
#[test]
fn macro_defaults_hold_quoted_text_with_spaces() {
    assert_eq!(
        ok(
            r#"<xacro:macro name="m" params="a xyz:='0 0 0' rpy:='0 0 ${pi}' n:=2">
                <joint name="${a}_${n}"><origin xyz="${xyz}" rpy="${rpy}"/></joint>
              </xacro:macro>
              <xacro:m a="j"/><xacro:m a="k" xyz="1 2 3"/>"#
        ),
        r#"<robot name="t"><joint name="j_2"><origin xyz="0 0 0" rpy="0 0 3.141592653589793"/></joint><joint name="k_2"><origin xyz="1 2 3" rpy="0 0 3.141592653589793"/></joint></robot>"#
    );
    let e = run(
        r#"<xacro:macro name="m" params="c:="><link name="${c}"/></xacro:macro><xacro:m/>"#,
        &[],
        &[],
    )
    .unwrap_err();
    assert!(
        e.contains("the parameter 'c' is not given and has no default"),
        "{e}"
    );
}

/// Substitutions inside an expression are made before it is evaluated, as xacro does:
/// `${xacro.load_yaml('$(find pkg)/...')}`, franka's ROS 2 form, reads the file found.
#[test]
fn substitutions_inside_an_expression_are_made_first() {
    let yaml = "joint1: {velocity: 2.5}\n";
    assert_eq!(
        body(&run(
            r#"<xacro:arg name="arm" default="fr3"/>
               <xacro:property name="limits" value="${xacro.load_yaml('$(find my_pkg)/$(arg arm)/limits.yaml')}"/>
               <link name="$(arg arm)" v="${limits['joint1']['velocity'] * 2}"/>"#,
            &[],
            &[
                ("pkg/package.xml", "<package><name>my_pkg</name></package>"),
                ("pkg/fr3/limits.yaml", yaml),
            ],
        )
        .unwrap()),
        r#"<robot name="t"><link name="fr3" v="5.0"/></robot>"#
    );
}

/// The methods of Python's `str` that descriptions call, with Python's results (franka's
/// `${xyz.split(' ')[0]}` among them): `split()` on runs of whitespace, `split(sep)` on
/// each separator, empty parts kept.
#[test]
fn string_methods_give_pythons_results() {
    assert_eq!(
        ok(r#"<xacro:property name="xyz" value="0.1 0.2 0.3"/>
              <link x="${xyz.split(' ')[0]}" n="${len('a  b'.split())}" m="${len('a  b'.split(' '))}"
                    s="${' pad '.strip()}" l="${'--x--'.lstrip('-')}" r="${'--x--'.rstrip('-')}"
                    lo="${'ARM'.lower()}" up="${'arm'.upper()}" rep="${'a_b'.replace('_', '-')}"
                    j="${'/'.join(['a', 'b'])}" sw="${'panda_link0'.startswith('panda')}" ew="${'x.stl'.endswith('.dae')}"/>"#),
        r#"<robot name="t"><link x="0.1" n="2" m="3" s="pad" l="x--" r="--x" lo="arm" up="ARM" rep="a-b" j="a/b" sw="True" ew="False"/></robot>"#
    );
    let e = run(r#"<link x="${'a'.nope()}"/>"#, &[], &[]).unwrap_err();
    assert!(e.contains("'str' object has no attribute 'nope'"), "{e}");
}

/// ROS 2's xacro knows its elements by the `xacro:` prefix, whatever URI it is bound to:
/// files that write `xmlns:xacro="http://www.ros.org/xacro"` expand as with the wiki URI.
#[test]
fn the_xacro_prefix_is_read_whatever_its_uri() {
    let dir = TempDir::new("xacro-uri");
    let main = dir.write(
        "main.urdf.xacro",
        r#"<robot name="t" xmlns:xacro="http://www.ros.org/xacro">
  <xacro:property name="n" value="3"/>
  <xacro:macro name="m" params="i"><link name="l${i}"/></xacro:macro>
  <xacro:m i="${n}"/>
</robot>
"#,
    );
    let text = expand(&main, &[], &[]).unwrap().urdf;
    assert_eq!(body(&text), r#"<robot name="t"><link name="l3"/></robot>"#);
}

/// `and`, `or` and `x if c else y` evaluate as Python does: the side or branch not taken
/// is not evaluated, so `${d['k'] if 'k' in d else 0}` reads a dict without the key; a
/// property named `pi` shadows the constant, as xacro's properties shadow its globals.
#[test]
fn conditionals_and_short_circuits_leave_the_other_side_unevaluated() {
    let yaml = "present: 4\n";
    assert_eq!(
        body(&run(
            r#"<xacro:property name="d" value="${load_yaml('d.yaml')}"/>
               <link a="${d['absent'] if 'absent' in d else 0}" b="${d['present'] if 'present' in d else 0}"
                     c="${'absent' in d and d['absent']}" o="${'present' in d or d['absent']}"
                     n="${(1 if True else undefined_name) + (undefined_name if False else 2)}"/>"#,
            &[],
            &[("d.yaml", yaml)],
        )
        .unwrap()),
        r#"<robot name="t"><link a="0" b="4" c="False" o="True" n="3"/></robot>"#
    );
    assert_eq!(
        ok(r#"<xacro:property name="pi" value="3"/><link p="${pi * 2}" e="${e > 2.7}"/>"#),
        r#"<robot name="t"><link p="6" e="True"/></robot>"#
    );
    // What is taken is still evaluated, and its errors are errors.
    let e = run(r#"<link a="${undefined_name if True else 0}"/>"#, &[], &[]).unwrap_err();
    assert!(e.contains("undefined property 'undefined_name'"), "{e}");
}

/// Names xacro refuses: a property name that is not a Python identifier, is a keyword or
/// starts with a double underscore; a macro named `call` or with a `.` in its name.
#[test]
fn names_that_xacro_refuses_are_refused() {
    for (body_text, expected) in [
        (
            r#"<xacro:property name="a-b" value="1"/>"#,
            "must be valid Python identifiers",
        ),
        (
            r#"<xacro:property name="1a" value="1"/>"#,
            "must be valid Python identifiers",
        ),
        (
            r#"<xacro:property name="lambda" value="1"/>"#,
            "must be valid Python identifiers",
        ),
        (
            r#"<xacro:property name="__x" value="1"/>"#,
            "double underscore",
        ),
        (
            r#"<xacro:macro name="call"><link/></xacro:macro>"#,
            "cannot be named 'call'",
        ),
        (
            r#"<xacro:macro name="a.b"><link/></xacro:macro>"#,
            "must not contain '.'",
        ),
    ] {
        let e = run(body_text, &[], &[]).unwrap_err();
        assert!(e.contains(expected), "{body_text}: {e}");
    }
    assert_eq!(
        ok(r#"<xacro:property name="_ok2" value="1"/><link n="${_ok2}"/>"#),
        r#"<robot name="t"><link n="1"/></robot>"#
    );
}

/// `$(eval ...)` sees what roslaunch's eval sees: a bare name is an argument (its text),
/// `arg(NAME)` the argument typed (`2` an int, `true` a bool), `find`, `env`, `optenv`
/// and `dirname` functions; not the document's properties. Double underscores are
/// refused.
#[test]
fn eval_substitutions_see_arguments_and_functions() {
    let files = [("pkg/package.xml", "<package><name>my_pkg</name></package>")];
    let text = run(
        r#"<xacro:arg name="arm" default="fr3"/><xacro:arg name="n" default="2"/><xacro:arg name="sim" default="true"/>
           <link a="$(eval arm + '_link')" b="$(eval arg('n') * 3)" c="$(eval 'yes' if arg('sim') else 'no')"
                 f="$(eval find('my_pkg').endswith('pkg'))" o="$(eval optenv('LOADPLAN_UNSET_VAR', 'dflt'))"/>"#,
        &[],
        &files,
    )
    .unwrap();
    assert_eq!(
        body(&text),
        r#"<robot name="t"><link a="fr3_link" b="6" c="yes" f="True" o="dflt"/></robot>"#
    );
    let e = run(
        r#"<xacro:property name="p" value="1"/><link a="$(eval p + 1)"/>"#,
        &[],
        &[],
    )
    .unwrap_err();
    assert!(e.contains("name 'p' is not defined"), "{e}");
    let e = run(r#"<link a="$(eval __import__('os'))"/>"#, &[], &[]).unwrap_err();
    assert!(e.contains("double underscores"), "{e}");
}

/// `<xacro:include optional="true">` of a file that is not there is left out (any other
/// include of a missing file is an error); `$(cwd)` is the working folder.
#[test]
fn optional_includes_and_the_working_folder() {
    let part = format!(r#"{HEAD}<link name="here"/></robot>"#);
    assert_eq!(
        body(
            &run(
                r#"<xacro:include filename="missing.xacro" optional="true"/>
               <xacro:include filename="part.xacro" optional="True"/>"#,
                &[],
                &[("part.xacro", part.as_str())],
            )
            .unwrap()
        ),
        r#"<robot name="t"><link name="here"/></robot>"#
    );
    let e = run(
        r#"<xacro:include filename="missing.xacro" optional="false"/>"#,
        &[],
        &[],
    )
    .unwrap_err();
    assert!(e.contains("cannot include 'missing.xacro'"), "{e}");
    let cwd = std::env::current_dir().unwrap();
    assert_eq!(
        ok(r#"<link name="$(cwd)"/>"#),
        format!(
            r#"<robot name="t"><link name="{}"/></robot>"#,
            cwd.display()
        )
    );
}

/// `xacro.abs_filename` puts the current file's folder before a relative name, as xacro's
/// `abs_filename_spec` does, in an included file too; an absolute name stays.
#[test]
fn abs_filename_is_relative_to_the_current_file() {
    let dir = TempDir::new("xacro-abs");
    dir.write(
        "sub/part.xacro",
        format!(
            "{HEAD}<link name=\"p\" f=\"${{xacro.abs_filename('mesh.stl')}}\" a=\"${{xacro.abs_filename('/m/x.stl')}}\"/></robot>"
        ),
    );
    let main = dir.write(
        "main.urdf.xacro",
        format!(
            "{HEAD}<link name=\"m\" f=\"${{xacro.abs_filename('c.yaml')}}\"/><xacro:include filename=\"sub/part.xacro\"/></robot>\n"
        ),
    );
    let text = expand(&main, &[], &[])
        .unwrap_or_else(|e| panic!("{e}"))
        .urdf;
    let folder = dir.path().display().to_string();
    assert!(text.contains(&format!("f=\"{folder}/c.yaml\"")), "{text}");
    assert!(
        text.contains(&format!("f=\"{folder}/sub/mesh.stl\"")),
        "{text}"
    );
    assert!(text.contains("a=\"/m/x.stl\""), "{text}");
}

/// Namespaces as ros/xacro (ROS 2) keeps them: its own declaration goes; every other is
/// kept where it is declared, and prefixed names keep their prefix; an included file's
/// root's prefixed declarations go on the element its content lands in (where that
/// element does not bind the prefix already); `xacro:targetNamespace` on the root
/// becomes the default namespace and is dropped elsewhere (ros/xacro's
/// `test_target_namespace` and `test_target_namespace_only_from_root`).
#[test]
fn namespaces_are_kept_lifted_from_includes_and_targeted_from_the_root() {
    let expand_root = |root: &str| {
        let dir = TempDir::new("xacro-namespaces");
        dir.write(
            "inc.xacro",
            "<robot xmlns:xacro=\"http://www.ros.org/wiki/xacro\" xmlns:gz=\"urn:gz\">\n  <xacro:macro name=\"m\"><gz:plugin name=\"x\"/></xacro:macro>\n</robot>\n",
        );
        let main = dir.write("main.xacro", root);
        body(
            &expand(&main, &[], &[dir.path().to_path_buf()])
                .unwrap_or_else(|e| panic!("{e}"))
                .urdf,
        )
    };
    assert_eq!(
        expand_root(
            r#"<a xmlns:xacro="http://www.ros.org/wiki/xacro" xacro:targetNamespace="http://www.ros.org"/>"#
        ),
        r#"<a xmlns="http://www.ros.org"/>"#
    );
    assert_eq!(
        expand_root(
            r#"<a xmlns:xacro="http://www.ros.org/wiki/xacro"><b xacro:targetNamespace="http://www.ros.org"/></a>"#
        ),
        "<a><b/></a>"
    );
    assert_eq!(
        expand_root(
            r#"<robot xmlns:xacro="http://www.ros.org/wiki/xacro" xmlns:foo="urn:foo"><foo:bar foo:x="1"/><c xmlns:q="urn:q"><q:d/></c></robot>"#
        ),
        r#"<robot xmlns:foo="urn:foo"><foo:bar foo:x="1"/><c xmlns:q="urn:q"><q:d/></c></robot>"#
    );
    assert_eq!(
        expand_root(
            r#"<robot xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:include filename="inc.xacro"/><xacro:m/></robot>"#
        ),
        r#"<robot xmlns:gz="urn:gz"><gz:plugin name="x"/></robot>"#
    );
    assert_eq!(
        expand_root(
            r#"<robot xmlns:xacro="http://www.ros.org/wiki/xacro" xmlns:gz="urn:mine"><xacro:include filename="inc.xacro"/></robot>"#
        ),
        r#"<robot xmlns:gz="urn:mine"/>"#
    );
}

/// A property's name is evaluated; `remove` takes it out of every scope that sees it (a
/// macro's removal reaches the document's); `remove` and `lazy_eval` are evaluated as
/// booleans; value, default and remove exclude each other (ros/xacro's `grab_property`).
#[test]
fn property_names_are_evaluated_and_properties_removed() {
    assert_eq!(
        ok(r#"<xacro:property name="${'n' + 'm'}" value="5"/><link name="${nm}"/>"#),
        r#"<robot name="t"><link name="5"/></robot>"#
    );
    let removed = run(
        r#"<xacro:property name="a" value="1"/><link name="${a}"/><xacro:property name="a" remove="${1 == 1}"/><link name="${a}"/>"#,
        &[],
        &[],
    )
    .unwrap_err();
    assert!(
        removed.contains(":2:") && removed.contains("'a'"),
        "{removed}"
    );
    let used = run(
        r#"<xacro:property name="a" value="1"/><xacro:macro name="m"><xacro:property name="a" remove="true"/></xacro:macro><xacro:m/><link name="${a}"/>"#,
        &[],
        &[],
    )
    .unwrap_err();
    assert!(used.contains("'a'"), "{used}");
    let both = run(
        r#"<xacro:property name="a" value="1" remove="true"/>"#,
        &[],
        &[],
    )
    .unwrap_err();
    assert!(both.contains("are mutually exclusive"), "{both}");
    // Not lazy: the value is evaluated where it is defined, so an undefined name fails
    // there even when the property is never used.
    assert!(ok(r#"<xacro:property name="a" value="${b}"/><link name="x"/>"#).contains("x"));
    let eager = run(
        r#"<xacro:property name="a" value="${b}" lazy_eval="${0}"/>"#,
        &[],
        &[],
    )
    .unwrap_err();
    assert!(eager.contains("'b'"), "{eager}");
}
