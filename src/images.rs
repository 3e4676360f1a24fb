//! Images of projected clusters (like the paper's figure 5b): the rods'
//! projections on the xy plane as dark strokes on white, rendered with
//! plotters into a buffer and encoded as PNG.

use plotters::prelude::*;
use smolsed_particles::Rod;
use std::io::Write;

/// Writes a `size`×`size` PNG of `rods` seen along −z, scaled so that the
/// projection fills the image with a 5% margin.
pub fn cluster_png(rods: &[Rod], size: u32, w: &mut dyn Write) -> anyhow::Result<()> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for r in rods {
        for p in [r.a, r.b] {
            for k in 0..2 {
                lo[k] = lo[k].min(p.0[k]);
                hi[k] = hi[k].max(p.0[k]);
            }
        }
    }
    let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-9);
    let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    let scale = 0.9 * f64::from(size) / extent;
    let px = |x: f64, y: f64| {
        (
            (0.5 * f64::from(size) + (x - centre[0]) * scale).round() as i32,
            (0.5 * f64::from(size) - (y - centre[1]) * scale).round() as i32,
        )
    };
    let stroke = ((scale * 0.08).round() as u32).clamp(1, 4);
    let mut buffer = vec![0u8; (size * size * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (size, size)).into_drawing_area();
        root.fill(&WHITE)?;
        let style = ShapeStyle::from(&RGBColor(20, 20, 40)).stroke_width(stroke);
        for r in rods {
            root.draw(&PathElement::new(
                vec![px(r.a.0[0], r.a.0[1]), px(r.b.0[0], r.b.0[1])],
                style,
            ))?;
        }
        root.present()?;
    }
    let mut encoder = png::Encoder::new(w, size, size);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.write_header()?.write_image_data(&buffer)?;
    Ok(())
}
