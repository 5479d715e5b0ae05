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
//! The page polls `/status` four times a second and fetches the image when `image_version`
//! changes. A bare port (`--serve 8000`) binds to 127.0.0.1; another interface must be named
//! explicitly.

use crate::film::Image;
use std::sync::{Arc, Mutex};

/// What the page shows.
#[derive(Default)]
pub struct Preview {
    /// Bumped on every change.
    pub version: u64,
    /// The latest image as PNG bytes.
    pub png: Vec<u8>,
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
}

/// Shared handle to the preview state.
pub type Shared = Arc<Mutex<Preview>>;

/// Updates the shared state (and bumps its version).
pub fn update(shared: &Shared, f: impl FnOnce(&mut Preview)) {
    let mut p = shared.lock().unwrap_or_else(|e| e.into_inner());
    f(&mut p);
    p.version += 1;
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

/// Serves the preview on `addr` from a background thread.
pub fn start(addr: &str, shared: Shared) -> anyhow::Result<String> {
    let server = tiny_http::Server::http(addr)
        .map_err(|e| anyhow::anyhow!("--serve {addr}: cannot listen: {e}"))?;
    let bound = server
        .server_addr()
        .to_ip()
        .map(|a| a.to_string())
        .unwrap_or_else(|| addr.to_string());
    std::thread::spawn(move || {
        for req in server.incoming_requests() {
            let path = req.url().split('?').next().unwrap_or("/").to_string();
            let header = |k: &str, v: &str| {
                tiny_http::Header::from_bytes(k.as_bytes(), v.as_bytes()).expect("valid header")
            };
            let response = match path.as_str() {
                "/" | "/index.html" => tiny_http::Response::from_data(PAGE.as_bytes().to_vec())
                    .with_header(header("Content-Type", "text/html; charset=utf-8")),
                "/image.bin" | "/before.bin" => {
                    let p = shared.lock().unwrap_or_else(|e| e.into_inner());
                    let img = if path == "/image.bin" {
                        p.image.clone()
                    } else {
                        p.before.clone()
                    };
                    let v = if path == "/image.bin" {
                        p.image_version
                    } else {
                        p.before_version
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
                "/image.png" => {
                    let png = shared.lock().unwrap_or_else(|e| e.into_inner()).png.clone();
                    tiny_http::Response::from_data(png)
                        .with_header(header("Content-Type", "image/png"))
                        .with_header(header("Cache-Control", "no-store"))
                }
                "/status" => {
                    let p = shared.lock().unwrap_or_else(|e| e.into_inner());
                    let json = serde_json::json!({
                        "version": p.version, "pass": p.pass, "spp": p.spp,
                        "total_spp": p.total_spp, "seconds": p.seconds,
                        "image_version": p.image.as_ref().map(|_| p.image_version),
                        "before_version": p.before.as_ref().map(|_| p.before_version),
                        "width": p.image.as_ref().map(|i| i.width),
                        "height": p.image.as_ref().map(|i| i.height),
                        "render": p.render, "pass_seconds": p.pass_seconds,
                        "eta_seconds": p.eta_seconds, "done": p.done, "noise": p.noise,
                        "error": p.error, "scene": p.scene,
                        "reload": p.reload, "reload_ms": p.reload_ms,
                    });
                    tiny_http::Response::from_data(json.to_string().into_bytes())
                        .with_header(header("Content-Type", "application/json"))
                        .with_header(header("Cache-Control", "no-store"))
                }
                _ => tiny_http::Response::from_data(b"not found".to_vec()).with_status_code(404),
            };
            let _ = req.respond(response);
        }
    });
    Ok(bound)
}
