//! The live preview of `lustre watch --serve ADDR`: a small local web page that shows the latest
//! pass without a manual refresh, in HDR (exposure, views, clipping, zoom, a pixel probe), with
//! the previous version's image to compare against, the pass progress and a noise estimate, and
//! the current error in place.
//!
//! Endpoints:
//! - `/`: the page ([`PAGE`], one self-contained file: no CDN, no build step).
//! - `/image.bin`: the latest pass in linear RGB, [`encode_linear`]'s format: the 4 bytes
//!   `LSF3`, then width and height as little-endian u32, then width × height × 3 little-endian
//!   f32 (R, G, B), rows top to bottom. `/before.bin`: the same for the last finished image of
//!   the previous scene version (404 while there is none).
//! - `/image.png`: the latest pass as 8-bit sRGB, for other users.
//! - `/status` (JSON): `version` bumps with every new image or error; `image_version` with
//!   every new image, `before_version` when the before image changes (null while there is
//!   none); `render` numbers the scene versions rendered; `pass`, `spp`, `total_spp`, `seconds`,
//!   `pass_seconds` (the last pass), `eta_seconds`, `done`, `noise` (the estimated relative RMS
//!   error of the latest pass, null before two passes), `error`, `scene`, `reload`: what the
//!   last reload rebuilt — `{rebuilt: [{kind, path, seconds}], reused: {kind: n}}` — and
//!   `reload_ms`.
//!
//!   `sliders` (the scene's ranged values, [`crate::load::sliders`]), `slides` (the values the
//!   page set, with their `--set`/`--param` flags), `notice`, `log` (timestamped events:
//!   changes seen, reloads, first passes), `phase` (what is under way and for how long),
//!   `first_pass_ms` (from the change to the first pass of the latest reload), `stopped`, and
//!   `bake` (while the image comes from a coarse bake of a big Lua map: which, and that the full
//!   bake is running; null otherwise).
//! - `/events`: the same status as server-sent events, one `data:` line per change, so the page
//!   is told instead of asking (it falls back to polling `/status` when events fail).
//! - `POST /set` (JSON `{path, value}`, `value` a number or three): moves a slider — the value
//!   is checked against the slider's declared range and re-renders as `--set path=value` (or
//!   `--param`) would; the answer is `{flag}`, the equivalent command-line flag. `POST /reset`
//!   drops every slider value. Both want `Content-Type: application/json` and, from a page,
//!   the preview's own origin (so another site open in the browser cannot post to them).
//!
//! A bare port (`--serve 8000`) binds to 127.0.0.1; another interface must be named explicitly.

use crate::film::Image;
use crate::load::sliders::{Slider, Via};
use std::collections::VecDeque;
use std::io::{Read, Write};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// Events kept for the page's log.
const LOG_LINES: usize = 40;

/// What the page shows.
#[derive(Default)]
pub struct Preview {
    /// Bumped on every change.
    pub version: u64,
    /// The latest image, linear.
    pub image: Option<Arc<Image>>,
    /// The [`Preview::version`] at which `image` last changed.
    pub image_version: u64,
    /// The last finished image of the current scene version (the next before image).
    pub finished: Option<Arc<Image>>,
    /// The last finished image of the previous scene version.
    pub before: Option<Arc<Image>>,
    /// The [`Preview::version`] at which `before` last changed.
    pub before_version: u64,
    /// Scene versions rendered so far (good loads).
    pub render: u64,
    /// Passes of the current render.
    pub pass: u32,
    /// Samples per pixel so far.
    pub spp: u32,
    /// Samples per pixel to converge to.
    pub total_spp: u32,
    /// Seconds since the current render started.
    pub seconds: f64,
    /// Seconds the last pass took.
    pub pass_seconds: f64,
    /// Estimated seconds to `total_spp` (from the last pass's time per sample).
    pub eta_seconds: Option<f64>,
    /// The current render finished.
    pub done: bool,
    /// Estimated relative RMS error of the latest pass ([`noise`]).
    pub noise: Option<f64>,
    /// The current error, if the last reload failed.
    pub error: Option<String>,
    /// The scene file.
    pub scene: String,
    /// What the last good reload rebuilt and reused, with timings.
    pub reload: Option<serde_json::Value>,
    /// Milliseconds the last good reload took.
    pub reload_ms: f64,
    /// The scene's slidable values (from the latest good load).
    pub sliders: Vec<Slider>,
    /// The values the page's sliders set: (path, how, value as Lua).
    pub slides: Vec<(String, Via, String)>,
    /// A message for the page (a save that replaced the slider values).
    pub notice: Option<String>,
    /// Timestamped events, oldest first: (UTC time, text).
    pub log: VecDeque<(String, String)>,
    /// What is under way (`reloading: …`), since when.
    pub phase: Option<(String, Instant)>,
    /// Milliseconds from the change to the first pass of the latest reload.
    pub first_pass_ms: Option<f64>,
    /// Why the watch stopped, once it did.
    pub stopped: Option<String>,
    /// While a coarse bake is showing: which (`coarse bake 128² of …; full bake running…`).
    pub bake: Option<String>,
}

