//! Arms in three orthographic views (top = x-y, front = x-z, side = y-z), side by side, one row
//! per example, written as SVG by hand: `tsl_report`'s arm drawings are planar and share one
//! window and one set of arcs across panels, while these views each have their own axes and
//! only the top view shows the region's arcs.
//!
//! Every view of a figure draws the same metres per pixel on both of its axes, and the views of
//! one world axis share its extent: the top and front views line up in x, the front and side
//! views in z, as in an engineering drawing.

use std::fmt::Write as _;

use tsl_report::escape_html;

use crate::region::TableRegion;

/// An orthographic view: which world axes the drawing's horizontal and vertical are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// Seen from above: x right, y up.
    Top,
    /// Seen from -y: x right, z up.
    Front,
    /// Seen from +x: y right, z up.
    Side,
}

impl View {
    pub const ALL: [View; 3] = [View::Top, View::Front, View::Side];

    /// The world axes (0 = x, 1 = y, 2 = z) drawn right and up.
    pub fn axes(self) -> (usize, usize) {
        match self {
            View::Top => (0, 1),
            View::Front => (0, 2),
            View::Side => (1, 2),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            View::Top => "top (x-y)",
            View::Front => "front (x-z)",
            View::Side => "side (y-z)",
        }
    }

    /// The world point's coordinates in this view (right, up), metres.
    pub fn project(self, p: [f64; 3]) -> [f64; 2] {
        let (h, v) = self.axes();
        [p[h], p[v]]
    }
}

/// One arm pose: its joint origins from the first joint, then the tool point (world, m).
#[derive(Debug, Clone, PartialEq)]
pub struct Stick {
    pub points: Vec<[f64; 3]>,
    /// Palette index, shared with the legend.
    pub colour: usize,
    /// The start pose: dashed and faint; the end pose is solid.
    pub before: bool,
}

/// One row of the figure: the arms of one example and their tool paths.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ViewRow {
    pub title: String,
    pub sticks: Vec<Stick>,
    /// Tool paths over the steps, each with a palette index.
    pub paths: Vec<(Vec<[f64; 3]>, usize)>,
}

/// Where one view of one row lies on the page.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plot {
    pub view: View,
    /// Pixel of the plot's top-left corner.
    pub origin: [f64; 2],
    /// The world window, per drawn axis (right, up): [lo, hi].
    pub right: [f64; 2],
    pub up: [f64; 2],
    /// Pixels per metre, on both axes.
    pub scale: f64,
}

impl Plot {
    /// The pixel of world point `p` (SVG y grows downwards).
    pub fn pixel(&self, p: [f64; 3]) -> [f64; 2] {
        let [u, v] = self.view.project(p);
        [self.origin[0] + (u - self.right[0]) * self.scale, self.origin[1] + (self.up[1] - v) * self.scale]
    }

    pub fn size(&self) -> [f64; 2] {
        [(self.right[1] - self.right[0]) * self.scale, (self.up[1] - self.up[0]) * self.scale]
    }
}

/// The world box every view is cut from: per axis [lo, hi], m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub lo: [f64; 3],
    pub hi: [f64; 3],
}

impl Bounds {
    /// The box around `points`, widened by `pad` metres on every side.
    pub fn around(points: impl Iterator<Item = [f64; 3]>, pad: f64) -> Option<Self> {
        let mut b: Option<Bounds> = None;
        for p in points.filter(|p| p.iter().all(|v| v.is_finite())) {
            let b = b.get_or_insert(Bounds { lo: p, hi: p });
            for i in 0..3 {
                b.lo[i] = b.lo[i].min(p[i]);
                b.hi[i] = b.hi[i].max(p[i]);
            }
        }
        b.map(|b| Bounds { lo: b.lo.map(|v| v - pad), hi: b.hi.map(|v| v + pad) })
    }

    fn extent(&self, axis: usize) -> f64 {
        self.hi[axis] - self.lo[axis]
    }
}

/// Page layout, pixels.
const LEFT: f64 = 56.0;
const GAP: f64 = 64.0;
const FIG_TITLE_H: f64 = 40.0;
const ROW_TITLE_H: f64 = 40.0;
const TICK_H: f64 = 40.0;
const LEGEND_H: f64 = 34.0;
/// The page width the three views aim at, and the pixels-per-metre range.
const TARGET_W: f64 = 1080.0;
const SCALE_RANGE: (f64, f64) = (120.0, 700.0);

/// The pixels per metre that fit the three views of `bounds` side by side in about
/// [`TARGET_W`] pixels.
pub fn scale_for(bounds: &Bounds) -> f64 {
    let width: f64 = View::ALL.iter().map(|v| bounds.extent(v.axes().0)).sum();
    (TARGET_W / width).clamp(SCALE_RANGE.0, SCALE_RANGE.1)
}

