//! MotionBenchMaker's problems, VAMP's own benchmark, planned by loadplan and (with
//! `VAMP_PYTHON`) by VAMP in the same run.
//!
//! `LOADPLAN_MBM` names the `problems.tar.bz2` files of VAMP's source package
//! (`resources/ROBOT/problems.tar.bz2`, separated by `:`; see
//! `../shared/peers/vamp/README.md`). Beside each, `ROBOT_spherized.urdf` and `ROBOT.srdf`
//! are the sphere model that both planners use. Without the variable the bench says so
//! in one line and ends.
//!
//! Each problem (`sceneNNNN.yaml`, a PlanningScene, and `requestNNNN.yaml`, a
//! MotionPlanRequest) is read as it is through `Task::from_request`, as `loadplan plan
//! --robot --srdf --scene --request` reads it, and planned once after loading. For the
//! UR5 the SRDF gets the pairs that VAMP's generated code never checks (`fts_robotside`
//! with `wrist_2_link` and with the gripper's links, whose spheres overlap in every
//! configuration).
//!
//! Reported per scenario: the problems, those whose start or goal is in collision
//! (`invalid`: a key with no collision-free configuration), how many were solved and
//! certified, the median and 95th percentile of the whole plan after loading (a timed,
//! certified trajectory) and of its search (repair), and each stage's share of the time.
//! With `VAMP_PYTHON` (a Python with VAMP's wheel, numpy and pyyaml installed), VAMP's
//! verdicts and times on the same problems from `../shared/peers/vamp/run_mbm.py`, and
//! the ratios of the medians.
//!
//! Run: `LOADPLAN_MBM=PATH/ur5/problems.tar.bz2 cargo bench -p loadplan-planner --bench
//! mbm [-- --stride N] [--first K] [--scenarios a,b]` (every N-th problem of each
//! scenario, at most K of them, as `run_mbm.py` takes them).

use loadplan_planner::{Task, plan};
use loadplan_testkit as tk;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The links of the UR5's gripper and wrist that VAMP never checks against `fts_robotside`.
const UR5_UNCHECKED: &[&str] = &[
    "wrist_2_link",
    "robotiq_85_base_link",
    "robotiq_85_left_knuckle_link",
    "robotiq_85_left_finger_link",
    "robotiq_85_left_inner_knuckle_link",
    "robotiq_85_left_finger_tip_link",
    "robotiq_85_right_knuckle_link",
    "robotiq_85_right_finger_link",
    "robotiq_85_right_inner_knuckle_link",
    "robotiq_85_right_finger_tip_link",
];

/// Which problems: every `stride`-th of each scenario, at most `first`, of `scenarios`
/// (all when empty).
struct Selection {
    stride: usize,
    first: usize,
    scenarios: Vec<String>,
}

impl Selection {
    fn from_args() -> Selection {
        let args: Vec<String> = std::env::args().collect();
        let value = |flag: &str| {
            args.iter()
                .position(|a| a == flag)
                .and_then(|i| args.get(i + 1))
        };
        let number = |flag: &str, default: usize| {
            value(flag).map_or(default, |v| {
                v.parse()
                    .unwrap_or_else(|_| panic!("{flag} {v}: give a whole number"))
            })
        };
        Selection {
            stride: number("--stride", 1).max(1),
            first: number("--first", 100),
            scenarios: value("--scenarios")
                .map(|s| s.split(',').map(str::to_string).collect())
                .unwrap_or_default(),
        }
    }

    fn arguments(&self) -> Vec<String> {
        let mut a = vec![
            "--stride".to_string(),
            self.stride.to_string(),
            "--first".into(),
            self.first.to_string(),
        ];
        if !self.scenarios.is_empty() {
            a.push("--scenarios".into());
            a.push(self.scenarios.join(","));
        }
        a
    }
}

/// The problems of one archive, written out as files: `(scenario, index)` to the scene
/// and request paths.
type Problems = BTreeMap<(String, u32), (PathBuf, PathBuf)>;

