//! The legend strip under an arm grid: one entry per palette colour, then the pose styles.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::{ReportError, draw_err};
use crate::frame::{Area, colour};

/// Height of one row of legend entries, pixels.
pub(super) const LEGEND_ROW_H: u32 = 26;
const LEGEND_FONT: f64 = 15.0;

/// A legend entry: palette index (None: grey), faded style, name.
pub(super) type Entry = (Option<usize>, bool, String);

/// Legend entries: (colour, faded, name); the palette entries, then the pose styles in grey.
pub(super) fn legend_entries(legend: &[(usize, String)]) -> Vec<Entry> {
    let mut entries: Vec<_> = legend.iter().map(|(c, name)| (Some(*c), false, name.clone())).collect();
    entries.push((None, true, "start pose".into()));
    entries.push((None, false, "end pose".into()));
    entries
}

/// Width of a legend entry: a 28 px sample line, a gap and the text (about 0.6 em a glyph).
fn entry_width(name: &str) -> u32 {
    let em = LEGEND_FONT / 1.24;
    (28.0 + 8.0 + 0.6 * em * name.chars().count() as f64 + 22.0).ceil() as u32
}

/// (x, row) of each legend entry, wrapping rows at `width`.
pub(super) fn layout_legend(entries: &[Entry], width: u32) -> Vec<(u32, usize)> {
    let (mut x, mut row) = (16, 0);
    entries
        .iter()
        .map(|e| {
            let w = entry_width(&e.2);
            if x > 16 && x + w > width {
                (x, row) = (16, row + 1);
            }
            x += w;
            (x - w, row)
        })
        .collect()
}

pub(super) fn draw_legend_strip(area: &Area, entries: &[Entry], width: u32, what: &str) -> Result<(), ReportError> {
    for (entry, (x, row)) in entries.iter().zip(layout_legend(entries, width)) {
        let (x, y) = (x as i32, (row as u32 * LEGEND_ROW_H + LEGEND_ROW_H / 2) as i32);
        let c = entry.0.map_or(RGBColor(90, 90, 90), colour);
        let (line, w) = if entry.1 { (c.mix(0.4), 2) } else { (c.to_rgba(), 3) };
        area.draw(&PathElement::new([(x, y), (x + 28, y)], line.stroke_width(w))).map_err(draw_err(what))?;
        let font = ("sans-serif", LEGEND_FONT).into_font().color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(entry.2.clone(), (x + 36, y), font)).map_err(draw_err(what))?;
    }
    Ok(())
}
