//! The static part of the recording: for each case, the robot file, the arm's link
//! meshes at its base, the series styles of the metrics, the error bound and the
//! case's summary; logged once when the case starts (the layout is listed in the
//! crate docs).

use super::arm::{self, ArmKinematics, RobotDrawing};
use super::observer::RecordingError;
use super::style::{self, color, to_f32};
use super::{paths, plot2d, TRIAL_TIMELINE};
use generated::LinkShape;
use rerun::{RecordingStream, TimeColumn};
use runtime::observer::CaseInfo;

/// A case's arm, as drawn.
pub(crate) struct Arm {
    /// Distance between the cases' arm bases, and the arm's reach (m).
    pub spacing: f64,
    pub reach: f64,
    pub kinematics: Box<dyn ArmKinematics>,
    pub shapes: Vec<LinkShape>,
    pub link_names: Vec<String>,
    /// The prismatic joints' sleeves.
    pub sleeves: Vec<arm::PrismaticSleeve>,
}

/// The robot file, as a text document (once per robot).
pub(crate) fn log_robot_file(
    rec: &RecordingStream,
    robot: &str,
    drawing: &RobotDrawing,
) -> Result<(), RecordingError> {
    let doc = format!(
        "# robot `{robot}` ({})\n\n```yaml\n{}\n```\n",
        drawing.source,
        drawing.yaml.trim_end()
    );
    rec.log_static(
        paths::robot(robot),
        &rerun::TextDocument::from_markdown(doc),
    )?;
    Ok(())
}

