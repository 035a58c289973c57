//! Shared plotting helpers: the bundled font (plotters renders text with DejaVu Sans compiled
//! into the binary, never a system font) and raw image blitting into a plotters buffer.

use std::sync::Once;

static FONTS: Once = Once::new();

/// The font family name every fisx figure uses.
pub const FONT: &str = "sans-serif";

/// Registers the bundled fonts with plotters; cheap after the first call.
pub fn init_fonts() {
    FONTS.call_once(|| {
        use plotters::style::FontStyle;
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("the bundled DejaVu Sans font did not load"));
        plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold())
            .unwrap_or_else(|_| panic!("the bundled DejaVu Sans Bold font did not load"));
    });
}

/// Copies a `size` x `size` RGB tile into an RGB buffer of width `width`, scaled up by an
/// integer factor with nearest-neighbour sampling (pixels stay crisp at 64x64).
pub fn blit(buf: &mut [u8], width: usize, x0: usize, y0: usize, tile: &[u8], size: usize, scale: usize) {
    let height = buf.len() / (width * 3);
    for y in 0..size * scale {
        for x in 0..size * scale {
            let (bx, by) = (x0 + x, y0 + y);
            if bx >= width || by >= height {
                continue;
            }
            let s = ((y / scale) * size + x / scale) * 3;
            let d = (by * width + bx) * 3;
            buf[d..d + 3].copy_from_slice(&tile[s..s + 3]);
        }
    }
}

/// Saves an RGB buffer as PNG atomically.
pub fn save_png(path: &std::path::Path, buf: &[u8], width: usize, height: usize) -> anyhow::Result<()> {
    use image::ImageEncoder;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out).write_image(
        buf,
        width as u32,
        height as u32,
        image::ExtendedColorType::Rgb8,
    )?;
    crate::atomic::write_file(path, &out)
}
