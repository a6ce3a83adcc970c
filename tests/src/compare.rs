//! Relative comparisons that collect every disagreement before failing.
//!
//! The error of a quantity is measured relative to its size, not entry by entry:
//! `max_i |actual_i - expected_i| / max(max_i |expected_i|, floor)`. Entry-wise
//! relative error is meaningless for entries that vanish by cancellation (a mass
//! matrix entry at a symmetric pose, a gravity torque at an upright pose); `floor` is
//! a characteristic magnitude of the quantity chosen by the caller for those cases
//! (for example `sum m |g| |r_C|` for the potential energy, whose value can cancel to 0).

use std::collections::BTreeMap;

/// `max_i |actual_i - expected_i| / max(max_i |expected_i|, floor)`; infinite on a
/// length mismatch or a non-finite value.
pub fn relative_error(actual: &[f64], expected: &[f64], floor: f64) -> f64 {
    if actual.len() != expected.len() {
        return f64::INFINITY;
    }
    let scale = expected.iter().fold(floor, |m, x| m.max(x.abs()));
    let mut worst: f64 = 0.0;
    for (a, e) in actual.iter().zip(expected) {
        if !a.is_finite() || !e.is_finite() {
            return f64::INFINITY;
        }
        worst = worst.max((a - e).abs());
    }
    if scale == 0.0 {
        worst
    } else {
        worst / scale
    }
}

/// Flattens nested rows (matrices, Christoffel arrays) for [`relative_error`].
pub fn flatten<R: AsRef<[f64]>>(rows: &[R]) -> Vec<f64> {
    rows.iter()
        .flat_map(|r| r.as_ref().iter().copied())
        .collect()
}

/// Step of [`central_differences`].
pub const DIFFERENCE_STEP: f64 = 1e-3;

/// Relative accuracy of [`central_differences`] of the dynamics: truncation
/// ~h⁴ = 1e-12 times the fifth derivative's scale, round-off ~ε |f| / h ≈ 2e-13 |f|;
/// 1e-8 leaves room for derivatives larger than the values (long lever arms).
pub const DIFFERENCE_TOLERANCE: f64 = 1e-8;

/// The Jacobian `[i][j] = ∂f_i/∂x_j` at `x` by fourth-order central differences
/// with step `h = DIFFERENCE_STEP`, `(−f(x+2h) + 8 f(x+h) − 8 f(x−h) + f(x−2h)) / 12h`.
pub fn central_differences(x: &[f64], f: impl Fn(&[f64]) -> Vec<f64>) -> Vec<Vec<f64>> {
    let h = DIFFERENCE_STEP;
    let columns: Vec<Vec<f64>> = (0..x.len())
        .map(|j| {
            let at = |k: f64| {
                let mut y = x.to_vec();
                y[j] += k * h;
                f(&y)
            };
            let (p2, p1, m1, m2) = (at(2.0), at(1.0), at(-1.0), at(-2.0));
            (0..p1.len())
                .map(|i| (-p2[i] + 8.0 * p1[i] - 8.0 * m1[i] + m2[i]) / (12.0 * h))
                .collect()
        })
        .collect();
    let rows = columns.first().map_or(0, Vec::len);
    (0..rows)
        .map(|i| columns.iter().map(|c| c[i]).collect())
        .collect()
}

/// Collects the worst error per quantity and every comparison above tolerance.
#[derive(Debug, Default)]
pub struct Checker {
    worst: BTreeMap<String, f64>,
    failures: Vec<String>,
}

impl Checker {
    /// A checker with no comparison yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records one comparison of `quantity` (a short name, e.g. `"paper_arm mass_matrix"`),
    /// `context` says where (state index, seed, ...). Returns the relative error.
    pub fn check(
        &mut self,
        quantity: &str,
        context: &str,
        actual: &[f64],
        expected: &[f64],
        tolerance: f64,
        floor: f64,
    ) -> f64 {
        let err = relative_error(actual, expected, floor);
        let worst = self.worst.entry(quantity.to_string()).or_insert(0.0);
        *worst = worst.max(err);
        if err.is_nan() || err > tolerance {
            self.failures.push(format!(
                "{quantity} ({context}): relative error {err:.3e} > {tolerance:.1e}\n    actual   {actual:?}\n    expected {expected:?}"
            ));
        }
        err
    }

    /// Records a boolean property.
    pub fn require(&mut self, ok: bool, message: impl FnOnce() -> String) {
        if !ok {
            self.failures.push(message());
        }
    }

    /// Worst relative error seen per quantity.
    pub fn worst(&self) -> &BTreeMap<String, f64> {
        &self.worst
    }

    /// Prints the worst errors (visible with `--nocapture`) and panics listing every
    /// failure, if any.
    pub fn finish(self, title: &str) {
        println!("{title}: worst relative errors");
        for (q, e) in &self.worst {
            println!("  {q:<50} {e:.3e}");
        }
        if !self.failures.is_empty() {
            let shown: Vec<&str> = self.failures.iter().take(40).map(String::as_str).collect();
            panic!(
                "{title}: {} disagreement(s):\n{}{}",
                self.failures.len(),
                shown.join("\n"),
                if self.failures.len() > shown.len() {
                    "\n..."
                } else {
                    ""
                }
            );
        }
    }
}
