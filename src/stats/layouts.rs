//! Intervals over layouts: where the maps of a study are a sample of layouts (generated mazes, draws of a
//! generator), the unit of replication is the layout, not the run, and with a handful of layouts a
//! bootstrap of them cannot hold its level (it draws from M values, and its percentiles ignore that M is
//! small). The interval is instead Student's t on the layout means: each layout's mean over its runs (a
//! difference of two settings on the same layout, for a paired comparison) is one observation, and the
//! t quantile with M - 1 degrees of freedom carries the uncertainty of estimating their spread from M of
//! them. This is the analysis of a two-level design by its cluster means (the mixed model's estimate of
//! the fixed effect for a balanced design, with its exact interval under normality).
//!
//! Layouts of several generator settings (maze sizes, say) are strata: the estimate weighs each
//! setting's mean by its share of the layouts, its variance is the sum of each setting's, and the degrees
//! of freedom are Welch and Satterthwaite's. A ratio over layouts is multiplicative, layout by layout:
//! the geometric mean over layouts of each layout's ratio of means, with Student's t on the log ratios
//! ([`layout_log_ratio`]). (Fieller's interval of the ratio of the two means over layouts,
//! [`layout_ratio`], is exact too, but where the layouts' levels differ much, as a maze's difficulty
//! does, a handful of them cannot tell the baseline's mean from 0, and it is unbounded.)
//! `rgoal coverage --simulated --maps M` measures these intervals against the two-level bootstrap at 2
//! to 20 layouts.

use super::dist::student_t_quantile;
use super::mean;

/// The fewest layouts an interval over layouts is given for: with two, a t interval has one degree of
/// freedom (its half-width is 12.7 standard errors) and a bootstrap of two layouts cannot hold its level.
pub const MIN_LAYOUTS: usize = 3;

/// Why an interval over layouts is refused where `what` ("2 layouts", "a setting of one layout") is
/// all there is, and what to do: the one message of every analysis that pools layouts.
pub fn too_few_layouts(what: &str) -> String {
    format!(
        "maps as replicates: {what} are too few for an interval over layouts (with 2, Student's t has 1 degree \
         of freedom: it is 12.7 standard errors wide and rests on the layouts' normality, which 2 cannot show; a \
         bootstrap of so few layouts does not hold its level; and one layout of a generator setting has no \
         spread to measure): give the study {MIN_LAYOUTS} or more layouts per setting (more map seeds), or treat \
         the maps as fixed (maps = fixed) for intervals on these layouts alone"
    )
}

/// A mean over layouts, stratified by generator setting: its estimate, the estimate's variance, and the
/// degrees of freedom of that variance.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Stratified {
    /// The estimate: each setting's mean over its layouts, weighed by its share of the layouts.
    pub estimate: f64,
    /// The variance of the estimate.
    pub variance: f64,
    /// Welch and Satterthwaite's degrees of freedom of the variance (M - 1 for one setting).
    pub df: f64,
    /// The layouts.
    pub layouts: usize,
}

impl Stratified {
    /// The stratified mean of `strata`, each a setting's values, one per layout (at least 2 each).
    pub fn of(strata: &[Vec<f64>]) -> Stratified {
        Stratified::paired_of(&pairs_of(strata, strata), 0).0
    }

    /// The 95% t interval of the estimate.
    pub fn interval(self) -> (f64, f64) {
        let half = student_t_quantile(0.975, self.df) * self.variance.sqrt();
        (self.estimate - half, self.estimate + half)
    }

    /// The stratified means of both sides of `strata` (each a setting's (x, y) per layout), and the
    /// covariance of the two estimates; `side` picks which is returned first (0: x, 1: y).
    fn paired_of(strata: &[Vec<(f64, f64)>], side: usize) -> (Stratified, Stratified, f64) {
        let total: usize = strata.iter().map(Vec::len).sum();
        let mut est = [0.0; 2];
        let mut var = [0.0; 2];
        let mut cov = 0.0;
        // Satterthwaite's denominators, per side.
        let mut df_terms = [0.0; 2];
        for s in strata.iter().filter(|s| !s.is_empty()) {
            let m = s.len() as f64;
            let w = m / total as f64;
            let xs: Vec<f64> = s.iter().map(|p| p.0).collect();
            let ys: Vec<f64> = s.iter().map(|p| p.1).collect();
            let (mx, my) = (mean(&xs), mean(&ys));
            let n1 = (m - 1.0).max(1.0);
            let sxx = xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>() / n1;
            let syy = ys.iter().map(|y| (y - my).powi(2)).sum::<f64>() / n1;
            let sxy = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum::<f64>() / n1;
            est[0] += w * mx;
            est[1] += w * my;
            for (k, s2) in [sxx, syy].into_iter().enumerate() {
                let v = w * w * s2 / m;
                var[k] += v;
                df_terms[k] += v * v / n1;
            }
            cov += w * w * sxy / m;
        }
        let side_of = |k: usize| Stratified {
            estimate: est[k],
            variance: var[k],
            df: if df_terms[k] > 0.0 {
                var[k] * var[k] / df_terms[k]
            } else {
                (total as f64 - 1.0).max(1.0)
            },
            layouts: total,
        };
        let (a, b) = (side_of(side), side_of(1 - side));
        (a, b, cov)
    }
}

