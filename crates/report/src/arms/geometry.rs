//! World-space checks and clipping of the arm drawings.

use super::{Arc, ArmPanel};
use crate::error::ReportError;

/// Rejects inputs that cannot be drawn: no panels, no columns, an empty or non-finite window,
/// an arm without joints, non-finite points.
pub(super) fn validate(
    what: &str,
    panels: &[ArmPanel],
    cols: usize,
    w: [f64; 4],
    arcs: &[Arc],
) -> Result<(), ReportError> {
    if panels.is_empty() {
        return Err(ReportError::Empty(format!("{what}: no panels")));
    }
    if cols == 0 {
        return Err(ReportError::Invalid(format!("{what}: zero columns")));
    }
    if !w.iter().all(|v| v.is_finite()) || w[1] <= w[0] || w[3] <= w[2] {
        return Err(ReportError::Invalid(format!("{what}: window {w:?}")));
    }
    let finite = |p: &[f64; 2]| p[0].is_finite() && p[1].is_finite();
    for panel in panels {
        for arm in &panel.arms {
            if arm.joints.is_empty() {
                return Err(ReportError::Empty(format!("{what}: an arm in '{}' has no joints", panel.title)));
            }
            if !arm.joints.iter().all(finite) {
                return Err(ReportError::Invalid(format!("{what}: non-finite joint in '{}'", panel.title)));
            }
        }
        if !panel.paths.iter().all(|(p, _)| p.iter().all(finite)) {
            return Err(ReportError::Invalid(format!("{what}: non-finite path point in '{}'", panel.title)));
        }
    }
    let arc_ok = |a: &Arc| finite(&a.centre) && a.radius.is_finite() && a.from.is_finite() && a.to.is_finite();
    if !arcs.iter().all(arc_ok) {
        return Err(ReportError::Invalid(format!("{what}: non-finite arc")));
    }
    Ok(())
}

/// The parameter interval [t0, t1] of the segment a→b inside the window (Liang–Barsky).
fn clip_segment(a: (f64, f64), b: (f64, f64), w: [f64; 4]) -> Option<(f64, f64)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [(-dx, a.0 - w[0]), (dx, w[1] - a.0), (-dy, a.1 - w[2]), (dy, w[3] - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else if p < 0.0 {
            t0 = t0.max(q / p);
        } else {
            t1 = t1.min(q / p);
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// The pieces of a polyline that lie inside the window `[x0, x1, y0, y1]`.
pub fn clip_polyline(points: &[(f64, f64)], w: [f64; 4]) -> Vec<Vec<(f64, f64)>> {
    let lerp = |a: (f64, f64), b: (f64, f64), t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
    let (mut pieces, mut piece) = (Vec::new(), Vec::new());
    for seg in points.windows(2) {
        let (a, b) = (seg[0], seg[1]);
        let Some((t0, t1)) = clip_segment(a, b, w) else {
            continue;
        };
        if t0 > 0.0 || piece.is_empty() {
            if piece.len() > 1 {
                pieces.push(std::mem::take(&mut piece));
            }
            piece = vec![lerp(a, b, t0)];
        }
        piece.push(lerp(a, b, t1));
        if t1 < 1.0 {
            pieces.push(std::mem::take(&mut piece));
        }
    }
    if piece.len() > 1 {
        pieces.push(piece);
    }
    pieces
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polylines_are_clipped_to_the_window() {
        let w = [0.0, 1.0, 0.0, 1.0];
        let inside = vec![(0.1, 0.1), (0.5, 0.5), (0.9, 0.2)];
        assert_eq!(clip_polyline(&inside, w), vec![inside.clone()]);
        // Out, in, out and back in: two pieces cut at the border.
        let zigzag = [(-1.0, 0.5), (0.5, 0.5), (2.0, 0.5), (0.5, 0.8)];
        let pieces = clip_polyline(&zigzag, w);
        let expected = [vec![(0.0, 0.5), (0.5, 0.5), (1.0, 0.5)], vec![(1.0, 0.7), (0.5, 0.8)]];
        assert_eq!(pieces.len(), 2, "{pieces:?}");
        for (piece, want) in pieces.iter().zip(&expected) {
            assert_eq!(piece.len(), want.len(), "{pieces:?}");
            let close = piece.iter().zip(want).all(|(p, q)| (p.0 - q.0).abs() < 1e-12 && (p.1 - q.1).abs() < 1e-12);
            assert!(close, "{pieces:?}");
        }
        assert!(clip_polyline(&[(2.0, 2.0), (3.0, 2.0)], w).is_empty());
    }
}