/// The three plots of row `row` (0 first) of a figure of `bounds` at `scale`.
pub fn row_plots(bounds: &Bounds, scale: f64, row: usize) -> [Plot; 3] {
    let row_h = ROW_TITLE_H + row_height(bounds, scale) + TICK_H;
    let top = FIG_TITLE_H + row as f64 * row_h + ROW_TITLE_H;
    let mut left = LEFT;
    View::ALL.map(|view| {
        let (h, v) = view.axes();
        let plot = Plot {
            view,
            origin: [left, top],
            right: [bounds.lo[h], bounds.hi[h]],
            up: [bounds.lo[v], bounds.hi[v]],
            scale,
        };
        left += plot.size()[0] + GAP;
        plot
    })
}

fn row_height(bounds: &Bounds, scale: f64) -> f64 {
    View::ALL.iter().map(|v| bounds.extent(v.axes().1) * scale).fold(0.0, f64::max)
}

fn hex(i: usize) -> String {
    let c = tsl_report::frame::colour(i);
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

fn polyline(svg: &mut String, plot: &Plot, points: &[[f64; 3]], style: &str) {
    let coords: Vec<String> = points
        .iter()
        .map(|p| {
            let [x, y] = plot.pixel(*p);
            format!("{x:.1},{y:.1}")
        })
        .collect();
    let _ = writeln!(svg, "<polyline fill=\"none\" {style} points=\"{}\"/>", coords.join(" "));
}

fn text(svg: &mut String, at: [f64; 2], size: u32, anchor: &str, words: &str) {
    let _ = writeln!(
        svg,
        "<text x=\"{:.1}\" y=\"{:.1}\" font-family=\"sans-serif\" font-size=\"{size}\" text-anchor=\"{anchor}\">{}</text>",
        at[0],
        at[1],
        escape_html(words)
    );
}

/// A tick step of 1, 2 or 5 times a power of ten giving about five ticks over `extent` metres.
fn tick_step(extent: f64) -> f64 {
    let raw = extent / 5.0;
    let power = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * power).find(|s| *s >= raw).unwrap_or(10.0 * power)
}

