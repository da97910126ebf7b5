//! A plan's files: the trajectory (CSV samples and exact JSON), the report, the plots and
//! the 3D view, written into one folder at once.

use crate::OutputError;
use crate::files::OutputFolder;
use crate::{plot, view};
use loadplan_planner::effort::{self, Torques};
use loadplan_planner::{Plan, PlanReport, Task};
use loadplan_trajectory::Trajectory;
use std::fmt::Write as _;
use std::path::Path;

/// The files `plan` writes into its output folder.
const OUTPUTS: &[&str] = &[
    "trajectory.csv",
    "trajectory.json",
    "report.json",
    "*.svg",
    "view.html",
];

/// `report.json`'s text: the report, pretty-printed.
pub fn report_json(report: &PlanReport) -> String {
    serde_json::to_string_pretty(report).expect("reports serialize")
}

/// Writes what `plan` writes into the folder `out` (all at once, replacing the files of
/// an earlier plan there): `report.json` always; when the plan succeeded also
/// `trajectory.csv` and the plots (sampled every `dt` seconds), `trajectory.json` and
/// `view.html`. Returns the view's notes (meshes it reduced, visuals it could not show).
pub fn write_plan(
    task: &Task,
    result: &Plan,
    out: &Path,
    dt: f64,
) -> Result<Vec<String>, OutputError> {
    let folder = OutputFolder::new(out, OUTPUTS)?;
    let mut notes = Vec::new();
    if let Some(trajectory) = &result.trajectory {
        let (dynamics, gravity) = effort::dynamics_of(&task.robot, &task.scene, task.gravity);
        let mut torques = dynamics
            .has_mass()
            .then(|| effort::Torques::new(&dynamics, gravity));
        folder.write(
            "trajectory.csv",
            trajectory_csv(trajectory, dt, torques.as_mut()).as_bytes(),
        )?;
        if let Some(torques) = torques.as_mut() {
            let svg = plot::torque_chart(
                &format!("{} - joint torques", task.name),
                &task.robot.active_joint_names(),
                trajectory,
                torques,
                dt,
            )?;
            folder.write("torque.svg", svg.as_bytes())?;
        }
        folder.write("trajectory.json", trajectory.to_json().as_bytes())?;
        let marks: Vec<f64> = result.report.keys.iter().filter_map(|k| k.time).collect();
        for (order, file) in [
            (0, "position"),
            (1, "velocity"),
            (2, "acceleration"),
            (3, "jerk"),
        ] {
            let (what, _) = plot::quantity(order);
            let svg = plot::trajectory_chart(
                trajectory,
                order,
                &format!("{} - joint {what}", task.name),
                dt,
                &marks,
            )?;
            folder.write(&format!("{file}.svg"), svg.as_bytes())?;
        }
        let world = task.world().map_err(|e| OutputError(e.to_string()))?;
        let check = result
            .report
            .clearance
            .as_ref()
            .expect("a planned trajectory has its clearance check");
        let keys: Vec<(String, f64)> = result
            .report
            .keys
            .iter()
            .filter_map(|k| Some((k.name.clone(), k.time?)))
            .collect();
        let page = view::page(&view::ViewInput {
            title: &task.name,
            world: &world,
            scene: &task.scene,
            trajectory,
            tool: task.tool,
            keys: &keys,
            check,
        });
        notes.extend(page.notes);
        folder.write("view.html", page.html.as_bytes())?;
        let series = [
            plot::Series {
                name: "nearest pair".into(),
                points: page.clearance,
            },
            plot::Series {
                name: "margin".into(),
                points: vec![
                    (trajectory.start(), task.scene.margin),
                    (trajectory.end(), task.scene.margin),
                ],
            },
        ];
        let svg = plot::line_chart(
            &format!("{} - clearance", task.name),
            "t (s)",
            "clearance (m)",
            &series,
            &marks,
        )?;
        folder.write("clearance.svg", svg.as_bytes())?;
    }
    folder.write("report.json", report_json(&result.report).as_bytes())?;
    folder.commit()?;
    Ok(notes)
}

/// The samples of `trajectory` every `dt` seconds (and at its end) as CSV: `t`, then
/// `NAME.pos,NAME.vel,NAME.acc,NAME.jerk` for each joint, and `NAME.effort` (N m, N) when
/// `torques` is given; numbers in shortest round-trip form. Written by the `csv` crate
/// (a joint name with a comma or a quote is quoted).
pub fn trajectory_csv(
    trajectory: &Trajectory,
    dt: f64,
    mut torques: Option<&mut Torques<'_, '_>>,
) -> String {
    let mut csv = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let quantities: &[&str] = if torques.is_some() {
        &["pos", "vel", "acc", "jerk", "effort"]
    } else {
        &["pos", "vel", "acc", "jerk"]
    };
    let mut header = vec!["t".to_string()];
    for name in trajectory.joint_names() {
        header.extend(quantities.iter().map(|q| format!("{name}.{q}")));
    }
    let written = "a CSV record goes into memory";
    csv.write_record(&header).expect(written);
    let mut state = trajectory.state(trajectory.start());
    let mut tau = vec![0.0; trajectory.dof()];
    let mut field = String::new();
    let mut put = |csv: &mut csv::Writer<Vec<u8>>, value: f64| {
        field.clear();
        let _ = write!(field, "{value}");
        csv.write_field(&field).expect(written);
    };
    for t in trajectory.sample_times(dt) {
        trajectory.state_into(t, &mut state);
        if let Some(torques) = torques.as_deref_mut() {
            torques.of(&state, &mut tau);
        }
        put(&mut csv, t);
        for j in 0..trajectory.dof() {
            for value in [
                state.position[j],
                state.velocity[j],
                state.acceleration[j],
                state.jerk[j],
            ] {
                put(&mut csv, value);
            }
            if torques.is_some() {
                put(&mut csv, tau[j]);
            }
        }
        csv.write_record(None::<&[u8]>).expect(written);
    }
    let bytes = csv.into_inner().expect(written);
    String::from_utf8(bytes).expect("the fields are UTF-8")
}
