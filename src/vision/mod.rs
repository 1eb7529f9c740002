//! Vision (paper §4.2): from a camera image to the knot graph.
//!
//! `trace` thresholds the image on its colour distance from the background, finds the rope
//! where it leaves the image border, tracks the midline by the paper's parallel edge tracking
//! to the free end (passing crossings by following the crossing blob to the continuation),
//! maps the midline to the table through the calibration, builds the knot graph with
//! `KnotGraph::from_centerline_with`, deciding over/under at each crossing from the depth image
//! when there is one and from the intensity image otherwise, and attaches each segment's pixel
//! contour. Nothing here panics on bad input; every failure is a `VisionError`.

pub mod bench;
pub mod bends;
pub mod border;
pub mod calibration;
pub mod lifts;
pub mod metrics;
pub mod over_under;
pub mod overlay;
pub mod threshold;
pub mod tracker;
mod weave;

pub use calibration::{Calibration, CalibrationError, PointPair};
pub use over_under::DepthMap;
pub use threshold::Channel;

use crate::geometry::{P2, P3, V2, top};
use crate::knot::{GraphError, KnotGraph, RawCrossing};
use image::RgbImage;
use std::time::Instant;
use tracker::{Stop, Tracker};

/// A traced rope: the knot graph (table frame, with every segment's pixel contour attached),
/// the midline in pixels from the standing end (on the border) to the free end, and notes.
#[derive(Clone, Debug)]
pub struct Traced {
    pub graph: KnotGraph,
    /// The midline in pixels, standing end first.
    pub pixel_path: Vec<P2>,
    /// Median rope width in pixels.
    pub width_px: f64,
    /// The threshold on the colour-distance channel.
    pub threshold: f32,
    /// How over/under was decided: `"depth"` or `"intensity"`.
    pub over_under_source: &'static str,
    /// Things the caller should know (other blobs ignored, rope leaving the image again, …).
    pub warnings: Vec<String>,
    /// Wall-clock time of `trace`, milliseconds.
    pub ms: f64,
    /// The image was traced on `bin`×`bin`-binned pixels (1: at full resolution); the
    /// midline and width above are in image pixels either way.
    pub bin: usize,
}

/// Why an image could not be traced.
#[derive(Clone, Debug, thiserror::Error)]
pub enum VisionError {
    #[error("cannot read image {path}: {reason}")]
    Unreadable { path: String, reason: String },
    #[error("no rope in the image: no pixel stands out from the background colour {background:?}")]
    NoRope { background: [u8; 3] },
    #[error(
        "the rope does not reach the image border, so its standing end cannot be found \
         (paper §4.2 assumes it trails out of view); largest rope blob near pixel ({u}, {v})"
    )]
    NoBorderStart { u: f64, v: f64 },
    #[error(
        "the rope meets the image border near pixel ({u:.0}, {v:.0}), but no track could be \
         started there (no rope cross-section a pixel or two in, or the track from it ended at \
         once); move the rope so that it leaves the image more squarely, or give it more \
         contrast with the table"
    )]
    NoTrackFromBorder { u: f64, v: f64 },
    #[error("the depth image is {got_w}×{got_h} but the camera image is {want_w}×{want_h}")]
    DepthSize {
        got_w: usize,
        got_h: usize,
        want_w: usize,
        want_h: usize,
    },
    #[error(
        "tracking lost at pixel ({u:.1}, {v:.1}): the rope's continuation could not be told \
         apart; the partial graph up to there is attached"
    )]
    TrackingLost {
        u: f64,
        v: f64,
        partial: Option<Box<Traced>>,
    },
    #[error(
        "tracking came back at pixel ({u:.1}, {v:.1}) onto rope it had already traced, in the \
         same direction (a wrong turn at a crossing before there); the partial graph up to \
         there is attached"
    )]
    Retraced {
        u: f64,
        v: f64,
        partial: Option<Box<Traced>>,
    },
    #[error(
        "the traced midline crosses itself more than {limit} times (the {limit}th crossing \
         near pixel ({u:.0}, {v:.0})): no rope on the table does that, so the trace is refused \
         (a tangle, a second rope, or rope pressed into a blob)"
    )]
    TooManyCrossings { limit: usize, u: f64, v: f64 },
    #[error("the traced midline gave no knot graph: {0}")]
    Graph(#[from] GraphError),
}

/// The most crossings a trace may have before it is refused as implausible. The paper's knots
/// have at most 8; the rendered benchmark has up to 10.
pub const MAX_CROSSINGS: usize = 24;

