//! `loadplan fit` and `loadplan compare` end to end.

mod common;

use common::{expect_bad_input, loadplan};
use loadplan_testkit::TempDir;

fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn fit_between_two_points_is_the_cubic_smoothstep() {
    // Two key points at rest: the clamped cubic is p0 + (p1 - p0)(3 s^2 - 2 s^3).
    let dir = TempDir::new("fit-two");
    let points = dir.write("p.csv", "t,a,b\n0,0,1\n2,1,-1\n");
    let out = dir.path().join("q.csv");
    loadplan(&[
        "fit",
        "--points",
        points.to_str().unwrap(),
        "--dt",
        "0.1",
        "--out",
        out.to_str().unwrap(),
    ])
    .expect_code(0);
    let (header, rows) = read_csv(&out);
    assert_eq!(
        header,
        [
            "t", "a.pos", "a.vel", "a.acc", "a.jerk", "b.pos", "b.vel", "b.acc", "b.jerk"
        ]
    );
    assert_eq!(rows.len(), 21);
    for row in &rows {
        let s = row[0] / 2.0;
        let smooth = 3.0 * s * s - 2.0 * s.powi(3);
        assert!((row[1] - smooth).abs() < 1e-12);
        assert!((row[5] - (1.0 - 2.0 * smooth)).abs() < 1e-12);
        assert!(
            (row[2] - (6.0 * s - 6.0 * s * s) / 2.0).abs() < 1e-12,
            "velocity"
        );
    }
}

#[test]
fn fit_json_reports_exact_ratios_and_scaled_durations() {
    let dir = TempDir::new("fit-json");
    let out = dir.path().join("q.csv");
    let trajectory = dir.path().join("q.json");
    let run = loadplan(&[
        "fit",
        "--points",
        "docs/table1.csv",
        "--limits",
        "docs/table1_limits.toml",
        "--out",
        out.to_str().unwrap(),
        "--trajectory",
        trajectory.to_str().unwrap(),
        "--retime",
        "uniform",
        "--json",
    ])
    .expect_code(0);
    let v = run.json();
    assert_eq!(v["method"], "bspline");
    let uniform = v["limits"]["uniform"]["duration"].as_f64().unwrap();
    assert!(
        (uniform - 4.97).abs() < 0.005,
        "the issue's 4.97 s: {uniform}"
    );
    let allocated = v["limits"]["allocated"]["duration"].as_f64().unwrap();
    assert!(allocated < uniform);
    assert!(v["limits"]["allocated_to_optimal"].as_f64().unwrap() < 1.10);
    let ratio = v["limits"]["as_given"]["joints"][4]["acceleration_ratio"]
        .as_f64()
        .unwrap();
    assert!((ratio - 6.178 / 4.0).abs() < 1e-3, "{ratio}");
    // The written samples are the uniformly scaled trajectory; the JSON is exact.
    let (_, rows) = read_csv(&out);
    assert!((rows.last().unwrap()[0] - uniform).abs() < 1e-9);
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&trajectory).unwrap()).unwrap();
    assert_eq!(saved["format"], "loadplan-trajectory");
    assert_eq!(saved["degree"], 3);
    assert_eq!(saved["joint_names"][0], "theta1");
}

