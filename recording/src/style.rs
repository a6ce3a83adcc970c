//! Colours of the recording: one hue per joint (strong for the first case, pale
//! for the others) and a viridis-like colour map for PSO costs.

/// Strong and pale variants of ten hues (the "tab20" palette).
const JOINT_COLORS: [([u8; 3], [u8; 3]); 10] = [
    ([31, 119, 180], [174, 199, 232]),
    ([255, 127, 14], [255, 187, 120]),
    ([44, 160, 44], [152, 223, 138]),
    ([214, 39, 40], [255, 152, 150]),
    ([148, 103, 189], [197, 176, 213]),
    ([140, 86, 75], [196, 156, 148]),
    ([227, 119, 194], [247, 182, 210]),
    ([127, 127, 127], [199, 199, 199]),
    ([188, 189, 34], [219, 219, 141]),
    ([23, 190, 207], [158, 218, 229]),
];

/// Colour of joint `joint`'s series in case number `case` (0 = strong).
pub fn joint_color(case: usize, joint: usize) -> [u8; 3] {
    let (strong, pale) = JOINT_COLORS[joint % JOINT_COLORS.len()];
    if case == 0 {
        strong
    } else {
        pale
    }
}

/// Red of the error-bound line.
pub const BOUND_COLOR: [u8; 3] = [230, 30, 30];

/// Reds of the bound lines when the joints' bounds differ (cycled): the first is
/// [`BOUND_COLOR`].
const BOUND_COLORS: [[u8; 3]; 3] = [BOUND_COLOR, [255, 150, 150], [160, 0, 40]];

/// Colour of bound group `group` (0: [`BOUND_COLOR`]).
pub fn bound_color(group: usize) -> [u8; 3] {
    BOUND_COLORS[group % BOUND_COLORS.len()]
}
/// The first-converged-trial marker of case number `case` (0: the first case, brighter).
pub fn converged_color(case: usize) -> [u8; 3] {
    if case == 0 {
        [255, 255, 255]
    } else {
        [190, 190, 190]
    }
}
/// Desired end-effector path.
pub const DESIRED_PATH_COLOR: [u8; 3] = [240, 240, 240];
/// Actual end-effector path.
pub const ACTUAL_PATH_COLOR: [u8; 3] = [255, 140, 0];
/// Particles whose simulation diverged (infinite cost) or was pruned (cost unknown).
pub const DIVERGED_COLOR: [u8; 3] = [110, 110, 110];
/// The line from the chosen gains' label to their ball.
pub const LEADER_COLOR: [u8; 3] = [200, 200, 200];
/// The global best's path through the iterations.
pub const GBEST_COLOR: [u8; 3] = [255, 60, 60];

/// Link colours of the arms (cycled).
pub const LINK_COLORS: [[u8; 3]; 4] = [
    [90, 140, 200],
    [220, 160, 60],
    [120, 190, 120],
    [200, 110, 170],
];

/// Viridis anchors, from low (purple) to high (yellow).
const VIRIDIS: [[f64; 3]; 5] = [
    [68.0, 1.0, 84.0],
    [59.0, 82.0, 139.0],
    [33.0, 145.0, 140.0],
    [94.0, 201.0, 98.0],
    [253.0, 231.0, 37.0],
];

/// Colour for `x` in `[0, 1]` (clamped): 0 is purple, 1 is yellow.
pub fn viridis(x: f64) -> [u8; 3] {
    let x = if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let scaled = x * (VIRIDIS.len() - 1) as f64;
    let i = (scaled.floor() as usize).min(VIRIDIS.len() - 2);
    let w = scaled - i as f64;
    let mut out = [0u8; 3];
    for c in 0..3 {
        out[c] = (VIRIDIS[i][c] * (1.0 - w) + VIRIDIS[i + 1][c] * w).round() as u8;
    }
    out
}

