//! What the report's and the learning curve's plots share: a white PNG drawn through plotters
//! with the shipped font, and lines with their marks named in a boxed legend.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Draws a `w` x `h` picture with `draw` on white and saves it as a PNG at `path`.
pub fn save_png(
    path: &Path,
    (w, h): (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<(), String> {
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let mut pixels = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(&root)?;
        root.present().map_err(|e| e.to_string())?;
    }
    image::RgbImage::from_raw(w, h, pixels).expect("buffer of w x h x 3").save(path).map_err(|e| e.to_string())
}

/// Line `k` (the palette's `k`-th colour) through `line`, a dot at each of `marks`, named
/// `label` in the legend.
pub fn labelled_line<'a, X, Y>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, Cartesian2d<X, Y>>,
    k: usize,
    label: String,
    line: Vec<(f32, f32)>,
    marks: &[(f32, f32)],
) -> Result<(), String>
where
    X: Ranged<ValueType = f32>,
    Y: Ranged<ValueType = f32>,
{
    let color = Palette99::pick(k).to_rgba();
    chart
        .draw_series(LineSeries::new(line, color.stroke_width(2)))
        .map_err(|e| e.to_string())?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
    chart.draw_series(marks.iter().map(|&p| Circle::new(p, 3, color.filled()))).map_err(|e| e.to_string())?;
    Ok(())
}

/// The lines' legend, boxed at `position` in text of `size`.
pub fn legend<'a, X, Y>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, Cartesian2d<X, Y>>,
    position: SeriesLabelPosition,
    size: u32,
) -> Result<(), String>
where
    X: Ranged<ValueType = f32>,
    Y: Ranged<ValueType = f32>,
{
    chart
        .configure_series_labels()
        .position(position)
        .label_font(("sans-serif", size))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())
}
