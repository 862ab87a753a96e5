//! Figures as PNG and SVG (plotters, bitmap + SVG backends, bundled DejaVu Sans so no
//! system font library is needed). A [`Figure`] is data; [`Figure::save`] draws it twice.
//! Each file is drawn to a temporary beside it, checked to be complete, synced and renamed
//! into place, so a failed write (a full disk) leaves the previous figure intact and is an
//! error. The legend sits in a strip right of the plotting area, where it hides no data.

use std::collections::BTreeMap;

use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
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
    /// Draw the line dashed (an unstable orbit). A line breaks at non-finite points.
    pub dashed: bool,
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
    /// A grid of coloured cells under the series (a basin map).
    pub raster: Option<Raster>,
    /// Filled bands under the series (stacked fractions).
    pub bands: Vec<Band>,
}

/// The region between two curves over the same x values, filled.
#[derive(Debug, Clone)]
pub struct Band {
    pub label: String,
    pub color: RGBColor,
    /// (x, lower, upper), in x order.
    pub points: Vec<(f64, f64, f64)>,
}

/// A grid of `nx` × `ny` cells over [x0, x1] × [y0, y1] (cell centres at the ends),
/// each a colour index into `legend` or none. Drawn at most [`RASTER_CELLS`] cells a side
/// (nearest cell), so a 1000 × 1000 basin map is one picture of bounded cost, in PNG and
/// in SVG alike.
#[derive(Debug, Clone)]
pub struct Raster {
    pub nx: usize,
    pub ny: usize,
    pub x: (f64, f64),
    pub y: (f64, f64),
    /// Row-major (y outer): `cells[j * nx + i]`.
    pub cells: Vec<Option<u16>>,
    pub legend: Vec<(String, RGBColor)>,
}

/// Cells drawn per side of a raster, at most (PNG; the SVG draws a quarter as many).
pub const RASTER_CELLS: usize = 400;

impl Raster {
    /// The cell edges of index `k` of `n` cells whose centres span [a, b].
    fn edges(k: usize, n: usize, (a, b): (f64, f64)) -> (f64, f64) {
        let h = if n > 1 { (b - a) / (n - 1) as f64 } else { 1e-3_f64.max(a.abs() * 1e-3) };
        let c = a + h * k as f64;
        (c - 0.5 * h, c + 0.5 * h)
    }

    fn draw<DB: DrawingBackend, CT: plotters::coord::CoordTranslate<From = (f64, f64)>>(
        &self,
        chart: &mut ChartContext<'_, DB, CT>,
        side: usize,
    ) -> Result<(), String> {
        let (mx, my) = (self.nx.min(side), self.ny.min(side));
        let mut rects = Vec::with_capacity(mx * my);
        for v in 0..my {
            for u in 0..mx {
                // The cell of the full grid nearest the drawn cell's centre.
                let i = ((u as f64 + 0.5) * self.nx as f64 / mx as f64) as usize;
                let j = ((v as f64 + 0.5) * self.ny as f64 / my as f64) as usize;
                let Some(k) = self.cells[j.min(self.ny - 1) * self.nx + i.min(self.nx - 1)] else { continue };
                let (xa, _) = Raster::edges(u * self.nx / mx, self.nx, self.x);
                let (_, xb) = Raster::edges(((u + 1) * self.nx / mx).max(1) - 1, self.nx, self.x);
                let (ya, _) = Raster::edges(v * self.ny / my, self.ny, self.y);
                let (_, yb) = Raster::edges(((v + 1) * self.ny / my).max(1) - 1, self.ny, self.y);
                rects.push(Rectangle::new([(xa, ya), (xb, yb)], self.legend[k as usize].1.filled()));
            }
        }
        chart.draw_series(rects).map(|_| ()).map_err(|e| e.to_string())
    }

    fn bounds(&self) -> (f64, f64, f64, f64) {
        let (x0, _) = Raster::edges(0, self.nx, self.x);
        let (_, x1) = Raster::edges(self.nx - 1, self.nx, self.x);
        let (y0, _) = Raster::edges(0, self.ny, self.y);
        let (_, y1) = Raster::edges(self.ny - 1, self.ny, self.y);
        (x0, x1, y0, y1)
    }
}

/// At most this many points per series are drawn (evenly strided).
const MAX_POINTS: usize = 60_000;

fn thin(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let stride = points.len().div_ceil(MAX_POINTS).max(1);
    points.iter().step_by(stride).copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect()
}

