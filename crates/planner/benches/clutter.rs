//! Planning through generated clutter (`tests/support/clutter.rs`): the UR5 of
//! `../shared/robots` with a gripper box on all four kinds of scene, and loader6 with its
//! column on the three reached from above. For each arm and kind, problems from seeds
//! 1, 2, ... until `PROBLEMS` are feasible (start and goal with collision-free IK
//! solutions not proven apart); each is planned once after loading. Reported: how many were solved and
//! certified, the median and 95th percentile of the planning time after loading, and the
//! share of that time spent in IK, in the search (repair), in timing and fitting, and in
//! the certified check.
//!
//! With `-- --shared-arms`, the other eight arms of `../shared/robots` too, each with the
//! UR5's gripper box scaled to its reach, on all four kinds, summed up apart.
//!
//! Run: `cargo bench -p loadplan-planner --bench clutter [-- --shared-arms]`.

#[path = "../tests/support/clutter.rs"]
mod clutter;

use clutter::{Arm, Kind};
use loadplan_planner::{Task, plan};
use loadplan_testkit as tk;

const PROBLEMS: usize = 10;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i]
}

fn main() {
    let root = tk::workspace_root();
    let mut arms = vec![(
        "loader6".to_string(),
        Arm::loader6(&root.join("robots/loader6")),
        vec![Kind::Cage, Kind::Box, Kind::Table],
    )];
    // The other shared arms, with about the reach their makers give (metres).
    let others = [
        ("ur10", 1.3),
        ("kuka_kr6r900_2", 0.9),
        ("abb_irb2400", 1.55),
        ("fanuc_m20ia", 1.8),
        ("staubli_rx160", 1.6),
        ("motoman_gp110", 2.2),
        ("abb_irb6640_185_280", 2.8),
        ("kuka_kr210l150", 3.1),
    ];
    let shared_arms = std::env::args().any(|a| a == "--shared-arms");
    match tk::shared_robots() {
        Some(dir) => {
            arms.insert(
                0,
                ("ur5".into(), Arm::ur5(&dir.join("ur5")), Kind::ALL.to_vec()),
            );
            if shared_arms {
                for (name, reach) in others {
                    let arm = Arm::shared(&dir.join(name), reach);
                    arms.push((name.into(), arm, Kind::ALL.to_vec()));
                }
            }
        }
        None => println!("../shared/robots not found: the UR5 problems are left out"),
    }
    let dir = tk::TempDir::new("bench-clutter");
    println!(
        "{:<19} {:<6} {:>8} {:>7} {:>11} {:>11} {:>6} {:>7} {:>7} {:>7}",
        "arm",
        "scene",
        "feasible",
        "solved",
        "median ms",
        "p95 ms",
        "ik",
        "search",
        "timing",
        "check"
    );
    // Per group (the UR5 and loader6; the other shared arms): times, feasible, solved.
    let mut groups = [(Vec::new(), 0, 0), (Vec::new(), 0, 0)];
    let mut failures = Vec::new();
    for (name, arm, kinds) in &arms {
        let (all_times, all_feasible, all_solved) =
            &mut groups[usize::from(name != "ur5" && name != "loader6")];
        for &kind in kinds {
            let (mut times, mut solved, mut feasible) = (Vec::new(), 0, 0);
            let mut shares = [0.0; 4];
            let mut seed = 0;
            while feasible < PROBLEMS && seed < 10 * PROBLEMS as u64 {
                seed += 1;
                let folder = dir.path().join(format!("{name}-{}-{seed}", kind.name()));
                let path = clutter::generate(kind, arm, seed, &folder).unwrap();
                let task = Task::load(&path).unwrap();
                if !clutter::feasible(&task) {
                    continue;
                }
                feasible += 1;
                let p = plan(&task);
                let t = &p.report.timings_ms;
                if p.report.outcome == "clear" {
                    solved += 1;
                } else if let Some(f) = &p.report.failure {
                    failures.push(format!("{name} {} seed {seed}: {}", kind.name(), f.message));
                }
                times.push(t.total);
                for (s, part) in
                    shares
                        .iter_mut()
                        .zip([t.ik, t.repair, t.timing + t.linear, t.check])
                {
                    *s += part;
                }
            }
            let total: f64 = times.iter().sum();
            all_times.extend(times.iter().copied());
            *all_feasible += feasible;
            *all_solved += solved;
            times.sort_by(f64::total_cmp);
            if times.is_empty() {
                println!("{name:<19} {:<6} {feasible:>8}", kind.name());
                continue;
            }
            let pct = |x: f64| format!("{:.0}%", 100.0 * x / total);
            println!(
                "{name:<19} {:<6} {feasible:>8} {solved:>7} {:>11.1} {:>11.1} {:>6} {:>7} {:>7} {:>7}",
                kind.name(),
                percentile(&times, 0.5),
                percentile(&times, 0.95),
                pct(shares[0]),
                pct(shares[1]),
                pct(shares[2]),
                pct(shares[3]),
            );
        }
    }
    for f in &failures {
        println!("not solved: {f}");
    }
    for ((mut times, feasible, solved), label) in groups.into_iter().zip(["all", "other arms"]) {
        times.sort_by(f64::total_cmp);
        if !times.is_empty() {
            println!(
                "{label}: {solved} of {feasible} feasible problems solved and certified ({:.1}%); median {:.1} ms, p95 {:.1} ms after loading",
                100.0 * solved as f64 / feasible as f64,
                percentile(&times, 0.5),
                percentile(&times, 0.95),
            );
        }
    }
}