/// A rope is traced on `bin`×`bin`-binned pixels, `bin` up to 3, when it is still this wide
/// (px) binned ([`threshold::Coarse::width_estimate`] says how wide it is). The rendered
/// benchmark's ropes are 3.5–8.5 px (estimated at most 8.6), so they are traced at full
/// resolution; the real photos' are 10–16 px (estimated 10.4–15.8), traced 2×2 or 3×3.
pub const BINNED_WIDTH_PX: f64 = 5.0;
/// The sharpest bend over two rope widths either side that a finished track may make
/// (degrees; see `bends`).
const SHARPEST_BEND_DEG: f64 = 65.0;

/// Options of [`trace_with`].
#[derive(Clone, Debug, Default)]
pub struct TraceOptions {
    /// Where the standing end leaves the image (pixel), when the caller knows it (the cell
    /// knows where the rope is held off the table). The rope may touch the image border
    /// elsewhere too, and its free end may run out of view: the border run nearest this point
    /// is traced first, and a run farther than `standing_radius_px` is used only when the
    /// near ones give no track.
    pub standing_hint: Option<P2>,
    /// How far from the hint a border run may be to count as the standing end (px);
    /// 0 means 60 px.
    pub standing_radius_px: f64,
}

/// Reads an image file as RGB.
pub fn load_image(path: &std::path::Path) -> Result<RgbImage, VisionError> {
    image::open(path)
        .map(|i| i.to_rgb8())
        .map_err(|e| VisionError::Unreadable {
            path: path.display().to_string(),
            reason: e.to_string(),
        })
}