/// Reads `tar` (the problems of `robot`) into `dir`, as `run_mbm.py` names them: the
/// scenario is the folder without `_ROBOT`, the index the file name's number.
fn unpack(tar: &Path, robot: &str, dir: &Path) -> Problems {
    let file = std::fs::File::open(tar).unwrap_or_else(|e| panic!("{}: {e}", tar.display()));
    let mut archive = ::tar::Archive::new(bzip2::read::BzDecoder::new(file));
    let mut problems: BTreeMap<(String, u32), (Option<PathBuf>, Option<PathBuf>)> = BTreeMap::new();
    for entry in archive.entries().expect("a tar archive") {
        let mut entry = entry.expect("a tar entry");
        if !entry.header().entry_type().is_file() {
            continue;
        }
        let path = entry.path().expect("a path").into_owned();
        let parts: Vec<String> = path
            .iter()
            .map(|p| p.to_string_lossy().into_owned())
            .collect();
        let [_, folder, name] = parts.as_slice() else {
            continue;
        };
        let scenario = folder.replace(&format!("_{robot}"), "");
        let digits: String = name.chars().filter(char::is_ascii_digit).collect();
        let Ok(index) = digits.parse::<u32>() else {
            continue;
        };
        let mut text = String::new();
        entry.read_to_string(&mut text).expect("a text file");
        let out = dir.join(&scenario).join(name);
        std::fs::create_dir_all(out.parent().unwrap()).unwrap();
        std::fs::write(&out, text).unwrap();
        let slot = problems.entry((scenario, index)).or_default();
        if name.contains("scene") {
            slot.0 = Some(out);
        } else {
            slot.1 = Some(out);
        }
    }
    problems
        .into_iter()
        .filter_map(|(k, (scene, request))| Some((k, (scene?, request?))))
        .collect()
}

/// The problems `selection` takes, in order.
fn select(problems: &Problems, selection: &Selection) -> Vec<(String, u32)> {
    let mut scenarios: Vec<&String> = problems.keys().map(|(s, _)| s).collect();
    scenarios.dedup();
    let mut out = Vec::new();
    for s in scenarios {
        if !selection.scenarios.is_empty() && !selection.scenarios.contains(s) {
            continue;
        }
        let indices: Vec<u32> = problems
            .keys()
            .filter(|(t, _)| t == s)
            .map(|(_, i)| *i)
            .collect();
        out.extend(
            indices
                .into_iter()
                .step_by(selection.stride)
                .take(selection.first)
                .map(|i| (s.clone(), i)),
        );
    }
    out
}

/// The robot's SRDF, with the pairs VAMP leaves unchecked disabled (UR5), in `dir`.
fn srdf_for(robot: &str, models: &Path, dir: &Path) -> PathBuf {
    let path = models.join(format!("{robot}.srdf"));
    if robot != "ur5" {
        return path;
    }
    let text = std::fs::read_to_string(&path).unwrap();
    let extra: String = UR5_UNCHECKED
        .iter()
        .map(|l| {
            format!(
                "  <disable_collisions link1=\"fts_robotside\" link2=\"{l}\" reason=\"unchecked by VAMP\"/>\n"
            )
        })
        .collect();
    let out = dir.join("ur5.srdf");
    std::fs::write(&out, text.replace("</robot>", &format!("{extra}</robot>"))).unwrap();
    out
}

/// What one planner did on one problem.
#[derive(Clone, Debug, Default)]
struct Outcome {
    /// Start and goal free of collision.
    valid: bool,
    solved: bool,
    /// Milliseconds: the whole plan (loadplan: after loading; VAMP: planning and
    /// simplification).
    total: f64,
    /// Milliseconds: the geometric path (loadplan: the search; VAMP: the same as total).
    path: f64,
    /// loadplan's stages, milliseconds: IK, timing and fitting, check, search, the rest.
    stages: [f64; 5],
}

fn percentile(values: &[f64], p: f64) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() as f64 - 1.0) * p).round() as usize]
}

