//! Bridge + simulator at 4 ms for 10,000 cycles while two other processes
//! load both cores: no late answer, and the simulated robot is at every
//! planned pose at its planned time (within 0.05 mm).
//!
//! A real-time canary thread measures the machine's own scheduling stalls
//! meanwhile. When it saw none over 4 ms, zero late answers are required.
//! When the machine itself stalled longer than a cycle (a shared VM: see
//! BENCHMARKS.md, "RSI bridge"), at most 1 % late answers are tolerated and the
//! test says so loudly; `MFT_BRIDGE_STRICT_RT=1` requires zero regardless.
//!
//! It takes about 40 s with both cores loaded, so it is ignored by a plain
//! `cargo test`; `scripts/test.sh` runs it on its own:
//! `cargo test -p mft-bridge --release --test load -- --ignored`.

mod common;

use common::*;
use mft_bridge::motion::RunState;
use mft_bridge::sim::{self, SimConfig};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "40 s with CPU burners; scripts/test.sh runs it on its own (-- --ignored)"]
async fn ten_thousand_cycles_under_load_on_time_and_never_late() {
    let b = bridge().await;
    let path = circle(START, 60.0, 3.0, 36.0, 15.0, 0.0071);
    let mut cfg = SimConfig::new(b.rsi_addr);
    cfg.cycles = 10_000;
    cfg.start = START;
    cfg.record = true;
    // Counted, not fatal, so that every other property is checked over all
    // 10,000 cycles; the late count is asserted below.
    cfg.max_late = 10_000;
    let _burner = Burner::start(2, 120);
    let canary = Canary::start();
    let stop = Arc::new(AtomicBool::new(false));
    let sim = std::thread::spawn(move || sim::run(&cfg, &stop));
    wait_for(&b, "the RSI session", 5.0, |t| t.rsi.connected).await;
    let mut ws = page_client(&b).await;
    let r = request(&mut ws, load_msg(&path)).await;
    assert_eq!(r["type"], "ok", "{r}");
    let r = request(&mut ws, serde_json::json!({"v": 1, "type": "start"})).await;
    assert_eq!(r["type"], "ok", "{r}");
    let ws = idle(ws);
    let report = tokio::task::spawn_blocking(move || sim.join().expect("sim thread")).await.unwrap().expect("sim runs");
    let t = b.telemetry();
    let (stall_us, stalls) = canary.finish();
    eprintln!(
        "load test: machine canary (SCHED_FIFO 80, 1 ms sleeps): worst wake-up delay {stall_us} µs, {stalls} over 4 ms"
    );
    eprintln!(
        "load test: bridge: telegram waiting for the RSI thread max {} µs; read to answer ready max {} µs; read to answer sent max {} µs",
        t.rsi.wakeup_us_max, t.rsi.compute_us_max, t.rsi.answer_us_max
    );

    let (med, p99, max) = report.latency_summary().expect("answers");
    eprintln!(
        "load test: {} cycles, {} late, {} simulator overruns, realtime {}; answer latency median {med} µs, p99 {p99} µs, max {max} µs",
        report.sent, report.late, report.overruns, report.realtime
    );
    let t0 = t.t0_ipoc.expect("path start IPOC");
    let (worst, skipped) = worst_time_error(&path, &report.trace, t0);
    eprintln!("load test: worst distance to a planned pose at its time {worst:.5} mm over {} poses ({skipped} next to late cycles skipped)", path.poses.len());
    let limits = check_trace_limits(&report.trace, &mft_bridge::motion::Limits::default(), 0.004);

    let strict = stalls == 0 || std::env::var_os("MFT_BRIDGE_STRICT_RT").is_some_and(|v| v == "1");
    assert_eq!(report.stopped, None);
    assert_eq!((report.sent, report.answered + report.late), (10_000, 10_000));
    if strict {
        assert_eq!(report.late, 0, "late answers (machine canary: worst stall {stall_us} µs, {stalls} over 4 ms)");
    } else {
        eprintln!(
            "load test: WARNING: the machine itself stalled {stalls} times over 4 ms (worst {stall_us} µs); \
             {} late answers tolerated (at most 1 %); set MFT_BRIDGE_STRICT_RT=1 to require zero",
            report.late
        );
        assert!(report.late <= 100, "{} late answers, over 1 % even for a stalling machine", report.late);
    }
    assert_eq!(t.state, RunState::Done, "{t:?}");
    assert_eq!(t.clamped, 0, "the step limiter never had to act on a checked path");
    limits.unwrap();
    assert!(worst <= 0.05, "worst {worst} mm");
    drop(ws.resume().await);
    b.shutdown().await;
}