/// Reads a depth image (8- or 16-bit grey PNG, smaller = nearer) as a depth map.
pub fn load_depth(path: &std::path::Path) -> Result<DepthMap, VisionError> {
    let img = image::open(path).map_err(|e| VisionError::Unreadable {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    let g = img.to_luma32f();
    Ok(DepthMap {
        width: g.width() as usize,
        height: g.height() as usize,
        data: g.into_raw(),
    })
}

/// Traces the rope in `image` (module docs). `depth`, when given, decides over/under.
pub fn trace(
    image: &RgbImage,
    depth: Option<&DepthMap>,
    calib: &Calibration,
) -> Result<Traced, VisionError> {
    trace_with(image, depth, calib, &TraceOptions::default())
}

/// [`trace`] with options (a standing-end hint).
pub fn trace_with(
    image: &RgbImage,
    depth: Option<&DepthMap>,
    calib: &Calibration,
    options: &TraceOptions,
) -> Result<Traced, VisionError> {
    let t0 = Instant::now();
    let (iw, ih) = (image.width() as usize, image.height() as usize);
    if let Some(d) = depth
        && (d.width != iw || d.height != ih)
    {
        return Err(VisionError::DepthSize {
            got_w: d.width,
            got_h: d.height,
            want_w: iw,
            want_h: ih,
        });
    }
    let coarse = threshold::Coarse::new(image);
    // A wide rope is traced on binned pixels (2×2 or 3×3 averaged into one), chosen so that
    // it is still `BINNED_WIDTH_PX` or more across: the tracker follows that as well as the
    // rendered benchmark's 3.5–8.5 px ropes, at a quarter or a ninth of the pixels and a half
    // or a third of the midline points. The midline comes back to image pixels through
    // `to_image`; everything after tracking works at full resolution.
    let coarse_width = coarse.width_estimate();
    let bin = coarse_width.map_or(1, |w| ((w / BINNED_WIDTH_PX).floor() as usize).clamp(1, 3));
    let ch = Channel::binned(image, coarse, bin);
    let scale = bin as f64;
    // Tracker coordinates (channel pixel centres at integers) to image ones (likewise).
    let to_image = |p: P2| P2::new(scale * p.x, scale * p.y) + V2::repeat(0.5 * (scale - 1.0));
    let from_image = |q: P2| P2::from((q - V2::repeat(0.5 * (scale - 1.0))).coords / scale);
    let blobs = metrics::coarse_blobs(&ch, 4);
    if blobs.is_empty() {
        return Err(VisionError::NoRope {
            background: ch.background,
        });
    }
    let mut runs = border::border_runs(&ch, 2);
    let mut hinted = 0;
    if let Some(h) = options.standing_hint {
        let h = P2::from((h - V2::repeat(0.5 * (scale - 1.0))).coords / scale);
        let radius = if options.standing_radius_px > 0.0 {
            options.standing_radius_px
        } else {
            60.0
        } / scale;
        runs.sort_by(|a, b| (a.centre - h).norm().total_cmp(&(b.centre - h).norm()));
        hinted = runs
            .iter()
            .filter(|r| (r.centre - h).norm() <= radius)
            .count();
    }
    if runs.is_empty() {
        let b = to_image(blobs[0].centre);
        return Err(VisionError::NoBorderStart { u: b.x, v: b.y });
    }
    let mut warnings = Vec::new();
    // Without a hint, try the border runs (longest first) and keep the track that reaches a
    // free end and is longest: where the rope only touches the border, the track from there
    // covers only part of the rope. With a hint, the runs near it are tried first and the
    // first good track from them wins.
    // The tracker works with pixel centres at integer coordinates; the camera's pixel u
    // covers [u, u + 1), so its centre is at u + 0.5.
    // A point on the binned channel's border is on the image's (bin · x + ½ would leave
    // the standing end half a pixel inside).
    let (cw, chh) = ((ch.width - 1) as f64, (ch.height - 1) as f64);
    let (fw, fh) = ((iw - 1) as f64, (ih - 1) as f64);
    let edge = |v: f64, last: f64, full_last: f64, mapped: f64| {
        if v <= 0.0 {
            0.0
        } else if v >= last {
            full_last
        } else {
            mapped
        }
    };
    let track_image = |pts: &[P2]| -> Vec<P2> {
        pts.iter()
            .map(|&p| {
                let q = to_image(p);
                let q = P2::new(edge(p.x, cw, fw, q.x), edge(p.y, chh, fh, q.y));
                q + V2::new(0.5, 0.5)
            })
            .collect()
    };
    // The crossings the depth image shows, and a judge of finished tracks by them: where the
    // graph a track makes has a crossing no patch explains, or a patch with no crossing.
    let lifts = depth.and_then(|d| {
        let w = coarse_width.unwrap_or(4.0);
        let rope = |x: usize, y: usize| ch.inside(from_image(P2::new(x as f64, y as f64)));
        lifts::lift_patches(d, rope, 0.5 * w * w)
    });
    // The midline as the graph will have it (image pixels), and its crossings: the free end
    // pulled off strands it only abuts (by depth), weaving through shared patches untangled,
    // passes through a band woven through the crossings the depth shows there, and the end
    // carried across a strand where the depth shows it lying on or under it.
    let graph_midline = |mut path: Vec<P2>, width: f64, free_end: bool| {
        let mut xs = self_intersections(&path);
        if let (Some(d), true) = (depth, free_end)
            && end_off_strands(&mut path, width, d, &xs)
        {
            xs = self_intersections(&path);
        }
        let crossings = untangle(&mut path, width, xs);
        let mut woven = Vec::new();
        let crossings = match &lifts {
            Some(l) => weave::weave(&mut path, width, crossings, l, &mut woven),
            None => crossings,
        };
        let crossings = match (&lifts, free_end) {
            (Some(l), true) => weave::end_through_lift(&mut path, width, crossings, l),
            _ => crossings,
        };
        (path, crossings, woven)
    };
    // The last track judged (tracker pixels) and its graph midline: most often the answer,
    // whose midline is then not made twice.
    let judged: std::cell::RefCell<Option<(Vec<P2>, Midline)>> = Default::default();
    let judge = |path: &[P2], width: f64, touches: Vec<P2>| -> Vec<P2> {
        let Some(lifts) = &lifts else {
            return touches;
        };
        let midline = graph_midline(track_image(path), width * scale, true);
        // (The lifts' pixel centres are at integers.)
        let crossings: Vec<P2> = midline.1.iter().map(|x| x.2 - V2::new(0.5, 0.5)).collect();
        // Passes side by side through a band the midline was woven through are the band's
        // strands, not passes touching: the depth shows them crossing there.
        let in_band = |t: P2| {
            midline
                .2
                .iter()
                .any(|w| (w - t).norm() < 4.5 * width * scale)
        };
        // A free end carried on across a strand (`weave::end_through_lift`) crosses it
        // where the track only came close: the touch there is that crossing.
        let last_piece = midline.0.len().saturating_sub(2);
        let carried = |t: P2| {
            midline
                .1
                .iter()
                .any(|x| x.1 == last_piece && (x.2 - t).norm() < 4.5 * width * scale)
        };
        let mut doubts: Vec<P2> = touches
            .into_iter()
            .filter(|t| {
                let t = track_image(&[*t])[0];
                !in_band(t) && !carried(t)
            })
            .collect();
        doubts.extend(
            lifts::unexplained(lifts, &crossings, 2.5 * width * scale)
                .into_iter()
                .map(from_image),
        );
        // A bend no rope makes (`bends`), away from the border (where the midline is drawn
        // on to the image's edge). The search goes back to the blobs near it too: most
        // often the wrong turn is there.
        let (iw, ih) = (iw as f64, ih as f64);
        let margin = 2.0 * width * scale;
        let in_view =
            |p: P2| p.x >= margin && p.y >= margin && p.x <= iw - margin && p.y <= ih - margin;
        doubts.extend(
            bends::sharp_bends(&midline.0, 2.0 * width * scale, SHARPEST_BEND_DEG, in_view)
                .into_iter()
                .map(|p| from_image(p - V2::new(0.5, 0.5))),
        );
        *judged.borrow_mut() = Some((path.to_vec(), midline));
        doubts
    };
    let mut best: Option<tracker::Track> = None;
    let rank = |t: &tracker::Track| match t.stop {
        Stop::FreeEnd => 2,
        Stop::Border(_) => 1,
        _ => 0,
    };
    for (k, run) in runs.iter().take(4.max(hinted)).enumerate() {
        if hinted > 0 && k >= hinted && best.is_some() {
            break;
        }
        let judged = lifts.is_some().then_some(&judge as tracker::Judge);
        let mut tr = Tracker::new(&ch).with_judge(judged);
        // A track shorter than the rope is wide traced nothing (a start set off the wrong way
        // that ended at once): no graph can be made of it, and another run may do better.
        let Some(mut t) = tr
            .track(run)
            .filter(|t| length(&t.path) >= t.width.max(1.0))
        else {
            continue;
        };
        // A whole track the depth still doubts (its crossings not the ones the depth shows,
        // every choice near there tried) is searched for again: with the least-bending
        // pairing first at every crossing, with the first way out of each blob near the
        // doubts taken last (going back to one blob drops the choices made after it, so the
        // search can miss a track that needs two blobs off their first way out), and with
        // both; the first track nothing doubts is taken.
        if judged.is_some() && t.whole && !t.doubts.is_empty() {
            // Then, where there are several doubts, with the first ways out near one of them
            // (the first four) taken last, alone and with the least bending first: taking
            // the first ways out last near every doubt can drop the right one near another.
            let mut variants: Vec<(bool, Vec<P2>)> = vec![
                (true, Vec::new()),
                (false, t.doubts.clone()),
                (true, t.doubts.clone()),
            ];
            if t.doubts.len() > 1 {
                for d in t.doubts.iter().take(4) {
                    variants.push((false, vec![*d]));
                    variants.push((true, vec![*d]));
                }
            }
            for (bending_first, demoting) in variants {
                let mut again = Tracker::new(&ch).with_judge(judged);
                if bending_first {
                    again = again.bending_first();
                }
                if !demoting.is_empty() {
                    again = again.demoting(demoting);
                }
                if let Some(u) = again.track(run).filter(|u| u.whole && u.doubts.is_empty()) {
                    t = u;
                    break;
                }
            }
        }
        let better = match &best {
            None => true,
            Some(b) => {
                rank(&t) > rank(b) || rank(&t) == rank(b) && length(&t.path) > length(&b.path)
            }
        };
        if better {
            best = Some(t);
        }
        if hinted > 0 && best.as_ref().is_some_and(|b| rank(b) == 2) {
            break;
        }
    }
    let Some(track) = best else {
        let r = to_image(runs[0].centre);
        return Err(VisionError::NoTrackFromBorder { u: r.x, v: r.y });
    };
    let start = to_image(track.path[0]);
    if runs.len() > 1 {
        warnings.push(format!(
            "the rope meets the image border {} times; traced from ({:.0}, {:.0})",
            runs.len(),
            start.x,
            start.y
        ));
    }
    let (others, rope_area) = metrics::split_by_path(&blobs, &track.path);
    let others: Vec<P2> = others.into_iter().map(to_image).collect();
    if !others.is_empty() {
        warnings.push(format!(
            "{} other blob(s) ignored (largest near pixel ({:.0}, {:.0})); traced the one \
             leaving the border at ({:.0}, {:.0})",
            others.len(),
            others[0].x,
            others[0].y,
            start.x,
            start.y
        ));
    }
    // A track can reach what looks like a free end having traced only part of the rope (a
    // start set off the wrong way that ended at once): the graph is then of that part. The
    // rope it was traced on, midline length times width, against that blob's area, is 0.73
    // at the least on the rendered benchmark (seeds 1-12, 200 images each) and 0.99 on the
    // real photos; a 5-point track on a whole rope was 0.01, one into a heap 0.16. A track
    // to a free end that the search knows left rope untraced beside it (too much for the
    // track to be whole: a heap, bridged across from edge to edge) is of part of the rope
    // too, however long.
    let covered = length(&track.path) * track.width / rope_area.max(1.0);
    let left_untraced = track.stop == Stop::FreeEnd && !track.whole && track.untraced > 0;
    let covered = if left_untraced {
        covered.min(1.0 - track.untraced as f64 / rope_area.max(1.0))
    } else {
        covered
    };
    if covered < MIN_COVERED || left_untraced {
        let end = track.path.last().map_or(start, |&p| to_image(p));
        warnings.push(format!(
            "only about {:.0} % of the rope this trace starts on was traced ({:.0} px of \
             midline); tracking stopped near ({:.0}, {:.0}): the graph is of that part \
             alone (check the image there, and where the rope meets the border)",
            100.0 * covered,
            length(&track.path) * scale,
            end.x + 0.5,
            end.y + 0.5
        ));
    }
    // A whole track still doubted after the search (by the depth, a touch or a bend): the
    // graph is the best found, but not one to trust blindly.
    if track.whole && !track.doubts.is_empty() {
        let d = to_image(track.doubts[0]);
        warnings.push(format!(
            "the trace is still in doubt at {} place(s), the first near ({:.0}, {:.0}): its \
             crossings there are not the ones the depth image shows, or it touches itself or \
             bends as no rope does; the graph is the closest the search found, so check the \
             crossings there",
            track.doubts.len(),
            d.x + 0.5,
            d.y + 0.5
        ));
    }
    if let Stop::Border(p) = track.stop {
        let p = to_image(p);
        warnings.push(format!(
            "the rope leaves the image again near ({:.0}, {:.0}); the free end is out of view",
            p.x, p.y
        ));
    }
    let width = track.width * scale;
    let (path, crossings, _) = match judged.take() {
        Some((judged, midline)) if judged == track.path && track.stop == Stop::FreeEnd => midline,
        _ => graph_midline(track_image(&track.path), width, track.stop == Stop::FreeEnd),
    };
    let mut traced = build(
        image, &ch, depth, calib, path, &crossings, width, warnings, t0,
    )?;
    traced.bin = bin;
    match track.stop {
        Stop::Lost(p) => {
            let p = to_image(p);
            Err(VisionError::TrackingLost {
                u: p.x + 0.5,
                v: p.y + 0.5,
                partial: Some(Box::new(traced)),
            })
        }
        Stop::Retraced(p) => {
            let p = to_image(p);
            Err(VisionError::Retraced {
                u: p.x + 0.5,
                v: p.y + 0.5,
                partial: Some(Box::new(traced)),
            })
        }
        _ => Ok(traced),
    }
}

/// The least share of the rope's blob that a trace covers (midline length × width over the
/// blob's area) without a warning that it stopped early.
const MIN_COVERED: f64 = 0.5;

/// A self-intersection of a polyline: (segment i, segment j > i + 1, point).
type Intersection = (usize, usize, P2);

/// A midline in image pixels, its self-intersections, and the lifts (image pixels) it was
/// woven through.
type Midline = (Vec<P2>, Vec<Intersection>, Vec<P2>);

/// Self-intersections of a polyline, sorted by segments. Found once per trace where the
/// midline is not changed in between (about a tenth of a rendered trace's time).
fn self_intersections(path: &[P2]) -> Vec<Intersection> {
    let n = path.len();
    let mut out = Vec::new();
    if n < 4 {
        return out;
    }
    let pairs = crate::geometry::nearby_piece_pairs(path, 6.0);
    for (i, j) in pairs {
        if let Some((t, _)) =
            crate::geometry::segment_intersection(&path[i], &path[i + 1], &path[j], &path[j + 1])
        {
            out.push((i, j, path[i] + (path[i + 1] - path[i]) * t));
        }
    }
    out.sort_by_key(|c| (c.0, c.1));
    out
}

/// Pulls the free end back off strands it only abuts, by depth. Where the rope ends against
/// another strand the silhouettes merge, and the tracker puts the end across that strand's
/// midline (`Tracker::end_cap`: from the silhouette alone an end reaching the strand's far
/// edge and one stopping at its near edge look the same, and it takes the first). The depth
/// tells them apart: rope lying on rope, or under it, stacks, so where the end truly crosses
/// a strand the depth shows as many rope layers as strands pass there, and where it abuts
/// one it shows a layer fewer. Each crossing within a width and a half of the end is tested
/// in turn along the end, and at the first with too few layers the end is cut back to a width
/// before it (the cap's centre, its tip then at the strand's near edge).
///
/// Layers are counted in rope diameters above the table: the table's depth about a point is
/// the upper quartile of the depths on a circle two widths round it (the farther depths are
/// the table's wherever rope covers less than three quarters of the circle), and a diameter
/// is the median, along the midline, of the table's depth less the midline's.
///
/// `xs` are the midline's self-intersections; returns whether the end was cut back.
fn end_off_strands(path: &mut Vec<P2>, width: f64, depth: &DepthMap, xs: &[Intersection]) -> bool {
    let n = path.len();
    if n < 4 {
        return false;
    }
    let half = V2::new(0.5, 0.5);
    let at = |p: P2| depth.sample(p - half).map(f64::from);
    let table = |p: P2| {
        let mut ds: Vec<f64> = (0..24)
            .filter_map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 24.0;
                at(p + V2::new(a.cos(), a.sin()) * (2.0 * width))
            })
            .collect();
        if ds.len() < 12 {
            return None;
        }
        ds.sort_by(f64::total_cmp);
        Some(ds[3 * ds.len() / 4])
    };
    let pp = PixelPath::new(path);
    let len = *pp.cum.last().unwrap_or(&0.0);
    // Every intersection as (point, arc of its first passage, arc of its second).
    let xs: Vec<(P2, f64, f64)> = xs
        .iter()
        .map(|&(i, j, p)| {
            let arc = |k: usize| pp.cum[k] + (p - path[k]).norm();
            (p, arc(i), arc(j))
        })
        .collect();
    let mut ends: Vec<&(P2, f64, f64)> = xs.iter().filter(|x| len - x.2 < 1.5 * width).collect();
    if ends.is_empty() {
        return false;
    }
    ends.sort_by(|a, b| a.2.total_cmp(&b.2));
    let mut diams: Vec<f64> = Vec::new();
    let mut s = 0.0;
    while s <= len {
        let p = pp.at(s);
        if let (Some(t), Some(d)) = (table(p), at(p)) {
            diams.push(t - d);
        }
        s += width.max(1.0);
    }
    if diams.len() < 8 {
        return false;
    }
    diams.sort_by(f64::total_cmp);
    let diam = diams[diams.len() / 2];
    if diam <= 0.0 {
        return false;
    }
    let mut cut = None;
    for x in ends {
        // The strands through the point: passages of the midline near it, one a stretch.
        let mut arcs: Vec<f64> = xs
            .iter()
            .filter(|y| (y.0 - x.0).norm() < width)
            .flat_map(|y| [y.1, y.2])
            .collect();
        arcs.sort_by(f64::total_cmp);
        let strands = 1 + arcs
            .windows(2)
            .filter(|a| a[1] - a[0] > 2.0 * width)
            .count();
        // The nearest depth within a width of the point: at a shallow crossing the strands
        // overlap over several widths and the upper one is highest a little way from where
        // the midlines meet.
        let r = width.ceil() as i64;
        let d = (-r..=r)
            .flat_map(|dy| (-r..=r).map(move |dx| V2::new(dx as f64, dy as f64)))
            .filter(|o| o.norm() <= width)
            .filter_map(|o| at(x.0 + o))
            .reduce(f64::min);
        let (Some(t), Some(d)) = (table(x.0), d) else {
            continue;
        };
        if (t - d) / diam < strands as f64 - 0.5 {
            cut = Some(x.2 - width);
            break;
        }
    }
    let Some(cut) = cut else { return false };
    let keep = pp.cum.partition_point(|&c| c < cut).max(1);
    let tip = pp.at(cut);
    path.truncate(keep);
    path.push(tip);
    true
}