/// The preview state and a signal for its changes.
#[derive(Default)]
pub struct Live {
    state: Mutex<Preview>,
    changed: Condvar,
}

impl Live {
    /// The state, locked.
    pub fn lock(&self) -> std::sync::MutexGuard<'_, Preview> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// Shared handle to the preview state.
pub type Shared = Arc<Live>;

/// Updates the shared state (and bumps its version, waking the event streams).
pub fn update(shared: &Shared, f: impl FnOnce(&mut Preview)) {
    let mut p = shared.lock();
    f(&mut p);
    p.version += 1;
    drop(p);
    shared.changed.notify_all();
}

/// The time of day (UTC) with milliseconds: `14:03:07.251`.
pub fn clock() -> String {
    let ms = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as u64);
    let s = ms / 1000;
    format!(
        "{:02}:{:02}:{:02}.{:03}",
        s / 3600 % 24,
        s / 60 % 60,
        s % 60,
        ms % 1000
    )
}

impl Preview {
    /// A new scene version starts rendering: the last finished image (if the previous version
    /// finished one) becomes the before image.
    pub fn start_render(&mut self) {
        self.render += 1;
        self.done = false;
        self.noise = None;
        self.eta_seconds = None;
        if let Some(f) = self.finished.take() {
            self.before = Some(f);
            self.before_version = self.version + 1;
        }
    }

    /// The current render finished: its last image is kept for the next comparison.
    pub fn finish_render(&mut self) {
        self.done = true;
        self.eta_seconds = Some(0.0);
        self.finished = self.image.clone();
    }

    /// Adds a timestamped event to the log.
    pub fn event(&mut self, time: &str, text: &str) {
        self.log.push_back((time.to_string(), text.to_string()));
        while self.log.len() > LOG_LINES {
            self.log.pop_front();
        }
    }

    /// The status the page reads (`/status`, `/events`).
    pub fn status(&self) -> serde_json::Value {
        let slides: Vec<serde_json::Value> = self
            .slides
            .iter()
            .map(|(path, via, text)| {
                let flag = match via {
                    Via::Set => format!("--set {path}={text}"),
                    Via::Param => format!("--param {path}={text}"),
                };
                serde_json::json!({ "path": path, "via": via, "value": text, "flag": flag })
            })
            .collect();
        let log: Vec<serde_json::Value> = self
            .log
            .iter()
            .map(|(t, e)| serde_json::json!({ "time": t, "text": e }))
            .collect();
        let phase = self.phase.as_ref().map(
            |(what, since)| serde_json::json!({ "what": what, "seconds": since.elapsed().as_secs_f64() }),
        );
        serde_json::json!({
            "version": self.version, "pass": self.pass, "spp": self.spp,
            "total_spp": self.total_spp, "seconds": self.seconds,
            "image_version": self.image.as_ref().map(|_| self.image_version),
            "before_version": self.before.as_ref().map(|_| self.before_version),
            "width": self.image.as_ref().map(|i| i.width),
            "height": self.image.as_ref().map(|i| i.height),
            "render": self.render, "pass_seconds": self.pass_seconds,
            "eta_seconds": self.eta_seconds, "done": self.done, "noise": self.noise,
            "error": self.error, "scene": self.scene,
            "reload": self.reload, "reload_ms": self.reload_ms,
            "sliders": self.sliders, "slides": slides, "notice": self.notice, "log": log,
            "phase": phase, "first_pass_ms": self.first_pass_ms, "stopped": self.stopped,
            "bake": self.bake,
        })
    }
}

/// The address to bind: a bare port means loopback.
pub fn address(spec: &str) -> String {
    if spec.chars().all(|c| c.is_ascii_digit()) {
        format!("127.0.0.1:{spec}")
    } else {
        spec.to_string()
    }
}

/// The linear image as `/image.bin` serves it: `LSF3`, width and height (u32 LE), then RGB
/// f32 LE, rows top to bottom.
pub fn encode_linear(image: &Image) -> Vec<u8> {
    let mut out = Vec::with_capacity(12 + image.pixels.len() * 12);
    out.extend_from_slice(b"LSF3");
    out.extend_from_slice(&image.width.to_le_bytes());
    out.extend_from_slice(&image.height.to_le_bytes());
    for p in &image.pixels {
        for c in [p.x, p.y, p.z] {
            out.extend_from_slice(&c.to_le_bytes());
        }
    }
    out
}

