//! Portable float map (PFM): the MPCDI warp file format. A text header — `PF` (3 channels) or
//! `Pf` (1 channel), then `width height`, then a scale whose sign gives the byte order
//! (negative: little-endian) — followed by raw 32-bit floats, rows from the *bottom* of the
//! image to the top. Here data in memory is row-major from the top row, like every other map.

use super::MpcdiError;

/// A float image: `channels` values per pixel, row-major from the top row.
#[derive(Debug, Clone, PartialEq)]
pub struct Pfm {
    /// (px)
    pub width: u32,
    /// (px)
    pub height: u32,
    /// 1 or 3.
    pub channels: u8,
    /// `width · height · channels` values.
    pub data: Vec<f32>,
}

impl Pfm {
    /// Little-endian PFM bytes (scale −1).
    pub fn to_bytes(&self) -> Vec<u8> {
        let tag = if self.channels == 3 { "PF" } else { "Pf" };
        let mut out = format!("{tag}\n{} {}\n-1.0\n", self.width, self.height).into_bytes();
        let row = self.width as usize * self.channels as usize;
        out.reserve(self.data.len() * 4);
        for r in self.data.chunks_exact(row).rev() {
            for v in r {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        out
    }

    /// Parses PFM bytes of either byte order.
    pub fn from_bytes(bytes: &[u8]) -> Result<Pfm, MpcdiError> {
        let bad = |m: &str| MpcdiError::Format(format!("PFM: {m}"));
        // Three whitespace-separated header tokens after the tag, then one whitespace byte.
        let mut pos = 0;
        let mut token = || -> Result<String, MpcdiError> {
            while pos < bytes.len() && bytes[pos].is_ascii_whitespace() {
                pos += 1;
            }
            let start = pos;
            while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() {
                pos += 1;
            }
            if start == pos {
                return Err(bad("header ends early"));
            }
            Ok(String::from_utf8_lossy(&bytes[start..pos]).into_owned())
        };
        let channels = match token()?.as_str() {
            "PF" => 3,
            "Pf" => 1,
            t => return Err(bad(&format!("tag {t:?}, expected PF or Pf"))),
        };
        let width: u32 = token()?.parse().map_err(|_| bad("width is not a number"))?;
        let height: u32 = token()?
            .parse()
            .map_err(|_| bad("height is not a number"))?;
        let scale: f32 = token()?.parse().map_err(|_| bad("scale is not a number"))?;
        let body = &bytes[(pos + 1).min(bytes.len())..];
        let n = width as usize * height as usize * channels as usize;
        if body.len() < n * 4 {
            return Err(bad(&format!(
                "{} bytes of data, expected {} for {width}×{height}×{channels}",
                body.len(),
                n * 4
            )));
        }
        let little = scale < 0.0;
        let row = width as usize * channels as usize;
        let mut data = vec![0f32; n];
        for (r, chunk) in body[..n * 4].chunks_exact(row * 4).enumerate() {
            let dst_row = height as usize - 1 - r;
            for (c, b) in chunk.chunks_exact(4).enumerate() {
                let b = [b[0], b[1], b[2], b[3]];
                data[dst_row * row + c] = if little {
                    f32::from_le_bytes(b)
                } else {
                    f32::from_be_bytes(b)
                };
            }
        }
        Ok(Pfm {
            width,
            height,
            channels,
            data,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_by_hand() {
        // 2×2, one channel: top row [1, 2], bottom row [3, 4]. The file holds the bottom row
        // first: 3, 4, 1, 2, each little-endian.
        let p = Pfm {
            width: 2,
            height: 2,
            channels: 1,
            data: vec![1.0, 2.0, 3.0, 4.0],
        };
        let b = p.to_bytes();
        let header = b"Pf\n2 2\n-1.0\n";
        assert_eq!(&b[..header.len()], header);
        let body: Vec<f32> = b[header.len()..]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        assert_eq!(body, vec![3.0, 4.0, 1.0, 2.0]);
        assert_eq!(Pfm::from_bytes(&b).unwrap(), p);
    }

    #[test]
    fn big_endian_and_nan_survive() {
        let mut b = b"PF\n1 1\n1.0\n".to_vec();
        for v in [0.25f32, f32::NAN, -3.5] {
            b.extend_from_slice(&v.to_be_bytes());
        }
        let p = Pfm::from_bytes(&b).unwrap();
        assert_eq!(p.data[0], 0.25);
        assert!(p.data[1].is_nan());
        assert_eq!(p.data[2], -3.5);
        assert!(Pfm::from_bytes(b"PF\n4 4\n-1.0\n\0\0").is_err());
    }
}