/// Removes weaving at crossings: where the midline passes the same strand more than once
/// within a width and a half (two, three, … intersections of the same two stretches of
/// rope), the later stretch is replaced by its chord over the cluster, so an odd cluster
/// leaves the one crossing there is and an even one none. A rope never crosses itself twice
/// that close (the strands would have to fold back within a diameter), so such clusters are
/// artefacts of the midline being interpolated through the shared patch.
///
/// Takes the midline's self-intersections and returns them for the midline as it is left.
fn untangle(path: &mut Vec<P2>, width: f64, mut xs: Vec<Intersection>) -> Vec<Intersection> {
    for _ in 0..8 {
        if xs.len() < 2 {
            return xs;
        }
        let cum = arc_lengths(path);
        let near = |a: &Intersection, b: &Intersection| {
            (a.2 - b.2).norm() < 1.5 * width
                && (cum[a.0] - cum[b.0]).abs() < 3.0 * width
                && (cum[a.1] - cum[b.1]).abs() < 3.0 * width
        };
        let Some((x, y)) = xs
            .iter()
            .enumerate()
            .find_map(|(k, a)| xs[k + 1..].iter().find(|b| near(a, b)).map(|b| (*a, *b)))
        else {
            return xs;
        };
        // The whole cluster around the pair.
        let cluster: Vec<_> = xs
            .iter()
            .filter(|c| near(c, &x) || near(c, &y))
            .copied()
            .collect();
        let j0 = cluster.iter().map(|c| c.1).min().unwrap_or(x.1);
        let j1 = cluster.iter().map(|c| c.1).max().unwrap_or(y.1) + 1;
        // Widen by half a width of arc each side, staying clear of the other stretch.
        let lo_s = cum[j0] - 0.5 * width;
        let hi_s = cum[j1.min(path.len() - 1)] + 0.5 * width;
        let a = cum.partition_point(|&c| c < lo_s).min(j0);
        let b = cum
            .partition_point(|&c| c <= hi_s)
            .clamp(j1, path.len() - 1);
        let i_max = cluster.iter().map(|c| c.0).max().unwrap_or(x.0);
        if a <= i_max + 1 || b <= a + 1 {
            return xs;
        }
        let (pa, pb) = (path[a], path[b]);
        let steps = (pb - pa).norm().ceil().max(1.0) as usize;
        let chord: Vec<P2> = (1..steps)
            .map(|k| pa + (pb - pa) * (k as f64 / steps as f64))
            .collect();
        path.splice(a + 1..b, chord);
        xs = self_intersections(path);
    }
    xs
}

