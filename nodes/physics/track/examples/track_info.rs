//! Prints a track's length, closure and segments: `cargo run -p rigsim-track --example
//! track_info -- tracks/default.toml`. Useful when authoring a track file.
fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "tracks/default.toml".into());
    let t = match rigsim_track::Track::load(&path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    println!(
        "{}: {:.3} m, closed: {}",
        t.name(),
        t.length_m(),
        t.is_closed()
    );
    if let Some(c) = t.closure() {
        println!(
            "closure: gap {:.6} m (end - start = [{:.6}, {:.6}] m), heading error {:.3e} rad, added {:.6} m, residual {:.2e} m / {:.2e} rad",
            c.gap_m, c.gap_xy_m[0], c.gap_xy_m[1], c.heading_error_rad, c.added_length_m, c.residual_m, c.residual_heading_rad
        );
    }
    for seg in t.segments() {
        let (x, y, h) = t.point_at(seg.s_start_m, 0.0);
        println!(
            "{:>9.2} m  {:<12} {:<18} L {:>8.3} m  k {:>9.5} -> {:>9.5} 1/m  at ({:>8.2}, {:>8.2}) {:>7.2} deg  z {:>6.2} m",
            seg.s_start_m,
            seg.kind,
            seg.name.as_deref().unwrap_or("-"),
            seg.length_m,
            seg.curvature_start_1pm,
            seg.curvature_end_1pm,
            x,
            y,
            h.to_degrees(),
            t.elevation_at(seg.s_start_m)
        );
    }
}
