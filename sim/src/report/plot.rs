//! PNG plots in the manner of the paper's figures, drawn with `plotters` on its bitmap backend:
//! [`lines`] for quantities over time (Fig. 3: the task error, one line per controller; Fig. 4,
//! top: the weights of the trained models during selection) and [`bars`] for one value per
//! environment and controller (Fig. 4, bottom: the RMSE per environment).
//!
//! Text is set in DejaVu Sans, embedded in the crate (`sim/assets/`), so plots need no system
//! fonts.
//!
//! ```no_run
//! use gmlmpc_sim::report::plot::{Figure, Line, lines};
//!
//! let figure = Figure::new("Door opening", "t (s)", "door angle error (rad)");
//! let gml = Line::new("gmL-MPC", (0..100).map(|k| (k as f64 * 0.1, (-0.3 * k as f64).exp())));
//! lines(std::path::Path::new("door.png"), &figure, &[gml])?;
//! # Ok::<(), gmlmpc_sim::report::ReportError>(())
//! ```

use super::ReportError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;
use std::sync::OnceLock;

/// The font family every plot uses.
const FONT: &str = "sans-serif";

/// DejaVu Sans, registered with plotters once per process.
static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Line and bar colours, in series order (the four controllers take the first four; a bank of
/// task models up to sixteen).
const PALETTE: [RGBColor; 16] = [
    RGBColor(90, 90, 90),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(0, 0, 128),
    RGBColor(152, 223, 138),
    RGBColor(255, 152, 150),
    RGBColor(197, 176, 213),
    RGBColor(128, 128, 0),
    RGBColor(0, 128, 128),
];

/// Titles, axis labels, size and (optionally) a fixed y range of one plot.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// The caption above the plot.
    pub title: String,
    /// The x axis' label.
    pub x_label: String,
    /// The y axis' label.
    pub y_label: String,
    /// Width and height in pixels.
    pub size: (u32, u32),
    /// The y range; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
}

impl Figure {
    /// A 900 × 500 plot whose y range fits the data.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Figure {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            size: (900, 500),
            y_range: None,
        }
    }

    /// The same plot with a fixed y range (e.g. `(0, 1)` for task weights).
    pub fn with_y_range(self, low: f64, high: f64) -> Self {
        Figure {
            y_range: Some((low, high)),
            ..self
        }
    }
}

/// One labelled line of `(x, y)` points; non-finite points break the line.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    /// The legend entry.
    pub label: String,
    /// The points, in drawing order.
    pub points: Vec<(f64, f64)>,
}

impl Line {
    /// A line from its legend entry and points.
    pub fn new(label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        Line {
            label: label.into(),
            points: points.into_iter().collect(),
        }
    }
}

/// One group of bars (an environment), one value per series (a controller).
#[derive(Clone, Debug, PartialEq)]
pub struct BarGroup {
    /// The label under the group.
    pub label: String,
    /// One value per series; a non-finite value draws no bar.
    pub values: Vec<f64>,
}

