//! Helpers for the bridge integration tests: a bridge on ephemeral loopback
//! ports, a WebSocket client, test toolpaths, a CPU burner, trace checks.
#![allow(dead_code)]

use futures_util::{SinkExt, StreamExt};
use mft::path::{Pose, PoseKind, Toolpath};
use mft_bridge::motion::{sub, Limits, Vec6};
use mft_bridge::server::{Bridge, BridgeConfig};
use mft_bridge::sim::SimSample;
use serde_json::{json, Value};
use std::time::{Duration, Instant};
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::Message;

pub type Ws = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

pub const START: Vec6 = [500.0, 0.0, 800.0, 10.0, 80.0, 175.0];

pub async fn bridge() -> Bridge {
    bridge_with(|_| {}).await
}

pub async fn bridge_with(f: impl FnOnce(&mut BridgeConfig)) -> Bridge {
    let mut cfg = BridgeConfig::local(0, 0);
    cfg.echo_log = false;
    f(&mut cfg);
    Bridge::start(cfg).await.expect("bridge starts on loopback")
}

/// Opens the WebSocket with the given Origin (None: no header) and token.
pub async fn connect(b: &Bridge, origin: Option<&str>, token: Option<&str>) -> Result<Ws, tungstenite::Error> {
    let url = match token {
        Some(t) => format!("ws://{}/ws?token={t}", b.http_addr),
        None => format!("ws://{}/ws", b.http_addr),
    };
    let mut req = url.into_client_request()?;
    if let Some(o) = origin {
        req.headers_mut().insert("Origin", o.parse().expect("header value"));
    }
    let (ws, _) = tokio_tungstenite::connect_async(req).await?;
    Ok(ws)
}

/// A client as the page is one: own Origin, right token.
pub async fn page_client(b: &Bridge) -> Ws {
    let origin = format!("http://127.0.0.1:{}", b.http_addr.port());
    connect(b, Some(&origin), Some(&b.token)).await.expect("page client connects")
}

/// Sends a request and waits (at most 10 s) for its reply, skipping
/// telemetry and events.
pub async fn request(ws: &mut Ws, msg: Value) -> Value {
    ws.send(Message::Text(msg.to_string().into())).await.expect("send");
    next_reply(ws).await
}

pub async fn next_reply(ws: &mut Ws) -> Value {
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        let m = tokio::time::timeout(left, ws.next()).await.expect("reply within 10 s");
        let Some(Ok(Message::Text(t))) = m else {
            if let Some(Ok(_)) = m {
                continue;
            }
            panic!("connection ended while waiting for a reply: {m:?}");
        };
        let v: Value = serde_json::from_str(t.as_str()).expect("bridge sends JSON");
        if matches!(v["type"].as_str(), Some("ok") | Some("error")) {
            return v;
        }
    }
}

