//! Sending passes to the [tev](https://github.com/Tom94/tev) HDR viewer over its TCP protocol
//! (`lustre watch --tev HOST:PORT`), as pbrt-v4's display server does: linear float RGB, so
//! exposure and false-colour tools in tev work on the real values.
//!
//! Packets are `[u32 total length, little-endian, counting itself][u8 type][payload]`; strings
//! are NUL-terminated, integers little-endian. `CreateImage` (type 4) opens an image of a size
//! with channels R, G, B; `UpdateImage` (version 3, type 6) sends a block of rows as channel
//! offsets and strides into interleaved floats. A viewer that is not running (or goes away) is
//! reported once and retried on the next pass; it never stops the watch.

use crate::film::Image;
use std::io::Write;
use std::net::TcpStream;
use std::time::Duration;

const CREATE_IMAGE: u8 = 4;
const UPDATE_IMAGE_V3: u8 = 6;
/// Most payload bytes per update packet (images are sent in blocks of rows).
const MAX_PAYLOAD: usize = 1 << 20;

/// Builds one packet: length, type, payload.
fn packet(kind: u8, payload: &[u8]) -> Vec<u8> {
    let len = (4 + 1 + payload.len()) as u32;
    let mut p = Vec::with_capacity(len as usize);
    p.extend_from_slice(&len.to_le_bytes());
    p.push(kind);
    p.extend_from_slice(payload);
    p
}

fn put_str(b: &mut Vec<u8>, s: &str) {
    b.extend(s.bytes().filter(|&c| c != 0));
    b.push(0);
}

/// The `CreateImage` packet for an RGB image `name` of `w` × `h`.
pub fn create_image(name: &str, w: u32, h: u32) -> Vec<u8> {
    let mut b = vec![1u8]; // grab focus
    put_str(&mut b, name);
    b.extend_from_slice(&(w as i32).to_le_bytes());
    b.extend_from_slice(&(h as i32).to_le_bytes());
    b.extend_from_slice(&3i32.to_le_bytes());
    for c in ["R", "G", "B"] {
        put_str(&mut b, c);
    }
    packet(CREATE_IMAGE, &b)
}

/// `UpdateImage` packets (version 3) that send all of `img` to the image `name`, in blocks of
/// rows of at most [`MAX_PAYLOAD`] bytes of pixels.
pub fn update_image(name: &str, img: &Image) -> Vec<Vec<u8>> {
    let (w, h) = (img.width as usize, img.height as usize);
    let rows_per = (MAX_PAYLOAD / (12 * w.max(1))).max(1);
    let mut out = Vec::new();
    let mut y0 = 0;
    while y0 < h {
        let rows = rows_per.min(h - y0);
        let mut b = vec![0u8]; // do not grab focus on every pass
        put_str(&mut b, name);
        b.extend_from_slice(&3i32.to_le_bytes());
        for c in ["R", "G", "B"] {
            put_str(&mut b, c);
        }
        for v in [0, y0 as i32, w as i32, rows as i32] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        for off in [0i64, 1, 2] {
            b.extend_from_slice(&off.to_le_bytes());
        }
        for _ in 0..3 {
            b.extend_from_slice(&3i64.to_le_bytes());
        }
        for p in &img.pixels[y0 * w..(y0 + rows) * w] {
            for c in 0..3 {
                let v = if p[c].is_finite() { p[c] } else { 0.0 };
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        out.push(packet(UPDATE_IMAGE_V3, &b));
        y0 += rows;
    }
    out
}

/// A connection to tev that shows the latest pass under one image name.
pub struct Tev {
    addr: String,
    name: String,
    stream: Option<TcpStream>,
    size: Option<(u32, u32)>,
    warned: bool,
}

impl Tev {
    /// A client for tev at `addr` (`HOST:PORT`; a bare port means 127.0.0.1), showing `name`.
    pub fn new(addr: &str, name: &str) -> Tev {
        let addr = if addr.chars().all(|c| c.is_ascii_digit()) {
            format!("127.0.0.1:{addr}")
        } else {
            addr.to_string()
        };
        Tev {
            addr,
            name: name.to_string(),
            stream: None,
            size: None,
            warned: false,
        }
    }

    /// Sends `img` (creating the image first when the connection or the size is new). Errors
    /// are returned once, then silent until a send succeeds again.
    pub fn send(&mut self, img: &Image) -> Option<String> {
        match self.try_send(img) {
            Ok(()) => {
                self.warned = false;
                None
            }
            Err(e) => {
                self.stream = None;
                self.size = None;
                if self.warned {
                    None
                } else {
                    self.warned = true;
                    Some(format!(
                        "warning: --tev {}: {e} (retrying each pass)",
                        self.addr
                    ))
                }
            }
        }
    }

    fn try_send(&mut self, img: &Image) -> std::io::Result<()> {
        if self.stream.is_none() {
            let addr = std::net::ToSocketAddrs::to_socket_addrs(&self.addr)?
                .next()
                .ok_or_else(|| std::io::Error::other("no address"))?;
            let s = TcpStream::connect_timeout(&addr, Duration::from_millis(500))?;
            s.set_write_timeout(Some(Duration::from_secs(2)))?;
            s.set_nodelay(true)?;
            self.stream = Some(s);
        }
        let s = self.stream.as_mut().expect("connected above");
        if self.size != Some((img.width, img.height)) {
            s.write_all(&create_image(&self.name, img.width, img.height))?;
            self.size = Some((img.width, img.height));
        }
        for p in update_image(&self.name, img) {
            s.write_all(&p)?;
        }
        s.flush()
    }
}
