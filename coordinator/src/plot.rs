//! Figures as PNG and SVG (plotters, bitmap + SVG backends, bundled DejaVu Sans so no
//! system font library is needed). A [`Figure`] is data; [`Figure::save`] draws it twice.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // The bundled font is valid TTF; a failure would only leave text unrendered.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// One polyline or scatter.
#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    /// Draw as points instead of a line.
    pub scatter: bool,
}

/// A 2-D chart with optional reference lines (the discontinuity surfaces).
#[derive(Debug, Clone, Default)]
pub struct Figure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Vertical lines x = v with labels.
    pub vlines: Vec<(f64, String)>,
    /// Horizontal lines y = v with labels.
    pub hlines: Vec<(f64, String)>,
}

/// At most this many points per series are drawn (evenly strided).
const MAX_POINTS: usize = 60_000;

fn thin(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let stride = points.len().div_ceil(MAX_POINTS).max(1);
    points.iter().step_by(stride).copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect()
}

impl Figure {
    fn bounds(&self) -> (f64, f64, f64, f64) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for (x, y) in self.series.iter().flat_map(|s| s.points.iter()).filter(|(x, y)| x.is_finite() && y.is_finite()) {
            x0 = x0.min(*x);
            x1 = x1.max(*x);
            y0 = y0.min(*y);
            y1 = y1.max(*y);
        }
        for (v, _) in &self.vlines {
            x0 = x0.min(*v);
            x1 = x1.max(*v);
        }
        for (v, _) in &self.hlines {
            y0 = y0.min(*v);
            y1 = y1.max(*v);
        }
        if !x0.is_finite() {
            return (0.0, 1.0, 0.0, 1.0);
        }
        let pad = |a: f64, b: f64| {
            let d = if b > a { 0.04 * (b - a) } else { 0.5 * a.abs().max(1e-3) };
            (a - d, b + d)
        };
        let (x0, x1) = pad(x0, x1);
        let (y0, y1) = pad(y0, y1);
        (x0, x1, y0, y1)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (x0, x1, y0, y1) = self.bounds();
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 14))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(e)?;
        let reference = RGBColor(200, 30, 30);
        for (v, label) in &self.vlines {
            chart
                .draw_series(LineSeries::new([(*v, y0), (*v, y1)], reference.stroke_width(1)))
                .map_err(e)?
                .label(label.clone())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], reference));
        }
        let reference_h = RGBColor(30, 140, 30);
        for (v, label) in &self.hlines {
            chart
                .draw_series(LineSeries::new([(x0, *v), (x1, *v)], reference_h.stroke_width(1)))
                .map_err(e)?
                .label(label.clone())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], reference_h));
        }
        for s in &self.series {
            let pts = thin(&s.points);
            let c = s.color;
            if s.scatter {
                chart
                    .draw_series(pts.iter().map(|p| Circle::new(*p, 2, c.filled())))
                    .map_err(e)?
                    .label(s.label.clone())
                    .legend(move |(x, y)| Circle::new((x + 9, y), 3, c.filled()));
            } else {
                chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(1)))
                    .map_err(e)?
                    .label(s.label.clone())
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], c));
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(e)?;
        root.present().map_err(e)?;
        Ok(())
    }

    /// Writes `base.png` and `base.svg`.
    pub fn save(&self, base: &Path) -> Result<(), String> {
        register_font();
        let size = (1000, 640);
        let png = base.with_extension("png");
        let svg = base.with_extension("svg");
        self.draw(&BitMapBackend::new(&png, size).into_drawing_area()).map_err(|m| format!("{}: {m}", png.display()))?;
        self.draw(&SVGBackend::new(&svg, size).into_drawing_area()).map_err(|m| format!("{}: {m}", svg.display()))?;
        Ok(())
    }
}

/// The palette used for series: Okabe–Ito (colour-blind safe), then black and greys, so
/// up to ten attractor types get distinct colours before it repeats.
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(213, 94, 0),
    RGBColor(240, 228, 66),
    RGBColor(0, 0, 0),
    RGBColor(120, 120, 120),
    RGBColor(190, 190, 190),
];