/// Waits (bounded) until `pred` holds for the bridge's telemetry.
pub async fn wait_for(b: &Bridge, what: &str, secs: f64, pred: impl Fn(&mft_bridge::rsi::Telemetry) -> bool) {
    let deadline = Instant::now() + Duration::from_secs_f64(secs);
    while !pred(&b.telemetry()) {
        assert!(Instant::now() < deadline, "timed out waiting for {what}: {:?}", b.telemetry());
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
}

/// Circles of radius `r` in the XY plane from `start`, `turns` times, with
/// the smooth-step time law (at rest at both ends), A swinging ±`swing`°.
/// Poses every `step` s: deliberately off the 4 ms grid.
pub fn circle(start: Vec6, r: f64, turns: f64, duration: f64, swing: f64, step: f64) -> Toolpath {
    let n = (duration / step).floor() as usize;
    let mut times: Vec<f64> = (0..=n).map(|i| i as f64 * step).collect();
    if duration - times[n] > 1e-9 {
        times.push(duration);
    }
    let poses = times
        .into_iter()
        .map(|t| {
            let u = t / duration;
            let phi = std::f64::consts::TAU * turns * u * u * (3.0 - 2.0 * u);
            let p = [start[0] + r * phi.cos() - r, start[1] + r * phi.sin(), start[2]];
            let abc = [start[3] + swing * phi.sin(), start[4], start[5]];
            Pose { p, abc, t, v: 0.0, kind: PoseKind::Scan }
        })
        .collect();
    Toolpath { poses }
}

pub fn load_msg(tp: &Toolpath) -> Value {
    json!({"v": 1, "type": "load", "id": 1, "toolpath": tp})
}

/// Checks every step and change of step the bridge commanded, as the
/// simulated robot applied them. Cycles whose answer was late (the robot
/// held its pose, as the controller does) are not the bridge's commands and
/// are skipped with their neighbours. The telegram carries 4 decimals, so a
/// change of step may be off by up to 4 × 0.00005 per axis: that much
/// (0.0004 mm or deg) is allowed.
pub fn check_trace_limits(trace: &[SimSample], l: &Limits, dt: f64) -> Result<(), String> {
    let q = 0.0004;
    let loose = Limits {
        v_lin: l.v_lin + q / dt,
        a_lin: l.a_lin + q / (dt * dt),
        v_rot: l.v_rot + q / dt,
        a_rot: l.a_rot + q / (dt * dt),
    };
    let mut checked = 0;
    for (k, w) in trace.windows(3).enumerate() {
        if w.iter().any(|s| s.late) {
            continue;
        }
        let d1 = sub(&w[1].pose, &w[0].pose);
        let d2 = sub(&w[2].pose, &w[1].pose);
        if !loose.step_ok(&d2, &d1, dt, 1e-9) {
            return Err(format!("cycle {}: step {d2:?} after {d1:?} breaks the limits", k + 2));
        }
        checked += 1;
    }
    if checked + 2 < trace.len() / 2 {
        return Err(format!("only {checked} of {} cycles could be checked", trace.len()));
    }
    Ok(())
}

/// Processes that keep both cores busy, ended on drop (and by `timeout`
/// after `secs` whatever happens).
pub struct Burner(Vec<std::process::Child>);

impl Burner {
    pub fn start(n: usize, secs: u32) -> Burner {
        let kids = (0..n)
            .map(|_| {
                std::process::Command::new("timeout")
                    .arg(secs.to_string())
                    .arg("yes")
                    .stdout(std::process::Stdio::null())
                    .spawn()
                    .expect("spawn the CPU burner (timeout, yes)")
            })
            .collect();
        Burner(kids)
    }
}

impl Drop for Burner {
    fn drop(&mut self) {
        for k in &mut self.0 {
            // SIGTERM to `timeout` is forwarded to its `yes`.
            // SAFETY: kill(2) on a child's pid has no memory effects.
            unsafe {
                libc::kill(k.id() as i32, libc::SIGTERM);
            }
            let _ = k.wait();
        }
    }
}

/// A real-time thread that sleeps 1 ms at a time and records how late it
/// wakes: a measure of the machine's own stalls (hypervisor, kernel), which
/// no program on it can hide.
pub struct Canary {
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    thread: Option<std::thread::JoinHandle<(u64, u64)>>,
}

impl Canary {
    pub fn start() -> Canary {
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let s = stop.clone();
        let thread = std::thread::spawn(move || {
            let _ = mft_bridge::realtime::promote_current_thread(80);
            let (mut worst, mut over_4ms) = (0u64, 0u64);
            let t_end = Instant::now() + Duration::from_secs(120);
            while !s.load(std::sync::atomic::Ordering::Relaxed) && Instant::now() < t_end {
                let t = Instant::now();
                std::thread::sleep(Duration::from_millis(1));
                let late = t.elapsed().as_micros() as u64 - 1000;
                worst = worst.max(late);
                over_4ms += u64::from(late > 4000);
            }
            (worst, over_4ms)
        });
        Canary { stop, thread: Some(thread) }
    }

    /// Largest wake-up delay (µs) and the number of delays over 4 ms.
    pub fn finish(mut self) -> (u64, u64) {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
        self.thread.take().map(|t| t.join().unwrap_or((0, 0))).unwrap_or((0, 0))
    }
}

/// The largest distance (mm) between a planned pose and where the simulated
/// robot was at the pose's planned time (path time `t` at IPOC
/// `t0_ipoc + 1000·t`), interpolating between cycles; poses next to a late
/// cycle (the robot held still there) or outside the trace are skipped and
/// counted.
pub fn worst_time_error(path: &Toolpath, trace: &[SimSample], t0_ipoc: f64) -> (f64, usize) {
    let (mut worst, mut skipped) = (0.0f64, 0);
    for pose in &path.poses {
        let ipoc = t0_ipoc + 1000.0 * pose.t;
        let k = trace.partition_point(|s| (s.ipoc as f64) <= ipoc);
        if k == 0 || k >= trace.len() {
            skipped += 1; // outside the trace (the simulator stopped early)
            continue;
        }
        let (a, c) = (&trace[k - 1], &trace[k]);
        if a.late || c.late || trace.get(k + 1).is_some_and(|s| s.late) {
            skipped += 1;
            continue;
        }
        let u = (ipoc - a.ipoc as f64) / (c.ipoc - a.ipoc) as f64;
        let err = (0..3).map(|i| (a.pose[i] + (c.pose[i] - a.pose[i]) * u - pose.p[i]).powi(2)).sum::<f64>().sqrt();
        worst = worst.max(err);
    }
    (worst, skipped)
}

/// A client left alone, as a browser tab between clicks: its messages are
/// read (and pings answered) in the background until `resume`.
pub struct Idle {
    stop: tokio::sync::oneshot::Sender<()>,
    task: tokio::task::JoinHandle<Ws>,
}

pub fn idle(mut ws: Ws) -> Idle {
    let (stop, mut rx) = tokio::sync::oneshot::channel();
    let task = tokio::spawn(async move {
        loop {
            tokio::select! {
                _ = &mut rx => return ws,
                m = ws.next() => if m.is_none() { return ws },
            }
        }
    });
    Idle { stop, task }
}

impl Idle {
    pub async fn resume(self) -> Ws {
        let _ = self.stop.send(());
        self.task.await.expect("idle reader")
    }
}
