//! Writes the room's blend and warp maps as PNG images to look at, and the MPCDI archives.
//!
//! `cargo run -p rigsim-render --example maps -- [screen file] [out dir]`
//! (defaults: rig/screen-f312-room.toml and a new temporary directory). Per projector:
//! `<name>_alpha.png` (16-bit grey: the blend weight, gamma-encoded as exported) and
//! `<name>_warp.png` (8-bit RGB: red = u, green = v of the rendered view, black off the screen),
//! plus `room-3d.mpcdi` and `room-a3.mpcdi`.

mod args;

use rigsim_render::mpcdi;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (cal, out) = args::calibration_and_out_dir("maps")?;
    for r in &cal.regions {
        let f = std::fs::File::create(out.join(format!("{}_alpha.png", r.id)))?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(f), r.width, r.height);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(if cal.bit_depth == 16 {
            png::BitDepth::Sixteen
        } else {
            png::BitDepth::Eight
        });
        let bytes: Vec<u8> = if cal.bit_depth == 16 {
            r.alpha.iter().flat_map(|v| v.to_be_bytes()).collect()
        } else {
            r.alpha.iter().map(|&v| v as u8).collect()
        };
        enc.write_header()?.write_image_data(&bytes)?;

        let f = std::fs::File::create(out.join(format!("{}_warp.png", r.id)))?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(f), r.width, r.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let to8 = |c: f32| (255.0 * c.clamp(0.0, 1.0)).round() as u8;
        let rgb: Vec<u8> = r
            .warp
            .iter()
            .flat_map(|&[u, v]| {
                if u.is_nan() {
                    [0, 0, 0]
                } else {
                    [to8(u), to8(v), 0]
                }
            })
            .collect();
        enc.write_header()?.write_image_data(&rgb)?;
        let f = &r.frustum;
        println!(
            "{}: {}×{}, frustum yaw {:.2}° (MPCDI, + right), left {:.2}° right {:.2}° up {:.2}° down {:.2}°",
            r.id, r.width, r.height, f.yaw_deg, f.left_deg, f.right_deg, f.up_deg, f.down_deg
        );
    }
    for (p, name) in [
        (mpcdi::Profile::Simulation3d, "room-3d.mpcdi"),
        (mpcdi::Profile::Advanced3d, "room-a3.mpcdi"),
    ] {
        std::fs::write(
            out.join(name),
            mpcdi::write(&cal, p, "2026-01-01 00:00:00")?,
        )?;
    }
    println!("wrote {}", out.display());
    Ok(())
}