/// Draws `lines` over a shared x axis into the PNG file `path`, with a legend.
pub fn lines(path: &Path, figure: &Figure, lines: &[Line]) -> Result<(), ReportError> {
    let finite = || {
        lines
            .iter()
            .flat_map(|l| &l.points)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    };
    let x_range = span(finite().map(|p| p.0)).ok_or_else(|| no_data(path))?;
    let y_range = match figure.y_range {
        Some(range) => range,
        None => padded(span(finite().map(|p| p.1)).ok_or_else(|| no_data(path))?),
    };
    draw(path, figure, |root| {
        let mut chart = chart(root, figure, x_range, y_range)?;
        chart
            .configure_mesh()
            .x_desc(&figure.x_label)
            .y_desc(&figure.y_label)
            .label_style((FONT, 15))
            .draw()?;
        for (n, line) in lines.iter().enumerate() {
            let colour = PALETTE[n % PALETTE.len()];
            let style = colour.stroke_width(2);
            for piece in line
                .points
                .split(|(x, y)| !(x.is_finite() && y.is_finite()))
                .filter(|piece| !piece.is_empty())
            {
                chart.draw_series(LineSeries::new(piece.iter().copied(), style))?;
            }
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
                .label(&line.label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
        }
        legend(&mut chart)
    })
}

/// Draws grouped bars into the PNG file `path`: one group per entry of `groups`, one bar per
/// entry of `series` in each (its legend entry), from zero up.
pub fn bars(
    path: &Path,
    figure: &Figure,
    series: &[String],
    groups: &[BarGroup],
) -> Result<(), ReportError> {
    if let Some(g) = groups.iter().find(|g| g.values.len() != series.len()) {
        return Err(ReportError::Shape(format!(
            "bar group {:?} has {} values for {} series",
            g.label,
            g.values.len(),
            series.len()
        )));
    }
    let values = || {
        groups
            .iter()
            .flat_map(|g| &g.values)
            .copied()
            .filter(|v| v.is_finite())
    };
    let y_range = match figure.y_range {
        Some(range) => range,
        None => {
            // From zero (or below, for negative values), with room above for the
            // legend.
            let (low, high) = span(values().chain([0.0])).ok_or_else(|| no_data(path))?;
            let room = 0.45 * (high - low).max(f64::MIN_POSITIVE);
            (if low < 0.0 { low - room } else { 0.0 }, high + room)
        }
    };
    let width = 0.8 / series.len().max(1) as f64;
    draw(path, figure, |root| {
        let mut chart = chart(root, figure, (0.0, groups.len().max(1) as f64), y_range)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc(&figure.y_label)
            .label_style((FONT, 15))
            .draw()?;
        for (j, name) in series.iter().enumerate() {
            let colour = PALETTE[j % PALETTE.len()];
            let bars = groups.iter().enumerate().filter_map(|(i, g)| {
                let v = g.values[j];
                let x0 = i as f64 + 0.1 + j as f64 * width;
                v.is_finite()
                    .then(|| Rectangle::new([(x0, 0.0), (x0 + width, v)], colour.filled()))
            });
            chart.draw_series(bars)?.label(name).legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 14, y + 5)], colour.filled())
            });
        }
        let below = (FONT, 15)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Top));
        for (i, g) in groups.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(i as f64 + 0.5, y_range.0));
            root.draw(&Text::new(g.label.as_str(), (px, py + 8), below.clone()))?;
        }
        legend(&mut chart)
    })
}

type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;
type DrawResult<T> =
    Result<T, DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>>;

fn chart<'a, 'b>(
    root: &'a DrawingArea<BitMapBackend<'b>, Shift>,
    figure: &Figure,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> DrawResult<Chart<'a, 'b>> {
    ChartBuilder::on(root)
        .caption(&figure.title, (FONT, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
}

fn legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>) -> DrawResult<()> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 15))
        .draw()
}

/// Creates the bitmap, lets `body` draw on it, and writes the PNG.
fn draw(
    path: &Path,
    figure: &Figure,
    body: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> DrawResult<()>,
) -> Result<(), ReportError> {
    register_font();
    let error = |e: DrawingAreaErrorKind<_>| ReportError::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let root = BitMapBackend::new(path, figure.size).into_drawing_area();
    root.fill(&WHITE).map_err(error)?;
    body(&root).map_err(error)?;
    root.present().map_err(error)
}

fn register_font() {
    static REGISTERED: OnceLock<()> = OnceLock::new();
    REGISTERED.get_or_init(|| {
        // The embedded file is a valid TrueType font; the tests draw text with it.
        if plotters::style::register_font(FONT, FontStyle::Normal, DEJAVU_SANS).is_err() {
            log::error!("the embedded DejaVu Sans could not be loaded; plots will lack text");
        }
    });
}