/// The 95% t interval of the mean over layouts of `strata` (each a generator setting's layout means).
pub fn layout_mean_interval(strata: &[Vec<f64>]) -> (Stratified, (f64, f64)) {
    let s = Stratified::of(strata);
    (s, s.interval())
}

/// A difference of two settings over layouts, with its 95% t interval: paired (`x` and `y` measured on
/// the same layouts, each setting's pairs one per layout: the interval is of the mean difference) or
/// unpaired (two samples of layouts, as when the settings are map sizes: Welch's interval).
pub fn layout_difference(x: &[Vec<f64>], y: &[Vec<f64>], paired: bool) -> (Stratified, (f64, f64)) {
    let s = if paired {
        let d: Vec<Vec<f64>> = x
            .iter()
            .zip(y)
            .map(|(a, b)| a.iter().zip(b).map(|(p, q)| p - q).collect())
            .collect();
        Stratified::of(&d)
    } else {
        let (a, b) = (Stratified::of(x), Stratified::of(y));
        let variance = a.variance + b.variance;
        let df_terms = a.variance.powi(2) / a.df + b.variance.powi(2) / b.df;
        Stratified {
            estimate: a.estimate - b.estimate,
            variance,
            df: if df_terms > 0.0 {
                variance * variance / df_terms
            } else {
                (a.df + b.df).max(1.0)
            },
            layouts: a.layouts + b.layouts,
        }
    };
    (s, s.interval())
}

/// The ratio of two settings' means over layouts, with Fieller's 95% interval (paired or unpaired, as
/// [`layout_difference`]). Where the denominator's mean cannot be told from 0 at the 95% level the
/// interval is unbounded: `(-inf, inf)`.
pub fn layout_ratio(x: &[Vec<f64>], y: &[Vec<f64>], paired: bool) -> (f64, (f64, f64)) {
    let (sx, sy, cov) = if paired {
        Stratified::paired_of(&pairs_of(x, y), 0)
    } else {
        (Stratified::of(x), Stratified::of(y), 0.0)
    };
    let (a, b) = (sx.estimate, sy.estimate);
    let ratio = a / b;
    // Degrees of freedom: the smaller side's (conservative where they differ).
    let t = student_t_quantile(0.975, sx.df.min(sy.df));
    let t2 = t * t;
    let qa = b * b - t2 * sy.variance;
    if qa <= 0.0 {
        return (ratio, (f64::NEG_INFINITY, f64::INFINITY));
    }
    let qb = a * b - t2 * cov;
    let qc = a * a - t2 * sx.variance;
    let disc = qb * qb - qa * qc;
    if disc < 0.0 {
        return (ratio, (f64::NEG_INFINITY, f64::INFINITY));
    }
    let root = disc.sqrt();
    (ratio, ((qb - root) / qa, (qb + root) / qa))
}

/// The geometric mean over layouts of each layout's ratio of the two settings' means, with its 95%
/// interval: Student's t on the layouts' log ratios (paired: `x` and `y` on the same layouts, each
/// setting's values one per layout), or Welch's on the two samples' log means (unpaired). A layout mean
/// at or below 0 has no log: the ratio is then the ratio of the means, its interval unbounded.
pub fn layout_log_ratio(x: &[Vec<f64>], y: &[Vec<f64>], paired: bool) -> (f64, (f64, f64)) {
    let positive = |v: &[Vec<f64>]| v.iter().flatten().all(|m| *m > 0.0);
    if !positive(x) || !positive(y) {
        let (a, b) = (Stratified::of(x).estimate, Stratified::of(y).estimate);
        return (a / b, (f64::NEG_INFINITY, f64::INFINITY));
    }
    let ln = |v: &[Vec<f64>]| -> Vec<Vec<f64>> { v.iter().map(|s| s.iter().map(|m| m.ln()).collect()).collect() };
    let (d, (lo, hi)) = layout_difference(&ln(x), &ln(y), paired);
    (d.estimate.exp(), (lo.exp(), hi.exp()))
}

