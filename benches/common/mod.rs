//! A tiny timing harness shared by the benchmarks (`cargo bench`): runs a
//! closure several times and prints the median, so BENCHMARKS.md can quote
//! medians with the command that produced them.
#![allow(dead_code)]

use std::time::Instant;

/// Runs `f` `runs` times (after one warm-up) and returns the median seconds.
pub fn median_seconds<T>(runs: usize, mut f: impl FnMut() -> T) -> f64 {
    std::hint::black_box(f());
    let mut times: Vec<f64> = (0..runs.max(1))
        .map(|_| {
            let start = Instant::now();
            std::hint::black_box(f());
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Prints one benchmark line: name, median, runs.
pub fn report(name: &str, runs: usize, seconds: f64) {
    println!("{name:<48} median {:>10.3} ms  ({runs} runs)", seconds * 1e3);
}

/// On-CPU nanoseconds of this thread so far (Linux schedstat), if readable.
pub fn thread_cpu_ns() -> Option<u64> {
    std::fs::read_to_string("/proc/thread-self/schedstat").ok()?.split_whitespace().next()?.parse().ok()
}

/// Reports the wall-clock median (common harness) and, on a shared machine
/// more telling, the median time this thread was actually on a CPU.
pub fn bench<T>(name: &str, runs: usize, mut f: impl FnMut() -> T) {
    let mut cpu = Vec::new();
    let wall = median_seconds(runs, || {
        let start = thread_cpu_ns();
        let out = f();
        if let (Some(a), Some(b)) = (start, thread_cpu_ns()) {
            cpu.push((b - a) as f64 * 1e-9);
        }
        out
    });
    report(name, runs, wall);
    if cpu.len() > 1 {
        cpu.remove(0); // the warm-up run
        cpu.sort_by(f64::total_cmp);
        println!("{:<48} on-CPU {:>10.3} ms", "", cpu[cpu.len() / 2] * 1e3);
    }
}

/// A binary STL of a cylindrical panel (radius 2 m, 1.6 m x 1.0 m) as an
/// `nx` x `ny` grid of quads, two triangles each, every facet with its own
/// corners as STL stores them.
pub fn panel_stl(nx: usize, ny: usize) -> Vec<u8> {
    let point = |i: usize, j: usize| {
        let u = i as f64 / nx as f64 * 1600.0;
        let v = j as f64 / ny as f64 * 1000.0;
        let a = (u - 800.0) / 2000.0;
        [(2000.0 * a.sin()) as f32, v as f32, (2000.0 * a.cos() - 2000.0) as f32]
    };
    let n = 2 * nx * ny;
    let mut out = Vec::with_capacity(84 + 50 * n);
    out.extend_from_slice(&[0u8; 80]);
    out.extend_from_slice(&(n as u32).to_le_bytes());
    let mut facet = |a: [f32; 3], b: [f32; 3], c: [f32; 3]| {
        out.extend_from_slice(&[0u8; 12]);
        for p in [a, b, c] {
            for x in p {
                out.extend_from_slice(&x.to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    };
    for j in 0..ny {
        for i in 0..nx {
            facet(point(i, j), point(i + 1, j), point(i + 1, j + 1));
            facet(point(i, j), point(i + 1, j + 1), point(i, j + 1));
        }
    }
    out
}
