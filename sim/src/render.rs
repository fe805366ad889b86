//! PNG snapshots (plotters, bitmap backend, no window): a **front** view
//! (looking from the robot along +y: x right, z up) and a **top** view
//! (looking down: x right, y up = away from the robot) side by side, same
//! scale. Every cuboid is drawn as the convex hull of its projected corners,
//! far ones first, filled with the part's colour; found joints are marked
//! (hinge axis: a dot when seen end-on, else a line; slide: a double arrow)
//! and the current action is an arrow (push) or a curved arrow (twist).
//! Files are written atomically (temporary file in the same directory, then rename).

use std::path::Path;

use nalgebra::{Point3, Vector3};
use plotters::prelude::*;

use crate::error::SimError;
use crate::geometry::{Actuation, GeometrySnapshot};
use crate::world::{Action, Colour, ConnId, JointKind, Role, World, WorldKind};

/// The action to draw.
#[derive(Clone, Debug, PartialEq)]
pub struct ActionArrow {
    /// Caption, e.g. `pushForward(13)`.
    pub label: String,
    /// Hand motion (from [`crate::geometry::actuation`] or a physics record).
    pub actuation: Actuation,
}

impl ActionArrow {
    /// Arrow for `action` with the given hand motion; the label uses object names.
    pub fn new(world: &World, action: &Action, actuation: Actuation) -> Self {
        let label = match world.action_literal(action) {
            Ok((n, args)) => format!("{n}({})", args.join(" ")),
            Err(_) => format!("{action:?}"),
        };
        Self { label, actuation }
    }
}

const W: u32 = 1200;
const H: u32 = 620;
const TITLE_H: i32 = 70;
const MARGIN: f64 = 30.0;

/// View projection: world point → (horizontal, vertical, depth) in metres;
/// depth grows towards the viewer.
#[derive(Clone, Copy)]
enum View {
    Front,
    Top,
}

impl View {
    fn project(self, p: &Point3<f64>) -> (f64, f64, f64) {
        match self {
            View::Front => (p.x, p.z, -p.y),
            View::Top => (p.x, p.y, p.z),
        }
    }

    fn along_view(self, v: &Vector3<f64>) -> f64 {
        match self {
            View::Front => v.y.abs(),
            View::Top => v.z.abs(),
        }
    }
}

/// Pixel mapping of one panel.
#[derive(Clone, Copy)]
struct Panel {
    view: View,
    x0: i32,
    y0: i32,
    w: i32,
    h: i32,
    scale: f64,
    cx: f64,
    cy: f64,
}

impl Panel {
    fn px(&self, p: &Point3<f64>) -> (i32, i32) {
        let (u, v, _) = self.view.project(p);
        (
            self.x0 + self.w / 2 + ((u - self.cx) * self.scale).round() as i32,
            self.y0 + self.h / 2 - ((v - self.cy) * self.scale).round() as i32,
        )
    }
}

fn colour_rgb(c: Option<Colour>, role: Role) -> RGBColor {
    match (c, role) {
        (Some(Colour::Yellow), _) => RGBColor(235, 200, 40),
        (Some(Colour::Red), _) => RGBColor(205, 45, 40),
        (Some(Colour::White), _) => RGBColor(248, 248, 244),
        (Some(Colour::Black), _) => RGBColor(45, 45, 50),
        (Some(Colour::Blue), _) => RGBColor(45, 90, 205),
        (Some(Colour::Green), _) => RGBColor(45, 160, 75),
        (None, Role::Frame) => RGBColor(205, 170, 120),
        (None, Role::Key) => RGBColor(215, 175, 40),
        (None, _) => RGBColor(150, 150, 155),
    }
}

