//! `loadplan ik` end to end.

mod common;

use common::{expect_bad_input, json_as, loadplan};
use loadplan_testkit::{self as tk, TempDir};

const LOADER6: &str = "robots/loader6/loader6.urdf";

/// The pose (x, y, z, qx, qy, qz, qw) that the closed-form OPW formula gives for `q`.
fn opw_pose(q: [f64; 6]) -> String {
    let (p, r) = tk::opw_forward(&tk::loader6_opw(), &q);
    // Rotation matrix to quaternion (Shepperd), written out for the test.
    let trace = r[0][0] + r[1][1] + r[2][2];
    let (x, y, z, w) = if trace > 0.0 {
        let s = (trace + 1.0).sqrt() * 2.0;
        (
            (r[2][1] - r[1][2]) / s,
            (r[0][2] - r[2][0]) / s,
            (r[1][0] - r[0][1]) / s,
            0.25 * s,
        )
    } else if r[0][0] > r[1][1] && r[0][0] > r[2][2] {
        let s = (1.0 + r[0][0] - r[1][1] - r[2][2]).sqrt() * 2.0;
        (
            0.25 * s,
            (r[0][1] + r[1][0]) / s,
            (r[0][2] + r[2][0]) / s,
            (r[2][1] - r[1][2]) / s,
        )
    } else if r[1][1] > r[2][2] {
        let s = (1.0 + r[1][1] - r[0][0] - r[2][2]).sqrt() * 2.0;
        (
            (r[0][1] + r[1][0]) / s,
            0.25 * s,
            (r[1][2] + r[2][1]) / s,
            (r[0][2] - r[2][0]) / s,
        )
    } else {
        let s = (1.0 + r[2][2] - r[0][0] - r[1][1]).sqrt() * 2.0;
        (
            (r[0][2] + r[2][0]) / s,
            (r[1][2] + r[2][1]) / s,
            0.25 * s,
            (r[1][0] - r[0][1]) / s,
        )
    };
    [p[0], p[1], p[2], x, y, z, w]
        .map(|v| format!("{v:.17}"))
        .join(",")
}

fn solutions(v: &serde_json::Value) -> Vec<Vec<f64>> {
    json_as(&v["solutions"])
}

#[test]
fn every_solution_reproduces_the_pose_by_the_closed_form() {
    let q = [0.4, 0.5, -0.97, 0.8, 0.9, 0.5];
    let pose = opw_pose(q);
    let v = loadplan(&["ik", LOADER6, "--pose", &pose, "--all", "--json"])
        .expect_code(0)
        .json();
    assert_eq!(v["solver"], "opw");
    let all = solutions(&v);
    assert_eq!(all.len(), 8);
    assert_eq!(v["branches"].as_array().unwrap().len(), 8);
    let (p, r) = tk::opw_forward(&tk::loader6_opw(), &q);
    for s in &all {
        let (ps, rs) = tk::opw_forward(&tk::loader6_opw(), &s.clone().try_into().unwrap());
        for i in 0..3 {
            assert!((ps[i] - p[i]).abs() < 1e-9);
            for j in 0..3 {
                assert!((rs[i][j] - r[i][j]).abs() < 1e-9);
            }
        }
    }
    assert!(
        all.iter()
            .any(|s| s.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-9))
    );
}

#[test]
fn without_all_the_solution_nearest_the_seed_is_printed() {
    let q = [0.4, 0.5, -0.97, 0.8, 0.9, 0.5];
    let seed = "0.3,0.6,-1.0,0.7,1.0,0.4";
    for solver in ["opw", "numeric"] {
        let v = loadplan(&[
            "ik",
            LOADER6,
            "--pose",
            &opw_pose(q),
            "--seed",
            seed,
            "--solver",
            solver,
            "--json",
        ])
        .expect_code(0)
        .json();
        let s = &solutions(&v)[0];
        assert!(
            s.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-5),
            "{solver}: {s:?}"
        );
    }
}

#[test]
fn batch_poses_give_json_lines_and_exit_1_when_one_is_unreachable() {
    let dir = TempDir::new("ik-batch");
    let reachable = opw_pose([0.1, 1.2, 1.5, 0.2, 0.6, -0.3]);
    let csv = dir.write(
        "poses.csv",
        format!("x,y,z,qx,qy,qz,qw\n{reachable}\n9,0,0,0,0,0,1\n"),
    );
    let run = loadplan(&["ik", LOADER6, "--poses", csv.to_str().unwrap()]).expect_code(1);
    let lines: Vec<serde_json::Value> = run
        .stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    assert_eq!(lines[0]["index"], 0);
    assert_eq!(solutions(&lines[0]).len(), 1);
    assert!(lines[0]["time_us"].as_f64().unwrap() > 0.0);
    assert!(lines[0]["branches"][0].as_str().unwrap().starts_with('S'));
    assert!(
        solutions(&lines[1]).is_empty(),
        "unreachable: a result with no solutions"
    );
    assert!(
        run.stderr.contains("1 solved, 1 unreachable"),
        "{}",
        run.stderr
    );
}

