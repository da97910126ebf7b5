//! SVG line charts (plotters), rendered to a string so the caller writes it atomically.

use crate::OutputError;
use loadplan_trajectory::Trajectory;
use plotters::prelude::*;

/// One named curve: (x, y) points.
pub struct Series {
    /// Legend label.
    pub name: String,
    /// Points in drawing order.
    pub points: Vec<(f64, f64)>,
}

/// A line chart of `series` with thin vertical lines at `marks` (for example the key
/// times), as SVG text.
pub fn line_chart(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    marks: &[f64],
) -> Result<String, OutputError> {
    let fail = |e: String| OutputError(format!("cannot draw '{title}': {e}"));
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in series.iter().flat_map(|s| &s.points) {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return Err(fail("no points".into()));
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let pad = ((y1 - y0) * 0.05).max(1e-9);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (960, 540)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| fail(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .draw()
            .map_err(|e| fail(e.to_string()))?;
        for &m in marks {
            chart
                .draw_series(LineSeries::new(
                    [(m, y0), (m, y1)],
                    BLACK.mix(0.25).stroke_width(1),
                ))
                .map_err(|e| fail(e.to_string()))?;
        }
        for (i, s) in series.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            chart
                .draw_series(LineSeries::new(
                    s.points.iter().copied(),
                    color.stroke_width(2),
                ))
                .map_err(|e| fail(e.to_string()))?
                .label(s.name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| fail(e.to_string()))?;
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    Ok(svg)
}

/// What a derivative order is called and measured in, for chart labels.
pub fn quantity(order: usize) -> (&'static str, &'static str) {
    match order {
        0 => ("angle", "rad"),
        1 => ("angular velocity", "rad/s"),
        2 => ("angular acceleration", "rad/s^2"),
        _ => ("jerk", "rad/s^3"),
    }
}

/// A chart of derivative `order` of every joint of `trajectory` against time, sampled
/// every `dt`, with the key times marked.
pub fn trajectory_chart(
    trajectory: &Trajectory,
    order: usize,
    title: &str,
    dt: f64,
    marks: &[f64],
) -> Result<String, OutputError> {
    let times = trajectory.sample_times(dt);
    let series: Vec<Series> = trajectory
        .joint_names()
        .iter()
        .enumerate()
        .map(|(j, name)| Series {
            name: name.clone(),
            points: times
                .iter()
                .map(|&t| (t, trajectory.value(j, order, t)))
                .collect(),
        })
        .collect();
    let (what, unit) = quantity(order);
    line_chart(title, "t (s)", &format!("{what} ({unit})"), &series, marks)
}

/// The joint torques of `trajectory` every `dt`, one line per joint (`names`).
pub fn torque_chart(
    title: &str,
    names: &[&str],
    trajectory: &loadplan_trajectory::Trajectory,
    torques: &mut loadplan_planner::effort::Torques<'_, '_>,
    dt: f64,
) -> Result<String, OutputError> {
    let mut series: Vec<Series> = names
        .iter()
        .map(|n| Series {
            name: n.to_string(),
            points: Vec::new(),
        })
        .collect();
    let mut tau = vec![0.0; names.len()];
    for t in trajectory.sample_times(dt) {
        torques.at(trajectory, t, &mut tau);
        for (s, v) in series.iter_mut().zip(&tau) {
            s.points.push((t, *v));
        }
    }
    line_chart(title, "t (s)", "torque (N m)", &series, &[])
}
