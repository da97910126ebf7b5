//! A 0.3 m linear move planned, timed and certified after loading: loader6 in the example
//! cell inserts the steel column 0.3 m straight down the port (two keys: the port mouth
//! and the linear insertion), against the same two keys as a free move in the same run.

use criterion::{Criterion, criterion_group, criterion_main};
use loadplan_planner::{Task, plan};

fn task(dir: &loadplan_testkit::TempDir, motion: &str) -> Task {
    let root = loadplan_testkit::workspace_root();
    let text = format!(
        r#"name = "insertion"
robot = "{root}/robots/loader6/loader6.urdf"
limits = "{root}/robots/loader6/limits.toml"
scene = "{root}/scenes/loading_cell.toml"
tip = "tool0"
tool = {{ xyz = [0.0, 0.0, 0.56] }}

[[attached]]
name = "column"
link = "gripper"
type = "cylinder"
radius = 0.06
length = 0.5
xyz = [0.0, 0.0, 0.31]
touch_links = ["link_6"]
density = 7850.0

[[key]]
name = "port mouth"
xyz = [0.675, -0.804, 0.72]
rpy = [3.141592653589793, 0.0, -0.8727]

[[key]]
name = "insert"
motion = "{motion}"
relative_to = "port mouth"
frame = "world"
xyz = [0.0, 0.0, -0.3]
"#,
        root = root.display()
    );
    let path = dir.write(&format!("{motion}.toml"), text);
    Task::load(&path).unwrap()
}

fn bench(c: &mut Criterion) {
    let dir = loadplan_testkit::TempDir::new("bench-linear");
    let linear = task(&dir, "linear");
    let free = task(&dir, "free");
    let planned = plan(&linear);
    assert_eq!(planned.report.outcome, "clear");
    let m = &planned.report.linear[0];
    println!(
        "linear 0.3 m: {} via points, off the line at most {:.3} mm ({:.3} measured), {:.3} s",
        m.via_points,
        1e3 * m.position.certified,
        1e3 * m.position.measured,
        planned.report.duration
    );
    println!("stage timings (ms): {:?}", planned.report.timings_ms);
    let mut group = c.benchmark_group("plan");
    group.bench_function("linear 0.3 m", |b| b.iter(|| plan(&linear)));
    group.bench_function("free, same keys", |b| b.iter(|| plan(&free)));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