/// The pieces of a line between its non-finite points, thinned.
fn pieces(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    points.split(|(x, y)| !(x.is_finite() && y.is_finite())).filter(|p| !p.is_empty()).map(thin).collect()
}

impl Figure {
    fn bounds(&self) -> (f64, f64, f64, f64) {
        if let Some(r) = &self.raster {
            return r.bounds();
        }
        let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for (x, y) in self.series.iter().flat_map(|s| s.points.iter()).filter(|(x, y)| x.is_finite() && y.is_finite()) {
            x0 = x0.min(*x);
            x1 = x1.max(*x);
            y0 = y0.min(*y);
            y1 = y1.max(*y);
        }
        for (x, lo, hi) in self.bands.iter().flat_map(|b| b.points.iter()) {
            x0 = x0.min(*x);
            x1 = x1.max(*x);
            y0 = y0.min(*lo);
            y1 = y1.max(*hi);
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

    /// The legend's entries: reference lines first, then the series.
    fn legend(&self) -> Vec<(String, Marker, RGBColor)> {
        let mut out: Vec<(String, Marker, RGBColor)> = Vec::new();
        out.extend(self.vlines.iter().map(|(_, l)| (l.clone(), Marker::Line, REFERENCE_V)));
        out.extend(self.hlines.iter().map(|(_, l)| (l.clone(), Marker::Line, REFERENCE_H)));
        for s in &self.series {
            out.push((s.label.clone(), if s.scatter { Marker::Dot } else { Marker::Line }, s.color));
        }
        if let Some(r) = &self.raster {
            out.extend(r.legend.iter().map(|(l, c)| (l.clone(), Marker::Dot, *c)));
        }
        out.extend(self.bands.iter().map(|b| (b.label.clone(), Marker::Dot, b.color)));
        out
    }

    /// Width of the legend strip in pixels: the longest label at the legend's font size.
    fn legend_width(&self) -> u32 {
        let longest = self.legend().iter().map(|(l, _, _)| l.chars().count()).max().unwrap_or(0);
        if longest == 0 { 0 } else { (40 + 7 * longest as u32).min(480) }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, raster_side: usize) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (width, _) = root.dim_in_pixel();
        let (plot, strip) = root.split_horizontally(width - self.legend_width());
        let (x0, x1, y0, y1) = self.bounds();
        let mut chart = ChartBuilder::on(&plot)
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
        if let Some(r) = &self.raster {
            r.draw(&mut chart, raster_side)?;
        }
        for b in &self.bands {
            let outline: Vec<(f64, f64)> =
                b.points.iter().map(|p| (p.0, p.2)).chain(b.points.iter().rev().map(|p| (p.0, p.1))).collect();
            chart.draw_series(std::iter::once(Polygon::new(outline, b.color.filled()))).map_err(e)?;
        }
        for (v, _) in &self.vlines {
            chart.draw_series(LineSeries::new([(*v, y0), (*v, y1)], REFERENCE_V.stroke_width(1))).map_err(e)?;
        }
        for (v, _) in &self.hlines {
            chart.draw_series(LineSeries::new([(x0, *v), (x1, *v)], REFERENCE_H.stroke_width(1))).map_err(e)?;
        }
        for s in &self.series {
            let c = s.color;
            if s.scatter {
                chart.draw_series(thin(&s.points).iter().map(|p| Circle::new(*p, 2, c.filled()))).map_err(e)?;
            } else {
                for pts in pieces(&s.points) {
                    if s.dashed {
                        chart.draw_series(DashedLineSeries::new(pts, 6, 4, c.stroke_width(1))).map_err(e)?;
                    } else {
                        chart.draw_series(LineSeries::new(pts, c.stroke_width(1))).map_err(e)?;
                    }
                }
            }
        }
        for (k, (label, marker, c)) in self.legend().into_iter().enumerate() {
            let y = 60 + 22 * k as i32;
            match marker {
                Marker::Dot => strip.draw(&Circle::new((14, y), 3, c.filled())).map_err(e)?,
                Marker::Line => strip.draw(&PathElement::new([(5, y), (23, y)], c.stroke_width(2))).map_err(e)?,
            }
            strip.draw(&Text::new(label, (30, y - 7), ("sans-serif", 13).into_font())).map_err(e)?;
        }
        root.present().map_err(e)?;
        Ok(())
    }

    /// Writes `base.png` and `base.svg`, each atomically (see the module doc).
    pub fn save(&self, base: &Path) -> Result<(), String> {
        register_font();
        let size = (1000 + self.legend_width(), 640);
        // Appended, not `with_extension`: a base such as `phase_M0.320` keeps its dots.
        let with = |ext: &str| {
            let mut name = base.file_name().unwrap_or_default().to_os_string();
            name.push(ext);
            base.with_file_name(name)
        };
        let (png, svg) = (with(".png"), with(".svg"));
        replace(&png, is_complete_png, |tmp| self.draw(&BitMapBackend::new(tmp, size).into_drawing_area(), RASTER_CELLS))?;
        replace(&svg, is_complete_svg, |tmp| self.draw(&SVGBackend::new(tmp, size).into_drawing_area(), RASTER_CELLS / 4))?;
        Ok(())
    }
}

/// How a legend entry is drawn.
#[derive(Debug, Clone, Copy)]
enum Marker {
    Line,
    Dot,
}

/// Colours of the reference lines x = v and y = v.
const REFERENCE_V: RGBColor = RGBColor(200, 30, 30);
const REFERENCE_H: RGBColor = RGBColor(30, 140, 30);

/// The temporary a figure is drawn to: hidden, in the same folder (so the rename is
/// atomic), with the figure's extension last (plotters picks the encoder from it).
fn temporary(path: &Path) -> PathBuf {
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let ext = path.extension().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp.{ext}"))
}

/// Draws `path` through a temporary: `draw` writes it, `complete` checks that the file
/// holds the whole image (an encoder that drops a write error leaves a truncated file),
/// then it is synced, renamed over `path` and the folder synced. On any failure the
/// temporary is removed, `path` is left as it was, and the error is returned.
fn replace(path: &Path, complete: fn(&Path) -> bool, draw: impl FnOnce(&Path) -> Result<(), String>) -> Result<(), String> {
    let tmp = temporary(path);
    let result = draw(&tmp)
        .and_then(|()| if complete(&tmp) { Ok(()) } else { Err("the written file is incomplete (disk full?)".into()) })
        .and_then(|()| crate::output::durable::sync_file(&tmp).map_err(|e| e.to_string()))
        .and_then(|()| std::fs::rename(&tmp, path).map_err(|e| e.to_string()))
        .and_then(|()| crate::output::durable::sync_parent(path).map_err(|e| e.to_string()));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|m| format!("{}: {m}", path.display()))
}