/// Arc length (px) from the first point to each point of `path`.
pub(crate) fn arc_lengths(path: &[P2]) -> Vec<f64> {
    let mut cum = Vec::with_capacity(path.len());
    let mut acc = 0.0;
    for (k, p) in path.iter().enumerate() {
        if k > 0 {
            acc += (p - path[k - 1]).norm();
        }
        cum.push(acc);
    }
    cum
}

fn length(p: &[P2]) -> f64 {
    p.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// A pixel polyline with arc length, for sampling strands near a crossing.
struct PixelPath<'a> {
    pts: &'a [P2],
    cum: Vec<f64>,
}

impl<'a> PixelPath<'a> {
    fn new(pts: &'a [P2]) -> Self {
        PixelPath {
            pts,
            cum: arc_lengths(pts),
        }
    }
    fn at(&self, s: f64) -> P2 {
        let n = self.pts.len();
        if n == 0 {
            return P2::origin();
        }
        let s = s.clamp(0.0, self.cum[n - 1]);
        let i = self.cum.partition_point(|&c| c <= s).clamp(1, n.max(2) - 1);
        let (a, b) = (self.cum[i - 1], self.cum[i.min(n - 1)]);
        let f = if b > a { (s - a) / (b - a) } else { 0.0 };
        self.pts[i - 1] + (self.pts[i.min(n - 1)] - self.pts[i - 1]) * f
    }
}

