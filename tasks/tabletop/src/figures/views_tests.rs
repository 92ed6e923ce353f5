//! The three views: where a known point lands in each, one scale on every axis, and the arms'
//! polylines of a real pose in the written SVG.

use std::path::Path;

use tsl_pipeline::settings::Loaded;

use super::views::{Bounds, Stick, View, ViewRow, layout, row_plots, views_svg};
use crate::config::{Arms, Config};
use crate::region::TableRegion;

fn region() -> TableRegion {
    TableRegion::shipped()
}

/// The pixel points of the `k`-th polyline drawn with `stroke`.
fn polyline(svg: &str, stroke: &str, k: usize) -> Vec<[f64; 2]> {
    let tag = svg.split("<polyline").skip(1).filter(|t| t.split('>').next().unwrap().contains(stroke)).nth(k).unwrap();
    let points = tag.split("points=\"").nth(1).unwrap().split('"').next().unwrap();
    points
        .split_whitespace()
        .map(|p| p.split_once(',').unwrap())
        .map(|(x, y)| [x.parse().unwrap(), y.parse().unwrap()])
        .collect()
}

#[test]
fn a_known_point_lands_where_each_view_puts_it_at_one_scale() {
    let bounds = Bounds { lo: [-0.1, -0.5, 0.0], hi: [0.9, 0.5, 1.2] };
    let [top, front, side] = row_plots(&bounds, 300.0, 0);
    assert_eq!((top.view, front.view, side.view), (View::Top, View::Front, View::Side));
    let p = [0.4, 0.2, 0.7];
    // Top: x right from the box's x0, y up from its y1 (SVG y grows downwards); z plays no part.
    let [x, y] = top.pixel(p);
    assert!((x - (top.origin[0] + 0.5 * 300.0)).abs() < 1e-9 && (y - (top.origin[1] + 0.3 * 300.0)).abs() < 1e-9);
    assert_eq!(top.pixel([0.4, 0.2, -3.0]), [x, y]);
    // Front: the same x offset as the top view, z up; side: y right, z up.
    let [fx, fy] = front.pixel(p);
    assert!((fx - front.origin[0] - (x - top.origin[0])).abs() < 1e-9);
    assert!((fy - (front.origin[1] + 0.5 * 300.0)).abs() < 1e-9);
    let [sx, sy] = side.pixel(p);
    assert!((sx - (side.origin[0] + 0.7 * 300.0)).abs() < 1e-9 && (sy - fy).abs() < 1e-9);
    // Equal metres per pixel on both axes of every view, and the views side by side.
    for plot in [top, front, side] {
        let [w, h] = plot.size();
        let (a, b) = plot.view.axes();
        assert!((w / (bounds.hi[a] - bounds.lo[a]) - 300.0).abs() < 1e-9);
        assert!((h / (bounds.hi[b] - bounds.lo[b]) - 300.0).abs() < 1e-9);
    }
    assert!(front.origin[0] > top.origin[0] + top.size()[0] && side.origin[0] > front.origin[0] + front.size()[0]);
    // The next row lies below the tallest view of this one.
    let below = row_plots(&bounds, 300.0, 1)[0];
    assert!(below.origin[1] > top.origin[1] + 1.2 * 300.0 && below.origin[0] == top.origin[0]);
}

#[test]
fn the_written_views_draw_a_real_arm_through_its_joints_to_its_tool() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/tabletop-small.toml");
    let config: Loaded<Config> = Loaded::load(&path).unwrap();
    let arms = Arms::load(&config.config, &path).unwrap();
    let panda = &arms.teacher;
    let points = crate::figures::stick_points(panda, &panda.ready).unwrap();
    assert_eq!(points.len(), 8, "seven joint origins and the tool point");
    assert_eq!(*points.last().unwrap(), panda.pose(&panda.ready).position);
    let moved: Vec<f64> = panda.ready.iter().enumerate().map(|(j, q)| if j == 0 { q + 0.5 } else { *q }).collect();
    let after = crate::figures::stick_points(panda, &moved).unwrap();
    let row = ViewRow {
        title: "example 1".into(),
        sticks: vec![
            Stick { points: points.clone(), colour: 0, before: true },
            Stick { points: after, colour: 0, before: false },
        ],
        paths: vec![],
    };
    let rows = [row];
    let region = region();
    let svg = views_svg("Panda", &rows, &region, &[(0, "teacher panda".into())], "after 1 action").unwrap();
    let (bounds, scale) = layout(&rows, &region).unwrap();
    let plots = row_plots(&bounds, scale, 0);
    // The dashed start pose, once per view in order: its pixels are the views' projections.
    for (k, plot) in plots.iter().enumerate() {
        let drawn = polyline(&svg, "stroke-dasharray=\"6 4\"", k);
        assert_eq!(drawn.len(), points.len());
        for (d, p) in drawn.iter().zip(&points) {
            let want = plot.pixel(*p);
            assert!(
                (d[0] - want[0]).abs() < 0.06 && (d[1] - want[1]).abs() < 0.06,
                "{:?}: {d:?} vs {want:?}",
                plot.view
            );
        }
    }
    // The Panda's ready tool point is in front of its base (x > 0) and above the table.
    let tool = plots[0].pixel(*points.last().unwrap());
    assert!(tool[0] > plots[0].pixel([0.0; 3])[0]);
    assert!(plots[1].pixel(*points.last().unwrap())[1] < plots[1].pixel([0.0; 3])[1]);
    for word in ["top (x-y)", "front (x-z)", "side (y-z)", "teacher panda", "after 1 action", "example 1"] {
        assert!(svg.contains(word), "{word:?} missing");
    }
    assert!(views_svg("none", &[], &region, &[], "").is_none());
    tsl_report::frame::testing::save_example("tabletop_views.svg", &svg);
}