/// Convex hull (monotone chain) of pixel points.
fn hull(mut pts: Vec<(i32, i32)>) -> Vec<(i32, i32)> {
    pts.sort_unstable();
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: (i32, i32), a: (i32, i32), b: (i32, i32)| -> i64 {
        i64::from(a.0 - o.0) * i64::from(b.1 - o.1) - i64::from(a.1 - o.1) * i64::from(b.0 - o.0)
    };
    let mut lower: Vec<(i32, i32)> = Vec::new();
    for &p in &pts {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], p) <= 0 {
            lower.pop();
        }
        lower.push(p);
    }
    let mut upper: Vec<(i32, i32)> = Vec::new();
    for &p in pts.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], p) <= 0 {
            upper.pop();
        }
        upper.push(p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

struct Cuboid {
    corners: Vec<Point3<f64>>,
    fill: RGBColor,
}

fn cuboids(snap: &GeometrySnapshot) -> Vec<Cuboid> {
    let mut out = Vec::new();
    if let Some((pose, h)) = &snap.table {
        out.push(Cuboid {
            corners: corners(pose, h),
            fill: RGBColor(222, 222, 222),
        });
    }
    for p in &snap.parts {
        for b in &p.boxes {
            out.push(Cuboid {
                corners: corners(&(p.pose * b.offset), &b.half_extents),
                fill: colour_rgb(p.colour, p.role),
            });
        }
    }
    out
}

fn corners(pose: &nalgebra::Isometry3<f64>, h: &Vector3<f64>) -> Vec<Point3<f64>> {
    let mut v = Vec::with_capacity(8);
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                v.push(pose.transform_point(&Point3::new(sx * h.x, sy * h.y, sz * h.z)));
            }
        }
    }
    v
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn err<E: std::fmt::Display>(e: E) -> SimError {
    SimError::Render(e.to_string())
}

fn arrow(
    area: &Area,
    a: (i32, i32),
    b: (i32, i32),
    style: ShapeStyle,
    head: f64,
) -> Result<(), SimError> {
    area.draw(&PathElement::new(vec![a, b], style))
        .map_err(err)?;
    let (dx, dy) = (f64::from(b.0 - a.0), f64::from(b.1 - a.1));
    let len = (dx * dx + dy * dy).sqrt();
    if len < 1.0 {
        return Ok(());
    }
    let (ux, uy) = (dx / len, dy / len);
    let wing = |s: f64| {
        (
            b.0 - (head * (ux * 0.9 - s * uy * 0.5)).round() as i32,
            b.1 - (head * (uy * 0.9 + s * ux * 0.5)).round() as i32,
        )
    };
    area.draw(&Polygon::new(
        vec![b, wing(1.0), wing(-1.0)],
        style.color.filled(),
    ))
    .map_err(err)?;
    Ok(())
}

