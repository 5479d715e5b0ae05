//! The live preview of `lustre watch --serve ADDR`: a small local web page that shows the latest
//! pass without a manual refresh, the pass count and timings, and the current error in place.
//!
//! Endpoints: `/` (the page), `/image.png` (the latest pass), `/status` (JSON: `version` bumps
//! with every new image or error, `pass`, `spp`, `total_spp`, `seconds`, `error`, `scene`,
//! `reload`: what the last reload rebuilt — `{rebuilt: [{kind, path, seconds}], reused: {kind: n}}` — and `reload_ms`). The page
//! polls `/status` four times a second and reloads the image when `version` changes. A bare port
//! (`--serve 8000`) binds to 127.0.0.1; another interface must be named explicitly.

use std::sync::{Arc, Mutex};

/// What the page shows.
#[derive(Default)]
pub struct Preview {
    /// Bumped on every change.
    pub version: u64,
    /// The latest image as PNG bytes.
    pub png: Vec<u8>,
    /// Passes of the current render.
    pub pass: u32,
    /// Samples per pixel so far.
    pub spp: u32,
    /// Samples per pixel to converge to.
    pub total_spp: u32,
    /// Seconds since the current render started.
    pub seconds: f64,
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

/// The address to bind: a bare port means loopback.
pub fn address(spec: &str) -> String {
    if spec.chars().all(|c| c.is_ascii_digit()) {
        format!("127.0.0.1:{spec}")
    } else {
        spec.to_string()
    }
}

const PAGE: &str = r#"<!doctype html>
<html><head><meta charset="utf-8"><title>lustre watch</title>
<style>
 body { background: #1d1f21; color: #c5c8c6; font: 14px system-ui, sans-serif; margin: 16px; }
 #status { margin: 8px 0; } #error { color: #ff6b6b; white-space: pre-wrap; font-family: monospace; }
 img { image-rendering: pixelated; max-width: 100%; border: 1px solid #444; }
</style></head>
<body>
<div id="status">connecting…</div>
<div id="error"></div>
<img id="image" alt="latest pass" onload="this.dataset.width = this.naturalWidth; this.dataset.shown = version">
<script>
let version = -1;
async function poll() {
  try {
    const s = await (await fetch('/status', { cache: 'no-store' })).json();
    if (s.version !== version) {
      version = s.version;
      document.getElementById('status').textContent =
        `${s.scene}: pass ${s.pass}, ${s.spp}/${s.total_spp} spp, ${s.seconds.toFixed(2)} s` +
        (s.reload ? `; reloaded in ${s.reload_ms.toFixed(0)} ms, rebuilt: ${s.reload.rebuilt.map(p => p.kind + ' ' + p.path).join(', ') || 'nothing'}` : '');
      document.getElementById('error').textContent = s.error || '';
      document.getElementById('image').src = '/image.png?v=' + s.version;
      document.title = s.error ? 'lustre watch: error' : `lustre watch: ${s.spp}/${s.total_spp} spp`;
    }
  } catch (e) {
    document.getElementById('status').textContent = 'lustre watch is not running';
  }
  setTimeout(poll, 250);
}
poll();
</script>
</body></html>
"#;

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
