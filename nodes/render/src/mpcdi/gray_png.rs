//! One-channel PNG (8 or 16 bits): the MPCDI alpha and beta maps.

use super::MpcdiError;

/// Encodes a grey image, row-major from the top row; `bits` is 8 or 16.
pub fn encode(width: u32, height: u32, bits: u8, data: &[u16]) -> Result<Vec<u8>, MpcdiError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(if bits == 16 {
            png::BitDepth::Sixteen
        } else {
            png::BitDepth::Eight
        });
        let mut w = enc
            .write_header()
            .map_err(|e| MpcdiError::Format(format!("PNG: {e}")))?;
        let bytes: Vec<u8> = if bits == 16 {
            data.iter().flat_map(|v| v.to_be_bytes()).collect()
        } else {
            data.iter().map(|&v| v.min(255) as u8).collect()
        };
        w.write_image_data(&bytes)
            .map_err(|e| MpcdiError::Format(format!("PNG: {e}")))?;
    }
    Ok(out)
}

/// Decodes a one-channel 8- or 16-bit PNG: (width, height, bits, values from the top row).
pub fn decode(bytes: &[u8]) -> Result<(u32, u32, u8, Vec<u16>), MpcdiError> {
    let bad = |m: String| MpcdiError::Format(format!("PNG: {m}"));
    let dec = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut r = dec.read_info().map_err(|e| bad(e.to_string()))?;
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).map_err(|e| bad(e.to_string()))?;
    if info.color_type != png::ColorType::Grayscale {
        return Err(bad(format!(
            "colour type {:?}, expected one grey channel",
            info.color_type
        )));
    }
    let buf = &buf[..info.buffer_size()];
    let data = match info.bit_depth {
        png::BitDepth::Eight => buf.iter().map(|&b| u16::from(b)).collect(),
        png::BitDepth::Sixteen => buf
            .chunks_exact(2)
            .map(|c| u16::from_be_bytes([c[0], c[1]]))
            .collect(),
        d => return Err(bad(format!("bit depth {d:?}, expected 8 or 16"))),
    };
    let bits = if info.bit_depth == png::BitDepth::Sixteen {
        16
    } else {
        8
    };
    Ok((info.width, info.height, bits, data))
}