/// The lowest and highest finite positive cost of `costs`: the ends of the swarm's
/// colour scale ([`cost_color`]); `None` when there is none.
pub fn cost_range(costs: &[f64]) -> Option<[f64; 2]> {
    costs
        .iter()
        .filter(|c| c.is_finite() && **c > 0.0)
        .fold(None, |range, &c| match range {
            None => Some([c, c]),
            Some([lo, hi]) => Some([lo.min(c), hi.max(c)]),
        })
}

/// Colour for a PSO cost on the log scale of `range` ([`cost_range`]): its lowest cost
/// yellow, its highest purple; a non-finite cost grey.
pub fn cost_color(cost: f64, range: Option<[f64; 2]>) -> [u8; 3] {
    match range {
        _ if !cost.is_finite() => DIVERGED_COLOR,
        Some([lo, hi]) if cost > 0.0 && hi > lo => {
            viridis(1.0 - (cost.ln() - lo.ln()) / (hi.ln() - lo.ln()))
        }
        _ => viridis(1.0),
    }
}

/// Colours for PSO costs: on a log scale between the lowest and highest finite
/// cost, lowest cost yellow, highest purple; non-finite costs grey.
pub fn cost_colors(costs: &[f64]) -> Vec<[u8; 3]> {
    let range = cost_range(costs);
    costs.iter().map(|&c| cost_color(c, range)).collect()
}

/// `steps` costs spaced evenly on the log scale of `range`, lowest first, with their
/// colours: the swarm view's colour legend.
pub fn cost_scale(range: [f64; 2], steps: usize) -> Vec<(f64, [u8; 3])> {
    let [lo, hi] = range;
    (0..steps)
        .map(|k| {
            let x = k as f64 / (steps.max(2) - 1) as f64;
            let cost = if k + 1 == steps {
                hi
            } else {
                lo * (hi / lo).powf(x)
            };
            (cost, cost_color(cost, Some(range)))
        })
        .collect()
}

/// Rerun's `f32` position from an `f64` one.
pub fn to_f32(v: [f64; 3]) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

/// Rerun's colour from RGB bytes.
pub fn color(c: [u8; 3]) -> rerun::Color {
    rerun::Color::from_rgb(c[0], c[1], c[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_ends_and_clamps() {
        assert_eq!(viridis(0.0), [68, 1, 84]);
        assert_eq!(viridis(1.0), [253, 231, 37]);
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(0.5), [33, 145, 140]);
    }

    #[test]
    fn cheapest_particle_is_yellow_and_diverged_is_grey() {
        let colors = cost_colors(&[10.0, 0.1, f64::INFINITY, 1.0]);
        assert_eq!(colors[1], viridis(1.0));
        assert_eq!(colors[0], viridis(0.0));
        assert_eq!(colors[2], DIVERGED_COLOR);
        // 1.0 is halfway between 0.1 and 10 on a log scale.
        assert_eq!(colors[3], viridis(0.5));
        assert_eq!(
            cost_range(&[10.0, 0.1, f64::INFINITY, 1.0, 0.0]),
            Some([0.1, 10.0])
        );
        assert_eq!(cost_range(&[f64::INFINITY, f64::NAN]), None);
    }

    /// The legend's steps: the range's ends exactly, yellow to purple, evenly on the log
    /// scale (the middle of 1e-6 ..= 1e-4 is 1e-5, coloured as a particle there is).
    #[test]
    fn the_cost_scale_runs_from_the_lowest_to_the_highest_cost() {
        let scale = cost_scale([1e-6, 1e-4], 5);
        assert_eq!(scale.len(), 5);
        assert_eq!(scale[0], (1e-6, viridis(1.0)));
        assert_eq!(scale[4], (1e-4, viridis(0.0)));
        assert!((scale[2].0 / 1e-5 - 1.0).abs() < 1e-12, "{scale:?}");
        assert_eq!(scale[2].1, cost_colors(&[1e-6, 1e-5, 1e-4])[1]);
        assert!(scale.windows(2).all(|w| w[0].0 < w[1].0));
    }
}