fn ticks(range: [f64; 2]) -> Vec<f64> {
    let step = tick_step(range[1] - range[0]);
    let first = (range[0] / step).ceil() as i64;
    let last = (range[1] / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// The plot's frame, light grid, tick labels (m) and the view's name.
fn frame(svg: &mut String, plot: &Plot) {
    let [w, h] = plot.size();
    let [x0, y0] = plot.origin;
    let _ = writeln!(
        svg,
        "<rect x=\"{x0:.1}\" y=\"{y0:.1}\" width=\"{w:.1}\" height=\"{h:.1}\" fill=\"none\" stroke=\"#000\" stroke-opacity=\"0.4\"/>"
    );
    let grid = "stroke=\"#000\" stroke-opacity=\"0.1\" stroke-width=\"1\"";
    for u in ticks(plot.right) {
        let x = x0 + (u - plot.right[0]) * plot.scale;
        let _ = writeln!(svg, "<line x1=\"{x:.1}\" y1=\"{y0:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" {grid}/>", y0 + h);
        text(svg, [x, y0 + h + 15.0], 12, "middle", &format!("{u:.2}"));
    }
    for v in ticks(plot.up) {
        let y = y0 + (plot.up[1] - v) * plot.scale;
        let _ = writeln!(svg, "<line x1=\"{x0:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" {grid}/>", x0 + w);
        text(svg, [x0 - 4.0, y + 4.0], 12, "end", &format!("{v:.2}"));
    }
    let (h_axis, v_axis) = plot.view.axes();
    let label = format!("{}: {} right, {} up (m)", plot.view.name(), AXES[h_axis], AXES[v_axis]);
    text(svg, [x0 + w / 2.0, y0 + h + 32.0], 13, "middle", &label);
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// The region in `plot`: its arcs and radial edges from above, the table and the gripper's
/// height (dotted, over the region's extent) from the front and the side.
fn region_backdrop(svg: &mut String, plot: &Plot, region: &TableRegion) {
    let style = "stroke=\"#000\" stroke-opacity=\"0.45\" stroke-width=\"1.2\"";
    let outline = region_outline(region);
    if plot.view == View::Top {
        polyline(svg, plot, &outline, style);
        return;
    }
    let (h, _) = plot.view.axes();
    let (lo, hi) = outline.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[h]), hi.max(p[h])));
    let at = |u: f64, z: f64| {
        let mut p = [0.0; 3];
        p[h] = u;
        p[2] = z;
        p
    };
    polyline(svg, plot, &[at(plot.right[0], region.table_z), at(plot.right[1], region.table_z)], style);
    let dotted = format!("{style} stroke-dasharray=\"2 3\"");
    polyline(svg, plot, &[at(lo, region.z()), at(hi, region.z())], &dotted);
}

/// The closed border of the region at the gripper's height: outer arc, one edge, inner arc back,
/// the other edge.
pub fn region_outline(region: &TableRegion) -> Vec<[f64; 3]> {
    let (a0, a1) = (region.angle_min_deg.to_radians(), region.angle_max_deg.to_radians());
    let n = 48;
    let arc = |r: f64, forward: bool| {
        (0..=n).map(move |k| {
            let t = if forward { k } else { n - k } as f64 / n as f64;
            let a = a0 + (a1 - a0) * t;
            [r * a.cos(), r * a.sin(), region.z()]
        })
    };
    let mut points: Vec<[f64; 3]> = arc(region.outer_radius, true).chain(arc(region.inner_radius, false)).collect();
    points.push(points[0]);
    points
}

fn draw_stick(svg: &mut String, plot: &Plot, stick: &Stick) {
    let c = hex(stick.colour);
    let style = if stick.before {
        format!("stroke=\"{c}\" stroke-opacity=\"0.55\" stroke-width=\"1.8\" stroke-dasharray=\"6 4\"")
    } else {
        format!("stroke=\"{c}\" stroke-width=\"2.6\"")
    };
    polyline(svg, plot, &stick.points, &style);
    let fill = if stick.before { "#FFFFFF".to_string() } else { c.clone() };
    for p in &stick.points {
        let [x, y] = plot.pixel(*p);
        let _ = writeln!(svg, "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"2.5\" fill=\"{fill}\" stroke=\"{c}\"/>");
    }
}

/// The legend strip: a swatch per named colour, then the two line styles.
fn legend(svg: &mut String, top: f64, legend: &[(usize, String)], after: &str) {
    let mut x = LEFT;
    let y = top + LEGEND_H / 2.0;
    let entries = legend.iter().map(|(c, name)| (format!("stroke=\"{}\" stroke-width=\"3\"", hex(*c)), name.clone()));
    let styles = [
        ("stroke=\"#555\" stroke-width=\"1.8\" stroke-dasharray=\"6 4\"".to_string(), "start (step 0)".to_string()),
        ("stroke=\"#555\" stroke-width=\"2.6\"".to_string(), after.to_string()),
    ];
    for (style, name) in entries.chain(styles) {
        let _ = writeln!(svg, "<line x1=\"{x:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" {style}/>", x + 28.0);
        text(svg, [x + 34.0, y + 5.0], 14, "start", &name);
        x += 34.0 + 8.0 * name.len() as f64 + 24.0;
    }
}

/// The world box of a figure of `rows` (every arm, path and the region, 5 cm around) and its
/// pixels per metre; `None` without rows.
pub fn layout(rows: &[ViewRow], region: &TableRegion) -> Option<(Bounds, f64)> {
    if rows.is_empty() {
        return None;
    }
    let points = rows.iter().flat_map(|r| {
        r.sticks.iter().flat_map(|s| s.points.iter().copied()).chain(r.paths.iter().flat_map(|p| p.0.iter().copied()))
    });
    let table = region_outline(region).into_iter().map(|p| [p[0], p[1], region.table_z]);
    let bounds = Bounds::around(points.chain(region_outline(region)).chain(table), 0.05)?;
    Some((bounds, scale_for(&bounds)))
}

/// The figure: `rows` in three views each, the region drawn behind them, and a legend naming the
/// colours and calling the solid pose `after`. `None` when there is nothing to draw.
pub fn views_svg(
    title: &str,
    rows: &[ViewRow],
    region: &TableRegion,
    names: &[(usize, String)],
    after: &str,
) -> Option<String> {
    let (bounds, scale) = layout(rows, region)?;
    let last = row_plots(&bounds, scale, rows.len() - 1)[2];
    let width = (last.origin[0] + last.size()[0] + 20.0).max(640.0);
    let legend_top = last.origin[1] + row_height(&bounds, scale) + TICK_H;
    let height = legend_top + LEGEND_H + 6.0;
    let mut svg = format!(
        "<svg width=\"{width:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {width:.0} {height:.0}\" xmlns=\"http://www.w3.org/2000/svg\">\n<rect width=\"100%\" height=\"100%\" fill=\"#FFFFFF\"/>\n"
    );
    text(&mut svg, [width / 2.0, 27.0], 20, "middle", title);
    for (i, row) in rows.iter().enumerate() {
        let plots = row_plots(&bounds, scale, i);
        text(&mut svg, [LEFT, plots[0].origin[1] - 12.0], 15, "start", &row.title);
        for plot in &plots {
            frame(&mut svg, plot);
            region_backdrop(&mut svg, plot, region);
            for (path, c) in &row.paths {
                polyline(
                    &mut svg,
                    plot,
                    path,
                    &format!("stroke=\"{}\" stroke-opacity=\"0.6\" stroke-width=\"1\"", hex(*c)),
                );
            }
            // Start poses first, so that the end poses lie on top.
            for stick in row.sticks.iter().filter(|s| s.before).chain(row.sticks.iter().filter(|s| !s.before)) {
                draw_stick(&mut svg, plot, stick);
            }
        }
    }
    legend(&mut svg, legend_top, names, after);
    svg.push_str("</svg>\n");
    Some(svg)
}