/// loadplan on each selected problem.
fn run_loadplan(
    robot: &str,
    models: &Path,
    srdf: &Path,
    problems: &Problems,
    chosen: &[(String, u32)],
    failures: &mut Vec<String>,
) -> BTreeMap<(String, u32), Outcome> {
    let urdf = models.join(format!("{robot}_spherized.urdf"));
    let mut out = BTreeMap::new();
    for key in chosen {
        let (scene, request) = &problems[key];
        let task = Task::from_request(&urdf, Some(srdf), scene, request)
            .unwrap_or_else(|e| panic!("{robot} {} {}: {e}", key.0, key.1));
        let p = plan(&task);
        let t = &p.report.timings_ms;
        let failure = p.report.failure.as_ref();
        // A key none of whose configurations is clear: the start or goal collides.
        let valid = failure.is_none_or(|f| f.stage != "ik");
        if let Some(f) = failure.filter(|_| valid) {
            failures.push(format!("{robot} {} {}: {}", key.0, key.1, f.message));
        }
        let rest = t.total - t.ik - t.timing - t.linear - t.check - t.repair;
        out.insert(
            key.clone(),
            Outcome {
                valid,
                solved: p.trajectory.is_some(),
                total: t.total,
                path: t.repair,
                stages: [t.ik, t.timing + t.linear, t.check, t.repair, rest],
            },
        );
    }
    out
}

/// VAMP on the same problems, through `run_mbm.py`, when `VAMP_PYTHON` is set.
fn run_vamp(
    tar: &Path,
    robot: &str,
    selection: &Selection,
) -> Option<BTreeMap<(String, u32), Outcome>> {
    let python = std::env::var_os("VAMP_PYTHON")?;
    let script = tk::workspace_root().join("../shared/peers/vamp/run_mbm.py");
    let output = std::process::Command::new(python)
        .arg(&script)
        .arg(tar)
        .arg(robot)
        .args(selection.arguments())
        .output()
        .unwrap_or_else(|e| panic!("{}: {e}", script.display()));
    assert!(
        output.status.success(),
        "run_mbm.py: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let mut out = BTreeMap::new();
    for line in String::from_utf8_lossy(&output.stdout).lines() {
        let v: serde_json::Value = serde_json::from_str(line).expect("a JSON line");
        let us = |k: &str| v[k].as_f64().unwrap_or(0.0);
        let total = (us("plan_us") + us("simplify_us")) / 1e3;
        out.insert(
            (
                v["scenario"].as_str().unwrap().to_string(),
                v["index"].as_u64().unwrap() as u32,
            ),
            Outcome {
                valid: v["valid"].as_bool().unwrap(),
                solved: v["solved"].as_bool().unwrap(),
                total,
                path: total,
                stages: [0.0; 5],
            },
        );
    }
    Some(out)
}

/// Counts and times of the outcomes of one scenario (or all).
struct Summary {
    problems: usize,
    valid: usize,
    solved: usize,
    total: [f64; 2],
    path: [f64; 2],
    shares: [f64; 5],
}

fn summary<'a>(outcomes: impl Iterator<Item = &'a Outcome>) -> Summary {
    let outcomes: Vec<&Outcome> = outcomes.collect();
    let solved: Vec<&&Outcome> = outcomes.iter().filter(|o| o.solved).collect();
    let totals: Vec<f64> = solved.iter().map(|o| o.total).collect();
    let paths: Vec<f64> = solved.iter().map(|o| o.path).collect();
    let mut shares = [0.0; 5];
    for o in &outcomes {
        for (s, part) in shares.iter_mut().zip(o.stages) {
            *s += part;
        }
    }
    let sum: f64 = shares.iter().sum();
    Summary {
        problems: outcomes.len(),
        valid: outcomes.iter().filter(|o| o.valid).count(),
        solved: solved.len(),
        total: [percentile(&totals, 0.5), percentile(&totals, 0.95)],
        path: [percentile(&paths, 0.5), percentile(&paths, 0.95)],
        shares: shares.map(|s| if sum > 0.0 { s / sum } else { 0.0 }),
    }
}

