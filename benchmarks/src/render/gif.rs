//! Animated GIF assembly with one fixed global palette (no per-frame quantisation):
//! the scene's own colours, the pad colour ramp and a 6×6×6 colour cube; each frame
//! stores only the rectangle that changed since the previous one, unchanged pixels
//! in it transparent, which keeps a hug of a few hundred frames small.

use std::borrow::Cow;
use std::collections::HashMap;

use super::image::Image;
use super::overlay;
use crate::error::{Error, Result};

/// Palette index left unused by colours and marking "unchanged".
const TRANSPARENT: u8 = 255;

/// Palette: exact scene colours first, then the pad ramp, then a colour cube.
fn palette(exact: &[[u8; 3]]) -> Vec<[u8; 3]> {
    let mut p: Vec<[u8; 3]> = Vec::with_capacity(256);
    let add = |c: [u8; 3], p: &mut Vec<[u8; 3]>| {
        if p.len() < TRANSPARENT as usize && !p.contains(&c) {
            p.push(c);
        }
    };
    for c in exact {
        add(*c, &mut p);
    }
    for raw in overlay::LOADED_RAW..=overlay::FULL_RAW {
        add(overlay::pad_rgb(raw), &mut p);
    }
    let steps = [0u8, 51, 102, 153, 204, 255];
    for r in steps {
        for g in steps {
            for b in steps {
                add([r, g, b], &mut p);
            }
        }
    }
    let mut v = 0u16;
    while p.len() < TRANSPARENT as usize {
        let g = (v % 256) as u8;
        add([g, g, g], &mut p);
        v += 7;
    }
    p.push([255, 0, 255]); // the transparent slot's colour is never shown
    p
}

/// Maps RGB to the nearest palette entry, caching per colour.
struct Mapper {
    palette: Vec<[u8; 3]>,
    cache: HashMap<[u8; 3], u8>,
}

impl Mapper {
    fn index(&mut self, c: [u8; 3]) -> u8 {
        if let Some(i) = self.cache.get(&c) {
            return *i;
        }
        let d = |p: &[u8; 3]| {
            (0..3)
                .map(|k| (p[k] as i32 - c[k] as i32).pow(2))
                .sum::<i32>()
        };
        let best = self.palette[..TRANSPARENT as usize]
            .iter()
            .enumerate()
            .min_by_key(|(_, p)| d(p))
            .map(|(i, _)| i as u8)
            .unwrap_or(0);
        self.cache.insert(c, best);
        best
    }
}

/// Streams frames of equal size into a GIF in memory.
pub struct GifWriter {
    enc: ::gif::Encoder<Vec<u8>>,
    mapper: Mapper,
    prev: Option<Vec<u8>>,
    width: u16,
    height: u16,
    /// Frames written.
    pub frames: usize,
}

impl GifWriter {
    /// A looping GIF of `width × height`; `exact` colours are kept exactly.
    pub fn new(width: u32, height: u32, exact: &[[u8; 3]]) -> Result<GifWriter> {
        let (w, h) = (u16::try_from(width), u16::try_from(height));
        let (Ok(width), Ok(height)) = (w, h) else {
            return Err(Error::arg(
                "gif size",
                format!("{width}×{height} exceeds 65535"),
            ));
        };
        let palette = palette(exact);
        let flat: Vec<u8> = palette.iter().flatten().copied().collect();
        let gif_err = |e: ::gif::EncodingError| Error::arg("gif", e.to_string());
        let mut enc = ::gif::Encoder::new(Vec::new(), width, height, &flat).map_err(gif_err)?;
        enc.set_repeat(::gif::Repeat::Infinite).map_err(gif_err)?;
        Ok(GifWriter {
            enc,
            mapper: Mapper {
                palette,
                cache: HashMap::new(),
            },
            prev: None,
            width,
            height,
            frames: 0,
        })
    }

    /// Appends a frame shown for `delay_cs` hundredths of a second.
    pub fn push(&mut self, img: &Image, delay_cs: u16) -> Result<()> {
        if img.width != self.width as u32 || img.height != self.height as u32 {
            return Err(Error::arg(
                "gif frame",
                "all frames must have the same size",
            ));
        }
        let (w, h) = (self.width as usize, self.height as usize);
        let idx: Vec<u8> = img
            .rgb
            .chunks_exact(3)
            .map(|c| self.mapper.index([c[0], c[1], c[2]]))
            .collect();
        // Changed rectangle against the previous frame (whole frame for the first).
        let (mut x0, mut y0, mut x1, mut y1) = (0, 0, w, h);
        if let Some(prev) = &self.prev {
            (x0, y0, x1, y1) = (w, h, 0, 0);
            for y in 0..h {
                for x in 0..w {
                    if idx[y * w + x] != prev[y * w + x] {
                        x0 = x0.min(x);
                        x1 = x1.max(x + 1);
                        y0 = y0.min(y);
                        y1 = y1.max(y + 1);
                    }
                }
            }
            if x0 >= x1 {
                (x0, y0, x1, y1) = (0, 0, 1, 1); // nothing changed: one transparent pixel
            }
        }
        let mut buf = Vec::with_capacity((x1 - x0) * (y1 - y0));
        for y in y0..y1 {
            for x in x0..x1 {
                let i = idx[y * w + x];
                let same = self.prev.as_ref().is_some_and(|p| p[y * w + x] == i);
                buf.push(if same { TRANSPARENT } else { i });
            }
        }
        let frame = ::gif::Frame {
            delay: delay_cs,
            dispose: ::gif::DisposalMethod::Keep,
            transparent: self.prev.is_some().then_some(TRANSPARENT),
            left: x0 as u16,
            top: y0 as u16,
            width: (x1 - x0) as u16,
            height: (y1 - y0) as u16,
            buffer: Cow::Owned(buf),
            ..::gif::Frame::default()
        };
        self.enc
            .write_frame(&frame)
            .map_err(|e| Error::arg("gif", e.to_string()))?;
        self.prev = Some(idx);
        self.frames += 1;
        Ok(())
    }

    /// The encoded file.
    pub fn finish(self) -> Result<Vec<u8>> {
        self.enc
            .into_inner()
            .map_err(|e| Error::arg("gif", e.to_string()))
    }
}