/// The last `n` bytes of a regular file (None for anything else, or a shorter file).
fn tail(path: &Path, n: usize) -> Option<Vec<u8>> {
    let mut f = std::fs::File::open(path).ok()?;
    let meta = f.metadata().ok()?;
    if !meta.is_file() || meta.len() < n as u64 {
        return None;
    }
    f.seek(SeekFrom::End(-(n as i64))).ok()?;
    let mut buf = vec![0; n];
    f.read_exact(&mut buf).ok()?;
    Some(buf)
}

/// A PNG ends with its IEND chunk (length 0, type, CRC).
fn is_complete_png(path: &Path) -> bool {
    tail(path, 12).is_some_and(|t| t == [0, 0, 0, 0, b'I', b'E', b'N', b'D', 0xAE, 0x42, 0x60, 0x82])
}

/// An SVG ends with its closing tag.
fn is_complete_svg(path: &Path) -> bool {
    tail(path, 16).is_some_and(|t| String::from_utf8_lossy(&t).trim_end().ends_with("</svg>"))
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

/// The colour of key `k`: the palette, then (past its 10 colours) the palette mixed
/// halfway with white, then with black, and so on ever closer to them, so that a legend of
/// more keys than colours never shows two keys alike (a map has a dozen attractor types).
pub fn color(k: usize) -> plotters::style::RGBColor {
    let RGBColor(r, g, b) = PALETTE[k % PALETTE.len()];
    let round = k / PALETTE.len();
    if round == 0 {
        return RGBColor(r, g, b);
    }
    let to = if round % 2 == 1 { 255.0 } else { 0.0 };
    let w = 1.0 - 0.5f64.powi(round.div_ceil(2) as i32);
    let mix = |c: u8| (c as f64 + (to - c as f64) * w).round() as u8;
    RGBColor(mix(r), mix(g), mix(b))
}

/// Groups points by a key, in key order, as coloured scatter series.
pub fn scatter(groups: BTreeMap<String, Vec<(f64, f64)>>) -> Vec<Series> {
    groups
        .into_iter()
        .enumerate()
        .map(|(k, (label, points))| Series { label, points, color: color(k), scatter: true, dashed: false })
        .collect()
}