fn draw_panel(
    area: &Area,
    panel: &Panel,
    snap: &GeometrySnapshot,
    found: &[ConnId],
    action: Option<&ActionArrow>,
) -> Result<(), SimError> {
    let label = match panel.view {
        View::Front => "front view (from the robot): x right, z up",
        View::Top => "top view: x right, y away from the robot",
    };
    area.draw(&Rectangle::new(
        [
            (panel.x0, panel.y0),
            (panel.x0 + panel.w, panel.y0 + panel.h),
        ],
        RGBColor(120, 120, 120).stroke_width(1),
    ))
    .map_err(err)?;
    area.draw(&Text::new(
        label,
        (panel.x0 + 8, panel.y0 + 6),
        ("sans-serif", 16).into_font().color(&RGBColor(60, 60, 60)),
    ))
    .map_err(err)?;
    // Painter's algorithm: far cuboids first.
    let mut cs = cuboids(snap);
    cs.sort_by(|a, b| {
        let da = a
            .corners
            .iter()
            .map(|p| panel.view.project(p).2)
            .sum::<f64>();
        let db = b
            .corners
            .iter()
            .map(|p| panel.view.project(p).2)
            .sum::<f64>();
        da.total_cmp(&db)
    });
    for c in &cs {
        let poly = hull(c.corners.iter().map(|p| panel.px(p)).collect());
        if poly.len() < 3 {
            continue;
        }
        area.draw(&Polygon::new(poly.clone(), c.fill.filled()))
            .map_err(err)?;
        let mut outline = poly.clone();
        outline.push(poly[0]);
        area.draw(&PathElement::new(outline, BLACK.stroke_width(1)))
            .map_err(err)?;
    }
    // Found joints.
    let rev = RGBColor(200, 0, 200);
    let pri = RGBColor(0, 150, 200);
    for j in snap.joints.iter().filter(|j| found.contains(&j.conn)) {
        let a = panel.px(&j.anchor);
        let (colour, name) = match j.kind {
            JointKind::Prismatic => (pri, "P"),
            _ => (rev, "R"),
        };
        let end_on = panel.view.along_view(&j.axis) > 0.9;
        match j.kind {
            JointKind::Revolute | JointKind::Rigid => {
                if end_on {
                    area.draw(&Circle::new(a, 7, colour.filled()))
                        .map_err(err)?;
                    area.draw(&Circle::new(a, 10, colour.stroke_width(2)))
                        .map_err(err)?;
                } else {
                    let p = panel.px(&(j.anchor + j.axis * 0.12));
                    let q = panel.px(&(j.anchor - j.axis * 0.12));
                    area.draw(&PathElement::new(vec![q, p], colour.stroke_width(4)))
                        .map_err(err)?;
                    area.draw(&Circle::new(a, 5, colour.filled()))
                        .map_err(err)?;
                }
            }
            JointKind::Prismatic => {
                if end_on {
                    area.draw(&Circle::new(a, 8, colour.stroke_width(3)))
                        .map_err(err)?;
                    area.draw(&Circle::new(a, 3, colour.filled()))
                        .map_err(err)?;
                } else {
                    let p = panel.px(&(j.anchor + j.axis * 0.09));
                    let q = panel.px(&(j.anchor - j.axis * 0.09));
                    let st = colour.stroke_width(3);
                    arrow(area, a, p, st, 12.0)?;
                    arrow(area, a, q, st, 12.0)?;
                }
            }
        }
        area.draw(&Text::new(
            name,
            (a.0 + 10, a.1 - 24),
            ("sans-serif", 18).into_font().color(&colour),
        ))
        .map_err(err)?;
    }
    // The action.
    if let Some(act) = action {
        let green = RGBColor(0, 170, 60);
        let st = green.stroke_width(4);
        match act.actuation {
            Actuation::Push { point, dir } => {
                let from = panel.px(&point);
                let to = panel.px(&(point + dir * 0.15));
                if (from.0 - to.0).abs() + (from.1 - to.1).abs() < 6 {
                    // Seen end-on: a circled dot (towards) or cross (away).
                    area.draw(&Circle::new(from, 9, st)).map_err(err)?;
                    area.draw(&Circle::new(from, 3, green.filled()))
                        .map_err(err)?;
                } else {
                    arrow(area, from, to, st, 16.0)?;
                }
            }
            Actuation::Twist { point, axis } => {
                let c = panel.px(&point);
                // Sense as seen in this view: + = counter-clockwise on screen.
                let toward = match panel.view {
                    View::Front => -axis.y,
                    View::Top => axis.z,
                };
                let r = 26.0;
                let sign = if toward >= 0.0 { 1.0 } else { -1.0 };
                let pts: Vec<(i32, i32)> = (0..=20)
                    .map(|i| {
                        let t = 0.3 + sign * f64::from(i) * 0.22;
                        (
                            c.0 + (r * t.cos()).round() as i32,
                            c.1 - (r * t.sin()).round() as i32,
                        )
                    })
                    .collect();
                let n = pts.len();
                area.draw(&PathElement::new(pts[..n - 1].to_vec(), st))
                    .map_err(err)?;
                arrow(area, pts[n - 3], pts[n - 1], st, 14.0)?;
            }
        }
    }
    Ok(())
}

