//! What a supervisor (`lustre watch`, `lustre batch`) and its [`super::worker`] process say to
//! each other: one JSON object a line. A message may carry an image: then its `payload` field
//! gives the byte count of the binary part that follows the line (width × height × 3
//! little-endian `f32`, row by row).
//!
//! To the worker: `{"run": {id, request, output, images}}` and `{"cancel": id}`. From it:
//! `loaded`, `pass` (with the image when the request asked for images), `done` (the JSON record
//! and the dependencies), `error` (the message), `cancelled`, each naming the request `id`.

use super::pipeline::Request;
use super::session::LoadInfo;
use crate::film::Image;
use crate::math::Rgb;
use anyhow::{anyhow, Result};
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Write};
use std::path::PathBuf;

/// A message to the worker.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ToWorker {
    /// Run a pipeline request.
    Run(Job),
    /// Stop the request with this id, and every earlier one, as soon as possible.
    Cancel(u64),
}

/// A request and what to do with its result.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Job {
    /// The request's id (increasing).
    pub id: u64,
    /// What to load and render.
    pub request: Request,
    /// Write the final image here (atomically) and report `done` after it.
    pub output: Option<PathBuf>,
    /// Send every pass's image with its `pass` event.
    pub images: bool,
}

/// A message from the worker.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum FromWorker {
    /// The scene loaded.
    Loaded {
        /// Request id.
        id: u64,
        /// What the load did.
        info: Box<LoadInfo>,
    },
    /// A pass finished (pass 0 is the preview); the image follows when asked for.
    Pass {
        /// Request id.
        id: u64,
        /// Pass number.
        pass: u32,
        /// Samples per pixel so far.
        spp: u32,
        /// Samples per pixel of the whole render.
        total_spp: u32,
        /// Seconds since the render started.
        seconds: f64,
    },
    /// The request finished (and its output, if any, is written).
    Done {
        /// Request id.
        id: u64,
        /// What the render measured ([`super::pipeline::record`]).
        record: serde_json::Value,
        /// Every file the scene read.
        dependencies: Vec<PathBuf>,
    },
    /// The request failed.
    Error {
        /// Request id.
        id: u64,
        /// The message (file, line, reason).
        message: String,
    },
    /// The request was cancelled.
    Cancelled {
        /// Request id.
        id: u64,
    },
}

impl FromWorker {
    /// The request the message is about.
    pub fn id(&self) -> u64 {
        match self {
            FromWorker::Loaded { id, .. }
            | FromWorker::Pass { id, .. }
            | FromWorker::Done { id, .. }
            | FromWorker::Error { id, .. }
            | FromWorker::Cancelled { id } => *id,
        }
    }
}

/// Writes one message, with an image after it when given, and flushes.
pub fn send<T: Serialize>(w: &mut impl Write, msg: &T, image: Option<&Image>) -> Result<()> {
    let mut v = serde_json::to_value(msg)?;
    if let Some(img) = image {
        v["payload"] = serde_json::json!(img.pixels.len() * 12);
        v["width"] = serde_json::json!(img.width);
        v["height"] = serde_json::json!(img.height);
    }
    writeln!(w, "{v}")?;
    if let Some(img) = image {
        let mut bytes = Vec::with_capacity(img.pixels.len() * 12);
        for p in &img.pixels {
            for c in [p.x, p.y, p.z] {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
        w.write_all(&bytes)?;
    }
    w.flush()?;
    Ok(())
}

/// Reads one message and its image, if it has one; `None` at the end of the stream.
pub fn receive<T: for<'de> Deserialize<'de>>(
    r: &mut impl BufRead,
) -> Result<Option<(T, Option<Image>)>> {
    let mut line = String::new();
    if r.read_line(&mut line)? == 0 {
        return Ok(None);
    }
    let v: serde_json::Value =
        serde_json::from_str(&line).map_err(|e| anyhow!("worker protocol: {e}: {line:?}"))?;
    let image = match v["payload"].as_u64() {
        None => None,
        Some(n) => {
            let (w, h) = (
                v["width"].as_u64().unwrap_or(0) as u32,
                v["height"].as_u64().unwrap_or(0) as u32,
            );
            if n != w as u64 * h as u64 * 12 {
                return Err(anyhow!(
                    "worker protocol: a payload of {n} bytes for {w}×{h}"
                ));
            }
            let mut bytes = vec![0u8; n as usize];
            r.read_exact(&mut bytes)?;
            let mut img = Image::new(w, h);
            for (p, c) in img.pixels.iter_mut().zip(bytes.chunks_exact(12)) {
                let f = |i: usize| f32::from_le_bytes([c[i], c[i + 1], c[i + 2], c[i + 3]]);
                *p = Rgb::new(f(0), f(4), f(8));
            }
            Some(img)
        }
    };
    let msg = serde_json::from_value(v).map_err(|e| anyhow!("worker protocol: {e}: {line:?}"))?;
    Ok(Some((msg, image)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_and_images_round_trip_in_order() {
        let mut img = Image::new(3, 2);
        for (i, p) in img.pixels.iter_mut().enumerate() {
            // Bytes that include newlines (0x0A) must not confuse the framing.
            *p = Rgb::new(i as f32, f32::from_bits(0x0A0A_0A0A), -0.5);
        }
        let pass = FromWorker::Pass {
            id: 7,
            pass: 2,
            spp: 2,
            total_spp: 8,
            seconds: 0.25,
        };
        let error = FromWorker::Error {
            id: 8,
            message: "scene.lua:2: boom".into(),
        };
        let mut buf = Vec::new();
        send(&mut buf, &pass, Some(&img)).unwrap();
        send(&mut buf, &error, None).unwrap();
        let mut r = std::io::BufReader::new(&buf[..]);
        let (m, got) = receive::<FromWorker>(&mut r).unwrap().unwrap();
        assert!(matches!(m, FromWorker::Pass { id: 7, spp: 2, .. }));
        let got = got.unwrap();
        assert_eq!((got.width, got.height), (3, 2));
        for (a, b) in got.pixels.iter().zip(&img.pixels) {
            assert_eq!(
                a.to_array().map(f32::to_bits),
                b.to_array().map(f32::to_bits)
            );
        }
        let (m, none) = receive::<FromWorker>(&mut r).unwrap().unwrap();
        assert!(none.is_none());
        assert!(matches!(m, FromWorker::Error { id: 8, ref message } if message.contains("boom")));
        assert!(
            receive::<FromWorker>(&mut r).unwrap().is_none(),
            "end of stream"
        );
    }

    #[test]
    fn a_truncated_payload_is_an_error_not_a_panic() {
        let mut buf = Vec::new();
        send(
            &mut buf,
            &FromWorker::Cancelled { id: 1 },
            Some(&Image::new(4, 4)),
        )
        .unwrap();
        buf.truncate(buf.len() - 5);
        let mut r = std::io::BufReader::new(&buf[..]);
        assert!(receive::<FromWorker>(&mut r).is_err());
    }
}