fn report(
    robot: &str,
    ours: &BTreeMap<(String, u32), Outcome>,
    vamp: Option<&BTreeMap<(String, u32), Outcome>>,
) {
    let mut scenarios: Vec<&String> = ours.keys().map(|(s, _)| s).collect();
    scenarios.dedup();
    println!(
        "{robot}: loadplan (a timed, certified trajectory; its search) {}",
        if vamp.is_some() {
            "and VAMP (path + simplification)"
        } else {
            "(VAMP_PYTHON not set: VAMP not run)"
        }
    );
    println!(
        "{:<18} {:>8} {:>7} {:>7} {:>10} {:>10} {:>10} {:>10}   {:>5} {:>6} {:>6} {:>6} {:>6}   {:>7} {:>7} {:>10} {:>10} {:>7} {:>7}",
        "scenario",
        "problems",
        "invalid",
        "solved",
        "median ms",
        "p95 ms",
        "search ms",
        "search p95",
        "ik",
        "timing",
        "check",
        "search",
        "rest",
        "vamp ok",
        "solved",
        "median ms",
        "p95 ms",
        "x total",
        "x path"
    );
    let groups: Vec<(String, Vec<(String, u32)>)> = scenarios
        .iter()
        .map(|s| {
            (
                s.to_string(),
                ours.keys().filter(|(t, _)| t == *s).cloned().collect(),
            )
        })
        .chain(std::iter::once((
            "all".to_string(),
            ours.keys().cloned().collect(),
        )))
        .collect();
    for (name, keys) in groups {
        let a = summary(keys.iter().map(|k| &ours[k]));
        let pct = |x: f64| format!("{:.0}%", 100.0 * x);
        let mut line = format!(
            "{name:<18} {:>8} {:>7} {:>7} {:>10.2} {:>10.2} {:>10.2} {:>10.2}   {:>5} {:>6} {:>6} {:>6} {:>6}",
            a.problems,
            a.problems - a.valid,
            a.solved,
            a.total[0],
            a.total[1],
            a.path[0],
            a.path[1],
            pct(a.shares[0]),
            pct(a.shares[1]),
            pct(a.shares[2]),
            pct(a.shares[3]),
            pct(a.shares[4]),
        );
        if let Some(vamp) = vamp {
            let b = summary(keys.iter().filter_map(|k| vamp.get(k)));
            line.push_str(&format!(
                "   {:>7} {:>7} {:>10.3} {:>10.3} {:>7.1} {:>7.1}",
                b.valid,
                b.solved,
                b.total[0],
                b.total[1],
                a.total[0] / b.total[0],
                a.path[0] / b.total[0],
            ));
        }
        println!("{line}");
    }
}

fn main() {
    let Some(tars) = std::env::var_os("LOADPLAN_MBM") else {
        println!(
            "LOADPLAN_MBM is not set: give the problems.tar.bz2 files of VAMP's source package (see ../shared/peers/vamp/README.md); nothing run"
        );
        return;
    };
    let selection = Selection::from_args();
    let dir = tk::TempDir::new("bench-mbm");
    let mut failures = Vec::new();
    for tar in std::env::split_paths(&tars) {
        let models = tar.parent().expect("a file in a folder").to_path_buf();
        let robot = models
            .file_name()
            .expect("resources/ROBOT/problems.tar.bz2")
            .to_string_lossy()
            .into_owned();
        let unpacked = dir.path().join(&robot);
        let problems = unpack(&tar, &robot, &unpacked);
        let chosen = select(&problems, &selection);
        let srdf = srdf_for(&robot, &models, &unpacked);
        let ours = run_loadplan(&robot, &models, &srdf, &problems, &chosen, &mut failures);
        let vamp = run_vamp(&tar, &robot, &selection);
        report(&robot, &ours, vamp.as_ref());
    }
    for f in &failures {
        println!("not solved: {f}");
    }
}