#[allow(clippy::too_many_arguments)]
fn build(
    image: &RgbImage,
    ch: &Channel,
    depth: Option<&DepthMap>,
    calib: &Calibration,
    pixel_path: Vec<P2>,
    crossings: &[Intersection],
    width: f64,
    warnings: Vec<String>,
    t0: Instant,
) -> Result<Traced, VisionError> {
    let table: Vec<P3> = pixel_path
        .iter()
        .map(|p| {
            let t = calib.to_table(*p);
            P3::new(t.x, t.y, 0.0)
        })
        .collect();
    let pp = PixelPath::new(&pixel_path);
    let table_len: f64 = table.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let px_len = *pp.cum.last().unwrap_or(&0.0);
    let scale = if table_len > 0.0 {
        px_len / table_len
    } else {
        1.0
    };
    // The midline's direction at `s`, over `h` px of arc either side.
    let dir_px = |s: f64, h: f64| {
        let d = pp.at(s + h) - pp.at(s - h);
        if d.norm() > 1e-9 {
            d / d.norm()
        } else {
            V2::new(1.0, 0.0)
        }
    };
    let (wx, wy) = (image.width() as f64 - 1.0, image.height() as f64 - 1.0);
    let on_border = |p: P2| p.x < 2.0 || p.y < 2.0 || p.x > wx - 2.0 || p.y > wy - 2.0;
    // Where the midline meets the image border, its last width and a half was extrapolated
    // to the border, not measured, and may run along the rope's edge: the depth is not
    // sampled there, nor past the end (a free end's last point is the rope's tip, kept).
    let lead = |p: Option<&P2>| {
        if p.is_some_and(|&p| on_border(p)) {
            1.5 * width
        } else {
            0.0
        }
    };
    let (lo, hi) = (lead(pixel_path.first()), px_len - lead(pixel_path.last()));
    let free_end = pixel_path.last().is_some_and(|&p| !on_border(p));
    let in_view = |s: f64| (lo..=hi).contains(&s);
    // Every passage of the midline through a crossing, in px of arc. A strand's depth is
    // sampled only where it is nearer its own crossing than any other: two strands twisted
    // about each other cross again a few widths on with the other on top, and at a shallow
    // angle the window would reach that crossing on the side towards it.
    let passages: Vec<f64> = crossings
        .iter()
        .flat_map(|&(i, j, p)| [i, j].map(|k| pp.cum[k] + (p - pixel_path[k]).norm()))
        .collect();
    let own_side = |s: f64, own: (f64, f64)| {
        let to_own = (s - own.0).abs().min((s - own.1).abs());
        passages.iter().all(|&c| {
            let mine = (c - own.0).abs().min((c - own.1).abs()) < 0.5 * width;
            mine || (s - c).abs() >= to_own
        })
    };
    let count = std::cell::Cell::new(0usize);
    let too_many = std::cell::Cell::new(None::<P2>);
    let rule = |r: &RawCrossing| -> Result<bool, GraphError> {
        let (s1, s2) = (r.first_arc_length * scale, r.second_arc_length * scale);
        count.set(count.get() + 1);
        if count.get() > MAX_CROSSINGS {
            too_many.set(Some(pp.at(s1)));
            return Err(GraphError::Other("too many crossings".into()));
        }
        // Back to pixel-centre coordinates for sampling the images.
        let half = V2::new(0.5, 0.5);
        let f1 = |t: f64| pp.at(s1 + t) - half;
        let f2 = |t: f64| pp.at(s2 + t) - half;
        let dirs = (dir_px(s1, 1.0), dir_px(s2, 1.0));
        // Where the free end crosses a strand, that strand is sampled only behind the end
        // (on the side it comes from): a tip lying along the strand merges with it in the
        // silhouette, the tracker ends the midline a third of a width past the strand's
        // (`Tracker::end_cap`), and the tip's true rest may cover the strand ahead, reading
        // as the strand lifted. Behind the end the strand shows its own lift, if any.
        let at_end = free_end && px_len - s2 < 1.5 * width;
        let heading = dir_px(s2, 0.5 * width);
        let behind_end = |t: f64| !at_end || (f1(t) - f2(0.0)).dot(&heading) < 0.0;
        // The depth is not sampled on the midline's stretches into the border.
        let sampled1 = |t: f64| in_view(s1 + t) && own_side(s1 + t, (s1, s2)) && behind_end(t);
        let sampled2 = |t: f64| in_view(s2 + t) && own_side(s2 + t, (s1, s2));
        let first = over_under::Strand {
            at: &f1,
            sampled: &sampled1,
        };
        let second = over_under::Strand {
            at: &f2,
            sampled: &sampled2,
        };
        if let Some(d) = depth
            && let Some(first) = over_under::first_over_by_depth(d, width, &first, &second)
        {
            return Ok(first);
        }
        Ok(over_under::first_over_by_intensity(
            image, width, &f1, &f2, dirs,
        ))
    };
    let mut graph = match KnotGraph::from_centerline_with(&table, &rule) {
        Ok(g) => g,
        Err(e) => {
            if let Some(p) = too_many.get() {
                return Err(VisionError::TooManyCrossings {
                    limit: MAX_CROSSINGS,
                    u: p.x,
                    v: p.y,
                });
            }
            return Err(e.into());
        }
    };
    graph.attach_pixels(|p| Some(calib.to_pixel(top(p))));
    Ok(Traced {
        graph,
        pixel_path,
        width_px: width,
        threshold: ch.threshold,
        over_under_source: if depth.is_some() {
            "depth"
        } else {
            "intensity"
        },
        warnings,
        ms: t0.elapsed().as_secs_f64() * 1e3,
        bin: 1,
    })
}

impl Traced {
    /// The document of `knotwork trace --json` (docs/formats.md).
    pub fn to_json(&self, calib: &Calibration) -> serde_json::Value {
        let r = |x: f64| (x * 100.0).round() / 100.0;
        serde_json::json!({
            "segments": self.graph.segments.iter().map(|s| serde_json::json!({
                "index": s.index,
                "pixels": s.pixels.as_deref().unwrap_or(&[]).iter().map(|p| [r(p.x), r(p.y)]).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "crossings": self.graph.crossings.iter().map(|c| {
                let p = calib.to_pixel(c.at);
                serde_json::json!({
                    "id": c.id,
                    "at_px": [r(p.x), r(p.y)],
                    "over": c.over,
                    "under": c.under,
                    "sign": c.sign,
                })
            }).collect::<Vec<_>>(),
            "gauss_code": self.graph.gauss_code(),
            "width_px": r(self.width_px),
            "over_under_from": self.over_under_source,
            "bin": self.bin,
            "warnings": self.warnings,
            "ms": (self.ms * 1000.0).round() / 1000.0,
        })
    }
}
