//! The paper's §2 baseline (Fig. 2): least-squares polynomial surfaces
//! h = f(u, v) of total order n fitted to the mesh vertices (Eq. 1 in two
//! variables). Well conditioned: coordinates scaled to [-1, 1], a basis of
//! Legendre products P_i(u)·P_j(v) with i + j ≤ n, solved by Householder QR.

use glam::DVec3;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::BaselineError;

/// Which coordinate is the height; the other two are the domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HeightAxis {
    /// x = f(y, z).
    X,
    /// y = f(x, z).
    Y,
    /// z = f(x, y), as in the paper.
    #[default]
    Z,
}

impl HeightAxis {
    /// (domain u, domain v, height) of a point.
    fn split(self, p: DVec3) -> (f64, f64, f64) {
        match self {
            HeightAxis::X => (p.y, p.z, p.x),
            HeightAxis::Y => (p.x, p.z, p.y),
            HeightAxis::Z => (p.x, p.y, p.z),
        }
    }
}

/// A fitted polynomial height function.
#[derive(Debug, Clone, PartialEq)]
pub struct HeightFit {
    pub order: usize,
    pub axis: HeightAxis,
    /// Centre and half-width of each domain coordinate (scaled to [-1, 1]).
    pub centre: [f64; 2],
    pub half: [f64; 2],
    /// Exponent pairs (i, j) of the Legendre products, in coefficient order.
    pub terms: Vec<(usize, usize)>,
    pub coefficients: Vec<f64>,
    /// max |R_ii| / min |R_ii| of the QR factor: a cheap conditioning estimate.
    pub conditioning: f64,
}

/// How well a fit matches the points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitQuality {
    /// Largest |height − fit|, mm.
    pub max_error: f64,
    /// Root mean square of the residuals, mm.
    pub rms_error: f64,
    /// Coefficient of determination 1 − SS_res / SS_tot.
    pub r_squared: f64,
}

/// Number of coefficients of a polynomial of total order `n` in two variables.
pub fn term_count(order: usize) -> usize {
    (order + 1) * (order + 2) / 2
}

/// Fits the height `axis` of `points` as a polynomial of total order
/// `order` in the other two coordinates, by least squares.
///
/// Needs at least as many points as coefficients ([`term_count`]) and a
/// domain of non-zero width in both coordinates.
pub fn fit_height(points: &[DVec3], order: usize, axis: HeightAxis) -> Result<HeightFit, BaselineError> {
    let terms = legendre_terms(order);
    if points.len() < terms.len() {
        return Err(BaselineError::TooFewPoints { order, terms: terms.len(), points: points.len() });
    }
    if points.iter().any(|p| !p.is_finite()) {
        return Err(BaselineError::Parameter { field: "points", reason: "a point is not finite".into() });
    }
    let (centre, half) = domain_scale(points, axis)?;
    let mut fit = HeightFit { order, axis, centre, half, terms, coefficients: Vec::new(), conditioning: 1.0 };
    let a = fill_design(&fit, points, DMatrix::zeros(points.len(), fit.terms.len()));
    let b = DVector::from_iterator(points.len(), points.iter().map(|p| axis.split(*p).2));
    let (coefficients, conditioning) = least_squares_qr(a, b)?;
    fit.coefficients = coefficients;
    fit.conditioning = conditioning;
    Ok(fit)
}

/// All (i, j) with i + j ≤ order, by total degree then by i descending.
fn legendre_terms(order: usize) -> Vec<(usize, usize)> {
    (0..=order).flat_map(|d| (0..=d).rev().map(move |i| (i, d - i))).collect()
}

fn domain_scale(points: &[DVec3], axis: HeightAxis) -> Result<([f64; 2], [f64; 2]), BaselineError> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        let (u, v, _) = axis.split(*p);
        for (k, x) in [u, v].into_iter().enumerate() {
            lo[k] = lo[k].min(x);
            hi[k] = hi[k].max(x);
        }
    }
    let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    let half = [0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1])];
    if !(half[0] > 0.0 && half[1] > 0.0) {
        return Err(BaselineError::DegenerateDomain);
    }
    Ok((centre, half))
}

/// Legendre polynomials P_0..=P_n at x, by Bonnet's recursion.
pub fn legendre(n: usize, x: f64, out: &mut Vec<f64>) {
    out.clear();
    out.push(1.0);
    if n >= 1 {
        out.push(x);
    }
    for k in 1..n {
        let next = ((2 * k + 1) as f64 * x * out[k] - k as f64 * out[k - 1]) / (k + 1) as f64;
        out.push(next);
    }
}

fn fill_design(fit: &HeightFit, points: &[DVec3], mut a: DMatrix<f64>) -> DMatrix<f64> {
    let (mut pu, mut pv) = (Vec::new(), Vec::new());
    for (r, p) in points.iter().enumerate() {
        fit.basis_at(*p, &mut pu, &mut pv);
        for (c, &(i, j)) in fit.terms.iter().enumerate() {
            a[(r, c)] = pu[i] * pv[j];
        }
    }
    a
}