/// Draws `snap` (front and top view) to a PNG at `path`, marking the joints in
/// `found` and the action being applied; `caption` goes in the title.
pub fn snapshot_png(
    path: &Path,
    snap: &GeometrySnapshot,
    found: &[ConnId],
    action: Option<&ActionArrow>,
    caption: &str,
) -> Result<(), SimError> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
    let file = path
        .file_name()
        .and_then(|f| f.to_str())
        .ok_or_else(|| SimError::Render(format!("bad output path {}", path.display())))?;
    let tmp_name = format!(".{file}.{}.tmp.png", std::process::id());
    let tmp = match dir {
        Some(d) => d.join(tmp_name),
        None => Path::new(&tmp_name).to_path_buf(),
    };
    let result = draw(&tmp, snap, found, action, caption);
    match result {
        Ok(()) => std::fs::rename(&tmp, path).map_err(SimError::from),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

fn draw(
    tmp: &Path,
    snap: &GeometrySnapshot,
    found: &[ConnId],
    action: Option<&ActionArrow>,
    caption: &str,
) -> Result<(), SimError> {
    let root = BitMapBackend::new(tmp, (W, H)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let world = match snap.kind {
        WorldKind::Chain => format!("kinematic chain, {} boxes", snap.parts.len()),
        WorldKind::Furniture => format!(
            "cupboard, {} element(s)",
            snap.parts.iter().filter(|p| p.role == Role::Plane).count()
        ),
    };
    root.draw(&Text::new(
        format!("{world} — {caption}"),
        (14, 10),
        ("sans-serif", 22).into_font(),
    ))
    .map_err(err)?;
    let mut sub = String::from("found: ");
    if found.is_empty() {
        sub.push_str("none");
    }
    for (i, j) in snap
        .joints
        .iter()
        .filter(|j| found.contains(&j.conn))
        .enumerate()
    {
        if i > 0 {
            sub.push_str(", ");
        }
        sub.push_str(&format!("{}({} {})", j.kind.name(), j.names.0, j.names.1));
    }
    if let Some(a) = action {
        sub.push_str(&format!("    action: {}", a.label));
    }
    root.draw(&Text::new(
        sub,
        (14, 40),
        ("sans-serif", 17).into_font().color(&RGBColor(70, 70, 70)),
    ))
    .map_err(err)?;

    // Common scale from the bounding boxes in both views.
    let all: Vec<Point3<f64>> = cuboids(snap).into_iter().flat_map(|c| c.corners).collect();
    let bounds = |v: View| {
        let mut b = [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for p in &all {
            let (u, w, _) = v.project(p);
            b = [b[0].min(u), b[1].max(u), b[2].min(w), b[3].max(w)];
        }
        b
    };
    let pw = (W as i32 - 30) / 2;
    let ph = H as i32 - TITLE_H - 12;
    let (bf, bt) = (bounds(View::Front), bounds(View::Top));
    let span = |b: [f64; 4]| ((b[1] - b[0]).max(1e-3), (b[3] - b[2]).max(1e-3));
    let (fw, fh) = span(bf);
    let (tw, th) = span(bt);
    let usable_w = f64::from(pw) - 2.0 * MARGIN;
    let usable_h = f64::from(ph) - 2.0 * MARGIN - 20.0;
    let scale = (usable_w / fw.max(tw)).min(usable_h / fh.max(th));
    let mk = |view: View, x0: i32, b: [f64; 4]| Panel {
        view,
        x0,
        y0: TITLE_H,
        w: pw,
        h: ph,
        scale,
        cx: (b[0] + b[1]) / 2.0,
        cy: (b[2] + b[3]) / 2.0 - 10.0 / scale,
    };
    let front = mk(View::Front, 10, bf);
    let top = mk(View::Top, 20 + pw, bt);
    draw_panel(&root, &front, snap, found, action)?;
    draw_panel(&root, &top, snap, found, action)?;
    // Scale bar: 10 cm.
    let bar = (0.1 * scale).round() as i32;
    let (bx, by) = (front.x0 + 14, front.y0 + front.h - 16);
    root.draw(&PathElement::new(
        vec![(bx, by), (bx + bar, by)],
        BLACK.stroke_width(3),
    ))
    .map_err(err)?;
    root.draw(&Text::new(
        "10 cm",
        (bx + bar + 6, by - 9),
        ("sans-serif", 15).into_font(),
    ))
    .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::hull;

    #[test]
    fn hull_of_square_with_inner_point() {
        let h = hull(vec![(0, 0), (10, 0), (10, 10), (0, 10), (5, 5), (0, 0)]);
        assert_eq!(h.len(), 4);
        assert!(!h.contains(&(5, 5)));
    }
}