#[test]
fn an_unreachable_pose_exits_1_with_no_solutions() {
    let v = loadplan(&["ik", LOADER6, "--pose", "5,0,1,0,0,0,1", "--json"])
        .expect_code(1)
        .json();
    assert!(solutions(&v).is_empty());
}

#[test]
fn a_nearly_unit_quaternion_is_normalized_with_a_warning() {
    let run = loadplan(&["ik", LOADER6, "--pose", "1.2,0.3,1.1,0,1.001,0,0"]).expect_code(0);
    assert!(run.stderr.contains("normalized"), "{}", run.stderr);
}

#[test]
fn bad_input_exits_2() {
    expect_bad_input(
        &["ik", LOADER6, "--pose", "1.2,0.3,1.1,0,2,0,0"],
        &["norm 2", "unit quaternion"],
    );
    expect_bad_input(
        &["ik", LOADER6, "--pose", "1.2,nan,1.1,0,1,0,0"],
        &["'nan' is not a finite number"],
    );
    expect_bad_input(
        &["ik", LOADER6, "--pose", "1.2,0.3,1.1"],
        &["3 values", "x,y,z,qx,qy,qz,qw"],
    );
    expect_bad_input(
        &[
            "ik",
            LOADER6,
            "--pose",
            "1.2,0.3,1.1,0,1,0,0",
            "--tip",
            "hand",
        ],
        &["no link named 'hand'"],
    );
    expect_bad_input(
        &[
            "ik",
            LOADER6,
            "--pose",
            "1.2,0.3,1.1,0,1,0,0",
            "--seed",
            "0,0",
        ],
        &["--seed: 2 values for 6 joints"],
    );
    if let Some(dir) = tk::shared_robots() {
        let ur5 = dir.join("ur5/ur5.urdf");
        expect_bad_input(
            &[
                "ik",
                ur5.to_str().unwrap(),
                "--pose",
                "0.4,0.1,0.3,0,1,0,0",
                "--solver",
                "opw",
            ],
            &["not an OPW arm", "axis 4"],
        );
    }
}

/// An arm whose frames the OPW detector does not read (the Jaco-like test chain) is solved
/// by subproblems: `inspect` names the family, and `ik --all` returns every solution by
/// `geo`, each putting the tip at the pose by `fk`.
#[test]
fn an_arm_outside_opw_is_solved_by_subproblems_and_named() {
    let dir = TempDir::new("cli-ik-geo");
    let urdf = dir.write("jaco.urdf", tk::chains::jaco_spherical6().urdf());
    let urdf = urdf.to_str().unwrap();
    let inspect = loadplan(&["inspect", "--robot", urdf]).expect_code(0);
    assert!(
        inspect.stdout.contains(
            "subproblems: yes: spherical wrist (axes 4, 5, 6 meet); axes 2 and 3 parallel: inverse kinematics is analytic (geo)"
        ),
        "{}",
        inspect.stdout
    );
    let fk = |joints: &str| {
        let v = loadplan(&["fk", "--robot", urdf, "--joints", joints, "--json"])
            .expect_code(0)
            .json();
        let (p, q): (Vec<f64>, Vec<f64>) = (json_as(&v["position"]), json_as(&v["quaternion"]));
        [p, q].concat()
    };
    let pose = fk("1.0,2.5,1.2,0.4,2.0,-0.3");
    let text = pose
        .iter()
        .map(f64::to_string)
        .collect::<Vec<_>>()
        .join(",");
    let v = loadplan(&["ik", "--robot", urdf, "--pose", &text, "--all", "--json"])
        .expect_code(0)
        .json();
    assert_eq!(v["solver"], "geo");
    assert_eq!(
        v["family"],
        "spherical wrist (axes 4, 5, 6 meet); axes 2 and 3 parallel"
    );
    let all = solutions(&v);
    assert!(all.len() >= 8, "{} solutions", all.len());
    for s in &all {
        let joints = s.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
        let reached = fk(&joints);
        let sign = if reached[3..]
            .iter()
            .zip(&pose[3..])
            .map(|(a, b)| a * b)
            .sum::<f64>()
            < 0.0
        {
            -1.0
        } else {
            1.0
        };
        for i in 0..7 {
            let want = if i < 3 { pose[i] } else { sign * pose[i] };
            assert!(
                (reached[i] - want).abs() < 1e-9,
                "{s:?}: {reached:?} against {pose:?}"
            );
        }
    }
}
