//! The paper's Fig. 2 on quarter_ellipsoid.stl: fit z = f(x, y) of total
//! order 1..=N to the mesh vertices and print order, terms, max error at
//! the vertices, RMS, R², the max error against the exact surface
//! z = 500·sqrt(1 − x²/1000² − y²/500²) at the triangle centroids' (x, y)
//! (between the samples), a conditioning estimate and the median time.
//!
//! `cargo run --release --example polyfit [max_order] [runs] [--monomial]`
//! `--monomial` fits raw powers x^i y^j in mm (no scaling, QR), the
//! ill-conditioned basis, to show where the paper's divergence comes from.

#[path = "../tests/common/meshes.rs"]
mod meshes;

use std::time::Instant;

use glam::DVec3;
use mft::baseline::polyfit::{fit_height, term_count, HeightAxis};
use nalgebra::{DMatrix, DVector};

fn exact_z(x: f64, y: f64) -> f64 {
    500.0 * (1.0 - (x / 1000.0).powi(2) - (y / 500.0).powi(2)).max(0.0).sqrt()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let monomial = args.iter().any(|a| a == "--monomial");
    let mut numbers = args.iter().filter_map(|a| a.parse::<usize>().ok());
    let max_order = numbers.next().unwrap_or(40);
    let runs = numbers.next().unwrap_or(3).max(1);
    let part = meshes::load("quarter_ellipsoid.stl");
    let mesh = part.mesh;
    let points = mesh.positions.clone();
    let centroids: Vec<DVec3> = (0..mesh.face_count())
        .map(|f| {
            let [a, b, c] = mesh.corners(f);
            let m = (a + b + c) / 3.0;
            DVec3::new(m.x, m.y, exact_z(m.x, m.y))
        })
        .collect();
    let basis = if monomial { "raw monomials x^i y^j (mm), QR" } else { "Legendre products on [-1,1]², QR" };
    println!("quarter_ellipsoid.stl: {} vertices, {} triangles; z = f(x, y); {basis}", points.len(), mesh.face_count());
    println!("| order | terms | max error (mm) | RMS (mm) | R² | max error at centroids vs exact (mm) | cond. est. | time (ms) |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|");
    for order in 1..=max_order {
        let mut times = Vec::new();
        let mut row = String::new();
        for _ in 0..runs {
            let start = Instant::now();
            row = if monomial {
                monomial_row(&points, &centroids, order)
            } else {
                legendre_row(&points, &centroids, order)
            };
            times.push(start.elapsed().as_secs_f64());
        }
        times.sort_by(f64::total_cmp);
        println!("| {order} | {} | {row} | {:.1} |", term_count(order), times[times.len() / 2] * 1e3);
    }
}

fn legendre_row(points: &[DVec3], centroids: &[DVec3], order: usize) -> String {
    match fit_height(points, order, HeightAxis::Z) {
        Ok(fit) => {
            let q = fit.quality(points);
            let off = fit.quality(centroids);
            format!(
                "{:.3} | {:.3} | {:.8} | {:.3} | {:.1e}",
                q.max_error, q.rms_error, q.r_squared, off.max_error, fit.conditioning
            )
        }
        Err(e) => format!("{e} | | | |"),
    }
}

/// Least squares on raw powers by Householder QR, as a naive fitter would.
fn monomial_row(points: &[DVec3], centroids: &[DVec3], order: usize) -> String {
    let terms: Vec<(i32, i32)> = (0..=order as i32).flat_map(|d| (0..=d).rev().map(move |i| (i, d - i))).collect();
    let design = |ps: &[DVec3]| {
        DMatrix::from_fn(ps.len(), terms.len(), |r, c| ps[r].x.powi(terms[c].0) * ps[r].y.powi(terms[c].1))
    };
    let a = design(points);
    let b = DVector::from_iterator(points.len(), points.iter().map(|p| p.z));
    let qr = a.clone().qr();
    let mut qtb = b.clone();
    qr.q_tr_mul(&mut qtb);
    let r = qr.r();
    let diag: Vec<f64> = (0..terms.len()).map(|i| r[(i, i)].abs()).collect();
    let cond = diag.iter().copied().fold(0.0, f64::max) / diag.iter().copied().fold(f64::INFINITY, f64::min);
    let Some(x) = r.solve_upper_triangular(&qtb.rows(0, terms.len()).into_owned()) else {
        return "singular | | | |".into();
    };
    let stats = |ps: &[DVec3], fitted: DVector<f64>| {
        let mean = ps.iter().map(|p| p.z).sum::<f64>() / ps.len() as f64;
        let (mut res, mut tot, mut max) = (0.0, 0.0, 0.0f64);
        for (p, f) in ps.iter().zip(fitted.iter()) {
            let e = p.z - f;
            res += e * e;
            tot += (p.z - mean) * (p.z - mean);
            max = max.max(e.abs());
        }
        (max, (res / ps.len() as f64).sqrt(), 1.0 - res / tot)
    };
    let (max, rms, r2) = stats(points, &a * &x);
    let (off, _, _) = stats(centroids, design(centroids) * &x);
    format!("{max:.3} | {rms:.3} | {r2:.8} | {off:.3} | {cond:.1e}")
}