/// Estimated relative RMS error of a progressive pass at `b` spp from the pass before it at
/// `a` spp (0 < a < b, same pixels). With independent samples of variance σ² per pixel,
/// `I_b − I_a = (b − a)/b · (I_new − I_a)` has variance σ²(b − a)/(ab), while the error of
/// `I_b` has variance σ²/b: so `E[err²] = E[(I_b − I_a)²] · a/(b − a)`. Summed over the
/// luminance of all pixels and divided by the summed squared luminance. (Sobol samples are not
/// independent, so this overestimates the error somewhat where they stratify well.)
pub fn noise(prev: &Image, prev_spp: u32, cur: &Image, cur_spp: u32) -> Option<f64> {
    if prev_spp == 0 || cur_spp <= prev_spp || prev.pixels.len() != cur.pixels.len() {
        return None;
    }
    let lum =
        |p: &crate::math::Rgb| 0.2126 * p.x as f64 + 0.7152 * p.y as f64 + 0.0722 * p.z as f64;
    let (mut d2, mut s2) = (0.0, 0.0);
    for (p, q) in prev.pixels.iter().zip(&cur.pixels) {
        let (lp, lq) = (lum(p), lum(q));
        if lp.is_finite() && lq.is_finite() {
            d2 += (lq - lp) * (lq - lp);
            s2 += lq * lq;
        }
    }
    (s2 > 0.0).then(|| (d2 / s2 * prev_spp as f64 / (cur_spp - prev_spp) as f64).sqrt())
}

/// The page: one self-contained file.
pub const PAGE: &str = include_str!("page.html");

/// What the page asks the watch to do.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Set the slider at `path` to `text` (Lua, checked against its range).
    Slide {
        /// The key path or parameter name.
        path: String,
        /// How it is set.
        via: Via,
        /// The value as Lua.
        text: String,
    },
    /// Drop every slider value.
    Reset,
}

/// Where the page's commands go.
pub type OnCommand = Box<dyn Fn(Command) + Send>;

fn header(k: &str, v: &str) -> tiny_http::Header {
    tiny_http::Header::from_bytes(k.as_bytes(), v.as_bytes()).expect("valid header")
}

fn json_response(
    status: u16,
    v: serde_json::Value,
) -> tiny_http::Response<std::io::Cursor<Vec<u8>>> {
    tiny_http::Response::from_data(v.to_string().into_bytes())
        .with_status_code(status)
        .with_header(header("Content-Type", "application/json"))
        .with_header(header("Cache-Control", "no-store"))
}

/// Whether a POST comes from the page itself: JSON (which a cross-site form cannot send
/// without the preflight this server never answers) and, when the browser names an origin,
/// this server's.
fn same_origin(req: &tiny_http::Request) -> bool {
    let get = |name: &str| {
        req.headers()
            .iter()
            .find(|h| h.field.as_str().as_str().eq_ignore_ascii_case(name))
            .map(|h| h.value.as_str().to_string())
    };
    let json = get("Content-Type").is_some_and(|c| c.starts_with("application/json"));
    let origin_ok = match (get("Origin"), get("Host")) {
        (None, _) => true,
        (Some(o), Some(h)) => o == format!("http://{h}"),
        (Some(_), None) => false,
    };
    json && origin_ok
}

/// Answers `POST /set`: checks the slider and the value, hands the command on.
fn set(req: &mut tiny_http::Request, shared: &Shared, on: &OnCommand) -> (u16, serde_json::Value) {
    let mut body = String::new();
    if req
        .as_reader()
        .take(1 << 16)
        .read_to_string(&mut body)
        .is_err()
    {
        return (400, serde_json::json!({ "error": "unreadable body" }));
    }
    let parsed: Result<serde_json::Value, _> = serde_json::from_str(&body);
    let Ok(v) = parsed else {
        return (
            400,
            serde_json::json!({ "error": "expected JSON {path, value}" }),
        );
    };
    let path = v["path"].as_str().unwrap_or_default().to_string();
    let value: Option<Vec<f64>> = match &v["value"] {
        serde_json::Value::Number(n) => n.as_f64().map(|x| vec![x]),
        serde_json::Value::Array(a) => a.iter().map(|x| x.as_f64()).collect(),
        _ => None,
    };
    let Some(value) = value else {
        return (
            400,
            serde_json::json!({ "error": format!("{path}: expected a number or a list of numbers") }),
        );
    };
    let slider = shared
        .lock()
        .sliders
        .iter()
        .find(|s| s.path == path)
        .cloned();
    let Some(slider) = slider else {
        return (
            404,
            serde_json::json!({ "error": format!("{path}: no such slider in this scene") }),
        );
    };
    match slider.accept(&value) {
        Ok(text) => {
            let flag = slider.flag(&text);
            on(Command::Slide {
                path,
                via: slider.via,
                text,
            });
            (200, serde_json::json!({ "flag": flag }))
        }
        Err(e) => (400, serde_json::json!({ "error": e })),
    }
}