/// Each setting's values of `x` and `y`, layout by layout.
fn pairs_of(x: &[Vec<f64>], y: &[Vec<f64>]) -> Vec<Vec<(f64, f64)>> {
    x.iter()
        .zip(y)
        .map(|(a, b)| a.iter().copied().zip(b.iter().copied()).collect())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One setting of 4 layouts: the interval is mean +- t(3) s / 2, by hand.
    #[test]
    fn one_setting_is_students_t_on_the_layout_means() {
        let xs = vec![vec![1.0, 2.0, 3.0, 6.0]];
        let (s, (lo, hi)) = layout_mean_interval(&xs);
        assert_eq!(s.estimate, 3.0);
        assert_eq!(s.df, 3.0);
        // s^2 = (4 + 1 + 0 + 9) / 3 = 14 / 3; se = sqrt(14 / 3 / 4); t(0.975, 3) = 3.182446.
        let half = 3.182_446_305_284_263 * (14.0f64 / 12.0).sqrt();
        assert!(
            (lo - (3.0 - half)).abs() < 1e-9 && (hi - (3.0 + half)).abs() < 1e-9,
            "{lo} {hi}"
        );
    }

    /// Two settings of 3 and 5 layouts: the estimate weighs each setting's mean by its layouts, and the
    /// degrees of freedom are Satterthwaite's, between the smaller setting's and the sum's.
    #[test]
    fn settings_are_strata_with_satterthwaites_degrees_of_freedom() {
        let strata = vec![vec![1.0, 2.0, 3.0], vec![10.0, 11.0, 13.0, 9.0, 12.0]];
        let s = Stratified::of(&strata);
        assert!((s.estimate - (3.0 / 8.0 * 2.0 + 5.0 / 8.0 * 11.0)).abs() < 1e-12);
        let v1 = (3.0f64 / 8.0).powi(2) * 1.0 / 3.0;
        let v2 = (5.0f64 / 8.0).powi(2) * 2.5 / 5.0;
        assert!((s.variance - (v1 + v2)).abs() < 1e-12);
        let df = (v1 + v2).powi(2) / (v1 * v1 / 2.0 + v2 * v2 / 4.0);
        assert!((s.df - df).abs() < 1e-9);
        assert!(s.df > 2.0 && s.df < 6.0);
    }

    /// A paired difference is the t interval of the per-layout differences; an unpaired one is Welch's.
    #[test]
    fn a_paired_difference_is_t_on_the_differences_and_an_unpaired_one_is_welchs() {
        let x = vec![vec![5.0, 7.0, 9.0, 8.0]];
        let y = vec![vec![4.0, 5.0, 8.0, 5.0]];
        let (d, ci) = layout_difference(&x, &y, true);
        let (same, ci2) = layout_mean_interval(&[vec![1.0, 2.0, 1.0, 3.0]]);
        assert_eq!((d.estimate, ci), (same.estimate, ci2));
        let (w, _) = layout_difference(&x, &y, false);
        assert!((w.estimate - 1.75).abs() < 1e-12);
        let (vx, vy) = (Stratified::of(&x).variance, Stratified::of(&y).variance);
        assert!((w.variance - (vx + vy)).abs() < 1e-12);
    }

    /// The ratio over layouts is the geometric mean of the layouts' ratios, its interval t on their logs:
    /// two layouts of ratio 2 and 8 give 4, whatever their levels.
    #[test]
    fn the_ratio_over_layouts_is_the_geometric_mean_of_each_layouts_ratio() {
        let (r, (lo, hi)) = layout_log_ratio(&[vec![0.2, 0.008, 0.5]], &[vec![0.1, 0.001, 0.0625]], true);
        assert!((r - (2.0f64 * 8.0 * 8.0).cbrt()).abs() < 1e-12, "{r}");
        assert!(lo < r && r < hi);
        let (_, (lo, hi)) = layout_log_ratio(&[vec![0.2, 0.1, 0.3]], &[vec![0.1, 0.0, 0.2]], true);
        assert!(lo.is_infinite() && hi.is_infinite());
    }

    /// Fieller's interval holds its ratio, is asymmetric about it, and is unbounded where the
    /// denominator's mean cannot be told from 0.
    #[test]
    fn fiellers_ratio_holds_the_ratio_and_knows_when_it_is_unbounded() {
        let x = vec![vec![0.30, 0.33, 0.29, 0.35, 0.31]];
        let y = vec![vec![0.20, 0.21, 0.19, 0.23, 0.20]];
        let (r, (lo, hi)) = layout_ratio(&x, &y, true);
        assert!(lo < r && r < hi, "{lo} {r} {hi}");
        assert!((hi - r) != (r - lo));
        let z = vec![vec![0.01, -0.02, 0.03, -0.01, 0.0]];
        let (_, (lo, hi)) = layout_ratio(&x, &z, true);
        assert!(lo.is_infinite() && hi.is_infinite());
    }
}