/// The case's arm: its base (cases side by side), its label and a mesh per link
/// (its equivalent inertia box for a link without a shape, a small sphere for one
/// without mass either).
pub(crate) fn log_arm(
    rec: &RecordingStream,
    case: &CaseInfo,
    index: usize,
    kinematics: Box<dyn ArmKinematics>,
) -> Result<Arm, RecordingError> {
    let shapes = kinematics.shapes();
    let link_names = kinematics.link_names();
    let inertials = kinematics.inertials();
    let mut reference = Vec::new();
    kinematics.link_poses(&vec![0.0; kinematics.dof()], &mut reference);
    // The farthest point of any link's frustum or inertia box (its centre plus its
    // half-diagonal), so that the cases' arms do not overlap.
    let box_reach = reference
        .iter()
        .zip(&inertials)
        .filter_map(|(pose, link)| {
            let body = arm::equivalent_inertia_box(link)?;
            let c = body.center;
            let centre: Vec<f64> = (0..3)
                .map(|r| {
                    pose.translation[r] + (0..3).map(|k| pose.rotation[r][k] * c[k]).sum::<f64>()
                })
                .collect();
            let h = body.half_sizes;
            Some(
                centre.iter().map(|v| v * v).sum::<f64>().sqrt()
                    + (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt(),
            )
        })
        .fold(0.0f64, f64::max);
    let reach = arm::reach(&reference, &shapes).max(box_reach).max(0.2);
    let base = [1.6 * reach * index as f64, 0.0, 0.0];
    let arm_path = paths::arm(&case.name);
    rec.log_static(
        arm_path.as_str(),
        &rerun::Transform3D::from_translation(to_f32(base)),
    )?;
    rec.log_static(
        format!("{arm_path}/label"),
        &rerun::Points3D::new([[0.0f32, 0.0, 0.0]])
            .with_labels([case.name.clone()])
            .with_radii([0.02f32])
            .with_colors([color([230, 230, 230])]),
    )?;
    for (i, (shape, name)) in shapes.iter().zip(&link_names).enumerate() {
        if let LinkShape::Frustum {
            direction,
            length,
            base_radius,
            tip_radius,
        } = *shape
        {
            let mesh = arm::frustum_mesh(direction, length, base_radius, tip_radius, 24);
            let c = style::LINK_COLORS[i % style::LINK_COLORS.len()];
            rec.log_static(
                paths::link(&case.name, name),
                &rerun::Mesh3D::new(mesh.positions)
                    .with_vertex_normals(mesh.normals)
                    .with_triangle_indices(mesh.triangles)
                    .with_albedo_factor(c),
            )?;
        } else if let Some(body) = inertials.get(i).and_then(arm::equivalent_inertia_box) {
            // A link without a shape (a `body:`, every URDF import): its equivalent
            // inertia box, at its centre of mass along its principal axes.
            let c = style::LINK_COLORS[i % style::LINK_COLORS.len()];
            rec.log_static(
                paths::link(&case.name, name),
                &rerun::Boxes3D::from_centers_and_half_sizes(
                    [to_f32(body.center)],
                    [to_f32(body.half_sizes)],
                )
                .with_quaternions([rerun::Quaternion::from_xyzw(
                    body.rotation_xyzw.map(|v| v as f32),
                )])
                .with_fill_mode(rerun::FillMode::Solid)
                .with_colors([color(c)]),
            )?;
        } else {
            // Neither shape nor mass: a small sphere at its joint.
            rec.log_static(
                paths::link(&case.name, name),
                &rerun::Points3D::new([[0.0f32, 0.0, 0.0]]).with_radii([0.03f32]),
            )?;
        }
    }
    let sleeves = arm::prismatic_sleeves(kinematics.as_ref(), &shapes, reach);
    for sleeve in &sleeves {
        let name = &link_names[sleeve.link];
        let c = style::LINK_COLORS[sleeve.link % style::LINK_COLORS.len()];
        for (path, mesh, shade) in [
            (paths::sleeve(&case.name, name), sleeve.sleeve_mesh(24), 0.6),
            (
                format!("{}/rod", paths::link(&case.name, name)),
                sleeve.rod_mesh(24),
                1.0,
            ),
        ] {
            rec.log_static(
                path,
                &rerun::Mesh3D::new(mesh.positions)
                    .with_vertex_normals(mesh.normals)
                    .with_triangle_indices(mesh.triangles)
                    .with_albedo_factor(c.map(|v| (f64::from(v) * shade) as u8)),
            )?;
        }
    }
    Ok(Arm {
        sleeves,
        spacing: 1.6 * reach,
        reach,
        kinematics,
        shapes,
        link_names,
    })
}

/// Series styles of the case's metrics (static: they hold on every timeline). The
/// names are short (`pso |e1|`, `pso M1`, `pso log10 J`) so that the legends fit.
pub(crate) fn log_case_series_styles(
    rec: &RecordingStream,
    case: &CaseInfo,
    index: usize,
) -> Result<(), RecordingError> {
    let dof = case.dof;
    let joint_series = |prefix: &str, suffix: &str| -> rerun::SeriesLines {
        rerun::SeriesLines::new()
            .with_names((0..dof).map(|i| format!("{} {prefix}{}{suffix}", case.name, i + 1)))
            .with_colors((0..dof).map(|i| color(style::joint_color(index, i))))
            .with_widths([2.0f32])
    };
    rec.log_static(
        paths::metric(&case.name, "max_abs_error"),
        &joint_series("|e", "|"),
    )?;
    rec.log_static(
        paths::metric(&case.name, "rms_error"),
        &joint_series("e", ""),
    )?;
    rec.log_static(paths::metric(&case.name, "gains"), &joint_series("M", ""))?;
    for (name, label) in [("cost", "J"), ("log10_cost", "log10 J")] {
        rec.log_static(
            paths::metric(&case.name, name),
            &rerun::SeriesLines::new()
                .with_names([format!("{} {label}", case.name)])
                .with_colors([color(style::joint_color(index, 0))])
                .with_widths([2.0f32]),
        )?;
    }
    Ok(())
}

/// The first trial from which every joint stays below the error bound, `trial`, as a
/// marker in the convergence view at that trial's largest `max |e_i|`, `peak`.
pub(crate) fn log_first_converged(
    rec: &RecordingStream,
    case: &CaseInfo,
    index: usize,
    trial: usize,
    peak: f64,
) -> Result<(), RecordingError> {
    let path = paths::metric(&case.name, "first_converged");
    rec.log_static(
        path.as_str(),
        &rerun::SeriesPoints::new()
            .with_names([format!("{} converged: trial {trial}", case.name)])
            .with_colors([color(style::converged_color(index))])
            .with_markers([rerun::components::MarkerShape::Diamond])
            .with_marker_sizes([6.0f32]),
    )?;
    rec.send_columns(
        path.as_str(),
        [TimeColumn::new_sequence(TRIAL_TIMELINE, [trial as i64])],
        rerun::Scalars::new([peak]).columns_of_unit_batches()?,
    )?;
    Ok(())
}

/// The case's distinct error bounds with their unit: `0.008 rad` when every joint has
/// the same bound, else each with its joints, `0.002 m (e3)`.
pub(crate) fn bound_labels(case: &CaseInfo) -> Vec<String> {
    let groups = plot2d::bound_groups(&case.error_bounds, &case.joint_units);
    let single = groups.len() == 1;
    groups
        .iter()
        .map(|g| {
            if single {
                format!("{} {}", g.bound, g.unit)
            } else {
                format!("{} {} ({})", g.bound, g.unit, g.joint_names())
            }
        })
        .collect()
}

/// The error bounds, spanning the case's trial range: one line per distinct bound of
/// the joints (each in its joints' unit).
pub(crate) fn log_error_bound(
    rec: &RecordingStream,
    case: &CaseInfo,
) -> Result<(), RecordingError> {
    let groups = plot2d::bound_groups(&case.error_bounds, &case.joint_units);
    rec.log_static(
        paths::ERROR_BOUND,
        &rerun::SeriesLines::new()
            .with_names(bound_labels(case).iter().map(|l| format!("bound {l}")))
            .with_colors((0..groups.len()).map(|g| color(style::bound_color(g))))
            .with_widths([1.5f32]),
    )?;
    let values: Vec<f64> = groups.iter().map(|g| g.bound).collect();
    rec.send_columns(
        paths::ERROR_BOUND,
        [TimeColumn::new_sequence(
            TRIAL_TIMELINE,
            [0i64, case.trials as i64],
        )],
        rerun::Scalars::new(values.iter().chain(&values).copied())
            .columns([values.len(), values.len()])?,
    )?;
    Ok(())
}

/// The case's settings, as a text document.
pub(crate) fn log_case_summary(
    rec: &RecordingStream,
    case: &CaseInfo,
) -> Result<(), RecordingError> {
    let mut summary = format!(
        "# case `{}`\n\n- schedule: {}\n- robot: {}\n- trials: {}\n- dt: {} s, {} samples per trial\n- error bound: {}\n",
        case.name,
        case.schedule,
        case.robot,
        case.trials,
        case.dt,
        case.samples,
        bound_labels(case).join(", ")
    );
    if !case.gain_lower.is_empty() {
        summary.push_str(&format!(
            "- PSO box: lower {:?}, upper {:?}\n",
            case.gain_lower, case.gain_upper
        ));
    }
    rec.log_static(
        paths::summary(&case.name),
        &rerun::TextDocument::from_markdown(summary),
    )?;
    Ok(())
}