/// Streams the status as server-sent events until the client goes away.
fn events(req: tiny_http::Request, shared: Shared) {
    std::thread::spawn(move || {
        let mut w = req.into_writer();
        let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\nConnection: close\r\n\r\nretry: 1000\n\n";
        if w.write_all(head.as_bytes())
            .and_then(|_| w.flush())
            .is_err()
        {
            return;
        }
        let mut sent = None;
        loop {
            let (text, version) = {
                let mut p = shared.lock();
                let deadline = Instant::now() + Duration::from_secs(10);
                while sent == Some(p.version) && Instant::now() < deadline {
                    let left = deadline.saturating_duration_since(Instant::now());
                    p = shared
                        .changed
                        .wait_timeout(p, left)
                        .unwrap_or_else(|e| e.into_inner())
                        .0;
                }
                if sent == Some(p.version) {
                    (": still here\n\n".to_string(), p.version)
                } else {
                    (format!("data: {}\n\n", p.status()), p.version)
                }
            };
            sent = Some(version);
            if w.write_all(text.as_bytes())
                .and_then(|_| w.flush())
                .is_err()
            {
                return;
            }
        }
    });
}

/// Serves the preview on `addr` from a background thread; the page's commands go to `on`.
pub fn start(addr: &str, shared: Shared, on: OnCommand) -> anyhow::Result<String> {
    let server = tiny_http::Server::http(addr)
        .map_err(|e| anyhow::anyhow!("--serve {addr}: cannot listen: {e}"))?;
    let bound = server
        .server_addr()
        .to_ip()
        .map(|a| a.to_string())
        .unwrap_or_else(|| addr.to_string());
    std::thread::spawn(move || {
        for mut req in server.incoming_requests() {
            let path = req.url().split('?').next().unwrap_or("/").to_string();
            let post = *req.method() == tiny_http::Method::Post;
            let response = match (post, path.as_str()) {
                (false, "/" | "/index.html") => {
                    tiny_http::Response::from_data(PAGE.as_bytes().to_vec())
                        .with_header(header("Content-Type", "text/html; charset=utf-8"))
                }
                (false, "/events") => {
                    events(req, shared.clone());
                    continue;
                }
                (true, "/set" | "/reset") if !same_origin(&req) => json_response(
                    403,
                    serde_json::json!({ "error": "only the preview page may change the scene (JSON from its own origin)" }),
                ),
                (true, "/set") => {
                    let (code, v) = set(&mut req, &shared, &on);
                    json_response(code, v)
                }
                (true, "/reset") => {
                    on(Command::Reset);
                    json_response(200, serde_json::json!({}))
                }
                (false, "/image.bin" | "/before.bin") => {
                    let p = shared.lock();
                    let (img, v) = if path == "/image.bin" {
                        (p.image.clone(), p.image_version)
                    } else {
                        (p.before.clone(), p.before_version)
                    };
                    drop(p);
                    match img {
                        Some(img) => tiny_http::Response::from_data(encode_linear(&img))
                            .with_header(header("Content-Type", "application/octet-stream"))
                            .with_header(header("Cache-Control", "no-store"))
                            .with_header(header("X-Lustre-Version", &v.to_string())),
                        None => tiny_http::Response::from_data(b"no image yet".to_vec())
                            .with_status_code(404),
                    }
                }
                (false, "/image.png") => {
                    // Encoded when asked for: the page itself reads `/image.bin`.
                    let img = shared.lock().image.clone();
                    let png = img.and_then(|i| crate::film::output::png_bytes(&i).ok());
                    tiny_http::Response::from_data(png.unwrap_or_default())
                        .with_header(header("Content-Type", "image/png"))
                        .with_header(header("Cache-Control", "no-store"))
                }
                (false, "/status") => json_response(200, shared.lock().status()),
                _ => tiny_http::Response::from_data(b"not found".to_vec()).with_status_code(404),
            };
            let _ = req.respond(response);
        }
    });
    Ok(bound)
}