#[test]
fn compare_writes_the_figures_tables_and_samples() {
    let dir = TempDir::new("compare");
    let run = loadplan(&["compare", "--out", dir.path().to_str().unwrap()]).expect_code(0);
    assert!(run.stdout.contains("| bspline |"));
    for file in [
        "quintic.csv",
        "bspline.csv",
        "bspline5.csv",
        "metrics.json",
        "comparison.md",
        "fig1_quintic_angle.svg",
        "fig2_quintic_angular_velocity.svg",
        "fig3_quintic_angular_acceleration.svg",
        "fig4_bspline_angle.svg",
        "fig5_bspline_angular_velocity.svg",
        "fig6_bspline_angular_acceleration.svg",
        "bspline_jerk.svg",
        "bspline5_jerk.svg",
    ] {
        let path = dir.path().join(file);
        assert!(
            path.is_file() && std::fs::metadata(&path).unwrap().len() > 100,
            "{file}"
        );
    }
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("metrics.json")).unwrap())
            .unwrap();
    // The cubic B-spline starts with a jump in acceleration; the degree-5 one does not.
    let cubic = &metrics["methods"]["bspline"]["metrics"]["joints"][4]["end_accelerations"][0];
    assert!(cubic.as_f64().unwrap().abs() > 1.0);
    let quintic5 = &metrics["methods"]["bspline5"]["metrics"]["joints"][4]["end_accelerations"][0];
    assert!(quintic5.as_f64().unwrap().abs() < 1e-9);
    assert!(
        std::fs::read_to_string(dir.path().join("fig5_bspline_angular_velocity.svg"))
            .unwrap()
            .starts_with("<svg")
    );
}

/// What spreadsheets and editors write reads as the plain file: a UTF-8 byte-order mark
/// (which once hid the `t` column), CRLF line ends, quoted header cells, spaces around
/// cells, blank and blank-only lines, and comments, at the start of a line or after
/// blanks. The fitted trajectory is byte-identical.
#[test]
fn key_points_as_spreadsheets_write_them_read_as_the_plain_file() {
    let dir = TempDir::new("fit-messy");
    let plain = dir.write("plain.csv", "t,a,b\n0,0,1\n1,0.5,0\n2,1,-1\n");
    let messy = dir.write(
        "messy.csv",
        "\u{feff}\"t\",\"a\", b\r\n# a comment\r\n\r\n0, 0 ,1\r\n   \r\n  # indented, with a comma\r\n1,0.5,0\r\n2,1,-1\r\n",
    );
    let fit = |points: &std::path::Path, out: &str| {
        let out = dir.path().join(out);
        loadplan(&[
            "fit",
            "--points",
            points.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .expect_code(0);
        std::fs::read_to_string(out).unwrap()
    };
    assert!(fit(&messy, "messy_q.csv") == fit(&plain, "plain_q.csv"));
}

#[test]
fn bad_key_points_exit_2_naming_the_file_and_line() {
    let dir = TempDir::new("fit-bad");
    let out = dir.path().join("q.csv");
    let o = out.to_str().unwrap();
    let cases: [(&str, &str, &[&str]); 6] = [
        ("one.csv", "t,a\n0,1\n", &["at least two"]),
        (
            "order.csv",
            "t,a\n0,1\n1,2\n1,3\n",
            &["order.csv:4", "not after the previous one"],
        ),
        (
            "nan.csv",
            "t,a\n0,1\n1,nan\n",
            &["nan.csv:3", "column a", "'nan' is not a finite number"],
        ),
        (
            "ragged.csv",
            "t,a,b\n0,1,2\n1,2\n",
            &["ragged.csv:3", "2 values where the header has 3"],
        ),
        ("noheader.csv", "0,1\n1,2\n", &["header t,NAME1"]),
        ("dup.csv", "t,a,a\n0,1,2\n1,2,3\n", &["'a' appears twice"]),
    ];
    for (name, contents, fragments) in cases {
        let points = dir.write(name, contents);
        expect_bad_input(
            &["fit", "--points", points.to_str().unwrap(), "--out", o],
            fragments,
        );
    }
    let points = dir.write("ok.csv", "t,a\n0,1\n1,2\n");
    let limits = dir.write("limits.toml", "[joints.b]\nvelocity = 1.0\n");
    expect_bad_input(
        &[
            "fit",
            "--points",
            points.to_str().unwrap(),
            "--out",
            o,
            "--limits",
            limits.to_str().unwrap(),
        ],
        &["[joints.b] names no column"],
    );
    expect_bad_input(
        &[
            "fit",
            "--points",
            points.to_str().unwrap(),
            "--out",
            o,
            "--dt",
            "0",
        ],
        &["'0' for '--dt <S>'", "positive number of seconds"],
    );
    assert!(!out.exists(), "no output after bad input");
}
