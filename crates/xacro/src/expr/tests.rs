//! The expression evaluator against Python 3's own results.

use super::*;

struct Names(Vec<(&'static str, Value)>);

impl Context for Names {
    fn lookup(&mut self, name: &str) -> Result<Value, String> {
        self.0
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| v.clone())
            .ok_or_else(|| format!("undefined '{name}'"))
    }
    fn file(&mut self, _: &str, _: &str) -> Result<Value, String> {
        Err("no files".into())
    }
    fn substitution(&mut self, name: &str, _: &[Value]) -> Result<Value, String> {
        Err(format!("no {name}()"))
    }
    fn report(&mut self, _: &str, _: &str, _: bool) -> Result<(), String> {
        Ok(())
    }
}

fn eval(text: &str) -> Value {
    let mut names = Names(vec![
        ("a", Value::Int(3)),
        (
            "d",
            Value::Dict(vec![(
                "k".into(),
                Value::List(vec![Value::Int(1), Value::Float(2.5)]),
            )]),
        ),
        ("s", Value::Str("arm".into())),
    ]);
    evaluate(text, &mut names).unwrap_or_else(|e| panic!("{text}: {e}"))
}

#[test]
fn expressions_mean_what_python_computes() {
    // Values checked by hand with Python 3.
    for (text, expected) in [
        ("1 + 2 * 3", "7"),
        ("dict(a=1, b=[2])", "{'a': 1, 'b': [2]}"),
        (
            "python.sorted([3, 1]) + list(reversed([1, 2]))",
            "[1, 3, 2, 1]",
        ),
        ("python.enumerate('ab')", "[(0, 'a'), (1, 'b')]"),
        ("python.tuple([1]) + (python.True,)", "(1, True)"),
        ("u'x' + r'a\\b'", "xa\\b"),
        ("f'{s}_{a * 2}'", "arm_6"),
        ("f'{{{a:03d}}} {2.5:.2f} {d[\"k\"][0]}'", "{003} 2.50 1"),
        ("f'{[x for x in range(a)]}'", "[0, 1, 2]"),
        ("dict([('x', 1)], y=2, x=3)", "{'x': 3, 'y': 2}"),
        ("dict({'k': 1})", "{'k': 1}"),
        ("round(2.675, ndigits=2)", "2.67"),
        ("round(0.125, 2)", "0.12"),
        ("round(1234.5678, -2)", "1200.0"),
        ("'a b'.split(sep=' ')", "['a', 'b']"),
        (
            "xacro.tokenize('a;b', skip_empty=False, sep=';')",
            "['a', 'b']",
        ),
        ("7 / 2", "3.5"),
        ("7 // 2", "3"),
        ("-7 // 2", "-4"),
        ("-7 % 3", "2"),
        ("2 ** 10", "1024"),
        ("2 ** -1", "0.5"),
        ("pi / 2", "1.5707963267948966"),
        ("-pi", "-3.141592653589793"),
        ("math.cos(0)", "1.0"),
        ("sqrt(16) + fabs(-1)", "5.0"),
        ("atan2(1, 1) * 4", "3.141592653589793"),
        ("radians(180)", "3.141592653589793"),
        ("1e-05 * 1", "1e-05"),
        ("1.5e16", "1.5e+16"),
        ("0.1 + 0.2", "0.30000000000000004"),
        ("a > 2 and a < 4", "True"),
        ("not a == 3", "False"),
        ("1 < a <= 3", "True"),
        ("'x' if a == 3 else 'y'", "x"),
        ("s + '_link'", "arm_link"),
        ("d['k'][1]", "2.5"),
        ("d.k[-1]", "2.5"),
        ("len(d['k'])", "2"),
        ("[1, 2] + [3]", "[1, 2, 3]"),
        ("{'a': 1}", "{'a': 1}"),
        ("'k' in d", "True"),
        ("int('4') + float('0.5')", "4.5"),
        ("round(2.5)", "2"),
        ("max(1, 2.5, -1)", "2.5"),
        ("str(0.5)", "0.5"),
        ("True + 1", "2"),
        ("0 or 'default'", "default"),
        ("floor(-1.5)", "-2"),
        // Python 3 with range and zip made lists (printed directly, Python shows a
        // range and tuples).
        ("range(3)", "[0, 1, 2]"),
        ("range(1, 7, 2)", "[1, 3, 5]"),
        ("range(5, 0, -2)", "[5, 3, 1]"),
        ("range(0)", "[]"),
        ("list('ab')", "['a', 'b']"),
        ("zip([1, 2, 3], ['a', 'b'])", "[[1, 'a'], [2, 'b']]"),
        ("sorted([3, 1.5, 2])", "[1.5, 2, 3]"),
        ("sorted(['b', 'a'])", "['a', 'b']"),
        ("sum([1, 2, 3.5])", "6.5"),
        ("sum(range(4))", "6"),
        ("any([0, '', 1])", "True"),
        ("all([1, 'x'])", "True"),
        ("all([])", "True"),
        ("len(range(10))", "10"),
        ("list({'a': 1, 'b': 2})", "['a', 'b']"),
        ("max(range(4))", "3"),
        ("[1, 2, 3, 4][1:3]", "[2, 3]"),
        ("[1, 2, 3, 4][::-1]", "[4, 3, 2, 1]"),
        ("[1, 2, 3, 4][-2:]", "[3, 4]"),
        ("'abcdef'[1:5:2]", "bd"),
        ("'abcdef'[:-1]", "abcde"),
        ("[1, 2, 3][5:]", "[]"),
        ("[1, 2, 3][::2]", "[1, 3]"),
        ("'abc'[::-2]", "ca"),
        ("[1, 2, 3, 4][3:0:-1]", "[4, 3, 2]"),
        ("[1,2,3][-10:2]", "[1, 2]"),
    ] {
        assert_eq!(eval(text).to_string(), expected, "{text}");
    }
}

/// `%` formatting and tuples, each value as Python 3.11 prints it.
#[test]
fn percent_formatting_is_pythons() {
    for (text, expected) in [
        ("'%s_link' % s", "arm_link"),
        ("'%d' % 2.7", "2"),
        ("'%i' % -3", "-3"),
        ("'%.3f' % 0.5", "0.500"),
        ("'%f' % 1", "1.000000"),
        ("'%5.1f|' % 3.14159", "  3.1|"),
        ("'%-5d|' % 42", "42   |"),
        ("'%05d' % 42", "00042"),
        ("'%+d' % 5", "+5"),
        ("'% d' % 5", " 5"),
        ("'%e' % 12345.678", "1.234568e+04"),
        ("'%.2E' % 0.000123", "1.23E-04"),
        ("'%g' % 0.0001", "0.0001"),
        ("'%g' % 1234567.0", "1.23457e+06"),
        ("'%g' % 100000.0", "100000"),
        ("'%.3g' % 3.14159", "3.14"),
        ("'%G' % 1e-10", "1E-10"),
        ("'%g' % 0.0", "0"),
        ("'%s and %s' % (1, 2.5)", "1 and 2.5"),
        ("'%r' % 'x'", "'x'"),
        ("'%s' % [1, 'a']", "[1, 'a']"),
        ("'100%%' % ()", "100%"),
        ("'%x' % 255", "ff"),
        ("'%X' % 255", "FF"),
        ("'%#x' % 255", "0xff"),
        ("'%o' % 8", "10"),
        ("'%(a)s-%(b)d' % {'a': 'x', 'b': 3}", "x-3"),
        ("'%s' % True", "True"),
        ("'%s' % {'a': 1}", "{'a': 1}"),
        ("'plain' % {'a': 1}", "plain"),
        ("'%d' % True", "1"),
        ("'%s' % None", "None"),
        ("'%.2s' % 'abcdef'", "ab"),
        ("'%3s|' % 'a'", "  a|"),
        ("'%s' % 0.1", "0.1"),
        ("'%s' % 1e20", "1e+20"),
        ("'%.0f' % 2.5", "2"),
        ("'%.0f' % 3.5", "4"),
        ("'%c' % 65", "A"),
        ("'%10.3e|' % -1.5", "-1.500e+00|"),
        ("'%*d' % (5, 1)", "    1"),
        ("'%s %s' % (a, d['k'][1])", "3 2.5"),
        ("(1, 'a')", "(1, 'a')"),
        ("(1,)", "(1,)"),
        ("max(1, 2,)", "2"),
        ("[1, 2,]", "[1, 2]"),
        ("len((1, 2))", "2"),
        ("(1, 2)[1]", "2"),
        ("7 % 3", "1"),
        ("[x * 2 for x in [1, 2.5]]", "[2, 5.0]"),
        ("' '.join([str(v) for v in d['k']])", "1 2.5"),
        ("[c for c in 'abc' if c != 'b']", "['a', 'c']"),
        ("[x for x in range(5) if x % 2]", "[1, 3]"),
        ("xacro.tokenize('a, b;c  d')", "['a', 'b', 'c', 'd']"),
        ("xacro.tokenize('a,,b', ',')", "['a', 'b']"),
        ("xacro.tokenize('a,,b', ',', False)", "['a', '', 'b']"),
        ("xacro.dotify(d).k[0]", "1"),
        ("[[y, a] for y in range(2)]", "[[0, 3], [1, 3]]"),
        ("[k for k in d]", "['k']"),
        ("[a for a in [7]] + [a]", "[7, 3]"),
        ("[x for x in []]", "[]"),
        (
            "[[x for x in range(y)] for y in range(3)]",
            "[[], [0], [0, 1]]",
        ),
        ("0 and [x for x in 5]", "0"),
    ] {
        assert_eq!(eval(text).to_string(), expected, "{text}");
    }
}

#[test]
fn bad_expressions_say_what_is_wrong() {
    let mut names = Names(Vec::new());
    for (text, fragment) in [
        ("b + 1", "undefined 'b'"),
        ("len(x=1)", "len() takes no keyword arguments"),
        ("f'{a'", "expecting '}'"),
        ("f'a}'", "single '}'"),
        (
            "round(1.5, digits=1)",
            "unexpected keyword argument 'digits'",
        ),
        (
            "round(1.5, number=1)",
            "multiple values for argument 'number'",
        ),
        ("round(ndigits=1)", "missing its argument 'number'"),
        (
            "dict(a=1, 2)",
            "positional argument follows keyword argument",
        ),
        ("dict(a=1, a=2)", "keyword argument repeated: a"),
        ("1 +", "ends too soon"),
        ("1 / 0", "division by zero"),
        ("'a' - 1", "unsupported operand"),
        ("(1", "expected ')'"),
        ("'%s %s' % ('a',)", "not enough arguments"),
        ("'%s' % (1, 2)", "not all arguments converted"),
        ("'%d' % '3'", "a real number is required, not str"),
        (
            "'%z' % 1",
            "unsupported format character 'z' (0x7a) at index 1",
        ),
        ("'%d' % 1e300", "beyond the integers read here"),
        ("'%' % 1", "incomplete format"),
        ("'%99999999999999999999d' % 1", "is past 1048576"),
        ("'%.9999999f' % 1", "is past 1048576"),
        ("'%(a' % {'a': 1}", "incomplete format key"),
        ("'%(b)s' % {'a': 1}", "KeyError: 'b'"),
        ("[x for x in 5]", "'int' object is not iterable"),
        (
            "xacro.nothing(1)",
            "module 'xacro' has no attribute 'nothing'",
        ),
        ("xacro.tokenize(1)", "tokenize() takes a string"),
        ("[x for in [1]]", "expected 'in'"),
        ("[x for 1 in [1]]", "expected a name after 'for'"),
        ("[y for x in [1]]", "undefined 'y'"),
        ("[x for x in []  if ]", "unexpected ']'"),
        ("1 $ 2", "'$' is not part"),
        ("sin(1, 2)", "takes 1 argument"),
        ("range(1.5)", "cannot be interpreted as an integer"),
        ("range(1, 2, 0)", "must not be zero"),
        ("sorted([1, 'a'])", "'<'"),
        ("list(3)", "not iterable"),
        ("[1, 2][::0]", "cannot be zero"),
        ("[1, 2][0.5:]", "must be integers"),
    ] {
        let e = evaluate(text, &mut names).unwrap_err();
        assert!(e.contains(fragment), "{text}: {e}");
    }
}