/// The smallest and largest of `values`, or `None` if there are none.
fn span(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// A range with 5 % of room on either side, and a unit width when the data is one value.
fn padded((low, high): (f64, f64)) -> (f64, f64) {
    let pad = if high > low {
        0.05 * (high - low)
    } else {
        0.5 * low.abs().max(1.0)
    };
    (low - pad, high + pad)
}

fn no_data(path: &Path) -> ReportError {
    ReportError::Shape(format!("{}: nothing finite to plot", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Decodes the PNG at `path`: its size and RGB pixels.
    fn decode(path: &Path) -> ((u32, u32), Vec<u8>) {
        let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
        let mut reader = decoder.read_info().unwrap();
        let mut pixels = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut pixels).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        pixels.truncate(info.buffer_size());
        ((info.width, info.height), pixels)
    }

    /// Whether any pixel of the rows `rows` is dark (text or axes), at image width `w`.
    fn has_ink(pixels: &[u8], w: u32, rows: std::ops::Range<u32>) -> bool {
        let row = 3 * w as usize;
        pixels[rows.start as usize * row..rows.end as usize * row]
            .chunks(3)
            .any(|p| p.iter().all(|&c| c < 100))
    }

    /// A fresh file name in the temporary folder, one per test.
    fn temp(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("gmlmpc-plot-{}-{name}", std::process::id()))
    }

    #[test]
    fn line_plot_is_a_png_of_the_right_size_with_text() {
        let path = temp("lines.png");
        let figure = Figure::new("Carrying, m = 12 kg", "t (s)", "joint position RMSE (rad)");
        let line = |label, rate: f64| {
            Line::new(
                label,
                (0..300).map(move |k| {
                    let t = k as f64 / 30.0;
                    (t, 0.2 * (-rate * t).exp())
                }),
            )
        };
        let mut broken = line("acMPC", 0.1);
        broken.points[100].1 = f64::NAN;
        lines(
            &path,
            &figure,
            &[line("standardMPC", 0.0), broken, line("gmL-MPC", 1.0)],
        )
        .unwrap();
        let ((w, h), pixels) = decode(&path);
        assert_eq!((w, h), figure.size);
        // The caption (rows 12..34) is drawn: the embedded font works.
        assert!(has_ink(&pixels, w, 12..34), "no caption text");
        // Each series' colour appears.
        for c in &PALETTE[..3] {
            assert!(
                pixels.chunks(3).any(|p| p == [c.0, c.1, c.2]),
                "{c:?} missing"
            );
        }
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn bar_plot_is_a_png_of_the_right_size() {
        let path = temp("bars.png");
        let figure = Figure::new("Push, Table II", "", "base velocity RMSE (m/s)");
        let figure = Figure {
            size: (640, 400),
            ..figure
        };
        let series: Vec<String> = ["standardMPC", "gmL-MPC"].map(String::from).into();
        let groups: Vec<BarGroup> = (1..=5)
            .map(|e| BarGroup {
                label: format!("E{e}"),
                values: vec![
                    0.1 * e as f64,
                    if e == 3 { f64::NAN } else { 0.02 * e as f64 },
                ],
            })
            .collect();
        bars(&path, &figure, &series, &groups).unwrap();
        let ((w, h), pixels) = decode(&path);
        assert_eq!((w, h), (640, 400));
        assert!(has_ink(&pixels, w, 12..34), "no caption text");
        assert!(has_ink(&pixels, w, h - 45..h), "no group labels");
        for c in &PALETTE[..2] {
            assert!(
                pixels.chunks(3).any(|p| p == [c.0, c.1, c.2]),
                "{c:?} missing"
            );
        }
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn nothing_to_plot_is_an_error_not_a_panic() {
        let path = temp("empty.png");
        let figure = Figure::new("empty", "t", "y");
        let nan = Line::new("nan", [(0.0, f64::NAN)]);
        let e = lines(&path, &figure, &[nan]).unwrap_err();
        assert!(e.to_string().ends_with("nothing finite to plot"), "{e}");
        let groups = [BarGroup {
            label: "E1".into(),
            values: vec![1.0],
        }];
        let e = bars(&path, &figure, &["a".into(), "b".into()], &groups).unwrap_err();
        assert_eq!(e.to_string(), "bar group \"E1\" has 1 values for 2 series");
        assert!(!path.exists());
    }
}