/// Solves min |A x − b| by Householder QR; returns x and max|R_ii|/min|R_ii|.
fn least_squares_qr(a: DMatrix<f64>, b: DVector<f64>) -> Result<(Vec<f64>, f64), BaselineError> {
    let n = a.ncols();
    let qr = a.qr();
    let mut qtb = b;
    qr.q_tr_mul(&mut qtb);
    let r = qr.r();
    let diag: Vec<f64> = (0..n).map(|i| r[(i, i)].abs()).collect();
    let (dmin, dmax) = diag.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &d| (lo.min(d), hi.max(d)));
    if dmin.is_nan() || dmin <= 0.0 {
        return Err(BaselineError::Parameter {
            field: "order",
            reason: "the points do not determine every coefficient (rank-deficient fit)".into(),
        });
    }
    let rhs = qtb.rows(0, n).into_owned();
    let x = r
        .solve_upper_triangular(&rhs)
        .ok_or(BaselineError::Parameter { field: "order", reason: "singular triangular factor".into() })?;
    Ok((x.iter().copied().collect(), dmax / dmin))
}

impl HeightFit {
    fn basis_at(&self, p: DVec3, pu: &mut Vec<f64>, pv: &mut Vec<f64>) {
        let (u, v, _) = self.axis.split(p);
        legendre(self.order, (u - self.centre[0]) / self.half[0], pu);
        legendre(self.order, (v - self.centre[1]) / self.half[1], pv);
    }

    /// The fitted height over the domain coordinates of `p` (its height is ignored).
    pub fn height_at(&self, p: DVec3) -> f64 {
        let (mut pu, mut pv) = (Vec::new(), Vec::new());
        self.basis_at(p, &mut pu, &mut pv);
        self.terms.iter().zip(&self.coefficients).map(|(&(i, j), c)| c * pu[i] * pv[j]).sum()
    }

    /// Max error, RMS error and R² of the fit on `points`.
    pub fn quality(&self, points: &[DVec3]) -> FitQuality {
        let heights: Vec<f64> = points.iter().map(|p| self.axis.split(*p).2).collect();
        let n = heights.len().max(1) as f64;
        let mean = heights.iter().sum::<f64>() / n;
        let (mut ss_res, mut ss_tot, mut max_error) = (0.0, 0.0, 0.0f64);
        for (p, h) in points.iter().zip(&heights) {
            let e = h - self.height_at(*p);
            ss_res += e * e;
            ss_tot += (h - mean) * (h - mean);
            max_error = max_error.max(e.abs());
        }
        let r_squared = if ss_tot > 0.0 { 1.0 - ss_res / ss_tot } else { f64::NAN };
        FitQuality { max_error, rms_error: (ss_res / n).sqrt(), r_squared }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scattered(n: usize, height: impl Fn(f64, f64) -> f64) -> Vec<DVec3> {
        let mut seed = 7u64;
        let mut rnd = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| {
                let (x, y) = (rnd() * 800.0 - 300.0, rnd() * 500.0 + 20.0);
                DVec3::new(x, y, height(x, y))
            })
            .collect()
    }

    #[test]
    fn legendre_matches_closed_forms() {
        let mut p = Vec::new();
        legendre(4, 0.3, &mut p);
        let x: f64 = 0.3;
        assert!((p[2] - 0.5 * (3.0 * x * x - 1.0)).abs() < 1e-15);
        assert!((p[3] - 0.5 * (5.0 * x.powi(3) - 3.0 * x)).abs() < 1e-15);
        assert!((p[4] - (35.0 * x.powi(4) - 30.0 * x * x + 3.0) / 8.0).abs() < 1e-15);
    }

    #[test]
    fn cubic_surface_is_fitted_exactly() {
        let f = |x: f64, y: f64| 12.0 + 0.3 * x - 0.2 * y + 1e-3 * x * y - 2e-6 * x.powi(3) + 5e-6 * x * y * y;
        let points = scattered(200, f);
        for order in [3, 5, 8] {
            let fit = fit_height(&points, order, HeightAxis::Z).unwrap();
            let q = fit.quality(&points);
            assert!(q.max_error < 1e-6, "order {order}: max error {}", q.max_error);
            assert!((q.r_squared - 1.0).abs() < 1e-12);
            // Off the samples too: the fit is the polynomial itself.
            let p = DVec3::new(123.0, 321.0, 0.0);
            assert!((fit.height_at(p) - f(p.x, p.y)).abs() < 1e-6);
        }
        // Too low an order cannot be exact.
        let q = fit_height(&points, 2, HeightAxis::Z).unwrap().quality(&points);
        assert!(q.max_error > 1e-2);
    }

    #[test]
    fn height_axis_chooses_the_domain() {
        // y = 3 + 2x − z² fitted as y over (x, z).
        let points: Vec<DVec3> = scattered(60, |_, _| 0.0)
            .into_iter()
            .map(|p| DVec3::new(p.x, 3.0 + 2.0 * p.x - 1e-3 * p.y * p.y, p.y))
            .collect();
        let q = fit_height(&points, 2, HeightAxis::Y).unwrap().quality(&points);
        assert!(q.max_error < 1e-6, "{}", q.max_error);
    }

    #[test]
    fn rejects_too_few_points_and_flat_domains() {
        let points = scattered(10, |x, _| x);
        assert_eq!(term_count(4), 15);
        assert!(matches!(
            fit_height(&points, 4, HeightAxis::Z),
            Err(BaselineError::TooFewPoints { order: 4, terms: 15, points: 10 })
        ));
        let line: Vec<DVec3> = (0..20).map(|i| DVec3::new(i as f64, 5.0, 1.0)).collect();
        assert!(matches!(fit_height(&line, 1, HeightAxis::Z), Err(BaselineError::DegenerateDomain)));
    }
}
