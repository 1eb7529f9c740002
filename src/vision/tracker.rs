//! The paper's tracker (§4.2): parallel tracking of the two rope edges from the border to the
//! free end, with crossings passed by following the crossing blob to the continuation.
//!
//! Two edge points, one on each side of the rope, are advanced along their borders; the one
//! that lags (the smaller projection on the midline direction) is always the one advanced, so
//! the cross-section between them stays roughly perpendicular and "shimmies" along the rope.
//! Each advanced point is snapped back onto its border by a search along the normal, with the
//! border located to a fraction of a pixel where the interpolated channel crosses the
//! threshold. The midline is the sequence of cross-section midpoints.
//!
//! When the cross-section becomes much wider than the rope, or an edge runs away (the other
//! strand of a crossing joins this one) or vanishes (the end, or noise), the tracker stops and
//! looks ahead past the blob on arcs of growing radius centred on the last good midpoint, in
//! a window around the direction predicted from the rope's current curvature. The continuation
//! is the first rope run on such an arc that is about one rope width wide, separated from the
//! other strands and nearest the prediction: the strand that bends least. This is how a
//! nearly parallel crossing is passed: the merged strands are followed until they separate.
//! The midline through the blob is a cubic Hermite curve matching both directions. When no
//! rope lies ahead at all, the rope has ended: the free end.
//!
//! Which strand is the continuation is settled by the crossing as a whole (mBEST): the four
//! arms leaving the blob are found on a circle about it, and the arm opposite the incoming
//! one round the circle, the pairing in which the two strands cross, is taken first (except
//! where a blob entered at its centre gives two readings of the incoming arm: a long merge,
//! whose arms come round in an X's order though its strands may only lie side by side, and
//! the least bending decides); the
//! other arms, by the total bending of their pairing, and then ending the rope inside the
//! blob (a free end lying across another strand) are kept as choices to go back to when the
//! track later runs along traced rope again or leaves rope untraced, or when a whole track's
//! passes touch without crossing, or (given a depth image) its crossings are not the ones the
//! depth shows (see `Tracker::judge`).

use super::border::BorderRun;
use super::threshold::Channel;
use crate::geometry::{P2, V2};

/// Why tracking stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stop {
    /// The free end was found inside the image.
    FreeEnd,
    /// The rope ran out of the image again here.
    Border(P2),
    /// The continuation could not be told apart here.
    Lost(P2),
    /// The tracker came back onto rope it had already traced, in the same direction (a wrong
    /// turn at a crossing before here); the path stops where the retraced stretch began.
    Retraced(P2),
}

/// The tracked midline in pixels, from the border to where tracking stopped.
#[derive(Clone, Debug)]
pub struct Track {
    pub path: Vec<P2>,
    pub stop: Stop,
    /// Typical rope width in pixels (median of the measured cross-sections).
    pub width: f64,
    /// Blobs passed (crossings, or noise bridged), as (entry, exit) midpoints.
    pub blobs: Vec<(P2, P2)>,
    /// Whether the track reaches the free end leaving no rope untraced.
    pub whole: bool,
    /// For a whole track: the places it is still doubted at, where its passes touch without
    /// crossing or its crossings are not the depth image's (none for every other track).
    pub doubts: Vec<P2>,
    /// Rope pixels the search found untraced beside the track (0 where it did not look: a
    /// first attempt to the free end with no choice to go back to).
    pub untraced: usize,
}

impl Track {
    /// Whole, with nothing doubting it: the answer, no other start need be tried.
    pub fn settled(&self) -> bool {
        self.whole && self.doubts.is_empty()
    }
}

#[inline]
fn perp(d: V2) -> V2 {
    V2::new(-d.y, d.x)
}

#[inline]
fn rot(d: V2, a: f64) -> V2 {
    let (s, c) = a.sin_cos();
    V2::new(c * d.x - s * d.y, s * d.x + c * d.y)
}

/// Outcome of snapping a point onto the rope border along a normal.
enum Snap {
    At(P2),
    /// Still rope after the outward search distance: another strand joins here.
    Open,
    /// No rope within the inward search distance: the rope ends or breaks.
    Gone,
}

pub struct Tracker<'a> {
    ch: &'a Channel,
    /// Expected rope width (px), updated as the rope is tracked.
    w: f64,
    widths: Vec<f32>,
    max_points: usize,
    /// Where the midline has been: the latest path index in each `VISIT_CELL` px cell
    /// (`u32::MAX` when none), to see the tracker running along rope it has already traced.
    visits: Vec<u32>,
    visits_w: usize,
    /// Arc length along the path at each registered point.
    cum: Vec<f64>,
    /// Arc length (px) of the current run of retraced midpoints, and where it began.
    retrace_run: f64,
    retrace_from: usize,
    /// Path index ranges `[from, to)` of midlines drawn through blobs (Hermite curves), not
    /// measured.
    bridged: Vec<(usize, usize)>,
    /// Where a finished track's crossings, as the graph will have them, and the depth image's
    /// disagree (tracker pixels; given the path, the rope width and where its passes touch,
    /// and returning those touches the depth does not explain with them): such a track is
    /// kept but the other choices near there are tried first, like one whose passes touch.
    judge: Option<Judge<'a>>,
    /// Whether the least-bending pairing of a crossing's arms goes first everywhere, not the
    /// opposite arm (a second search over a track still doubted: see `bending_first`).
    bending_first: bool,
    /// Places where the first way out of a blob goes last (a third search over a track still
    /// doubted there: see `demoting`).
    demote: Vec<P2>,
}

/// See `Tracker::judge`.
pub type Judge<'a> = &'a dyn Fn(&[P2], f64, Vec<P2>) -> Vec<P2>;

/// Cell size (px) of the visit grid.
const VISIT_CELL: f64 = 3.0;

/// How many times a track may go back to an earlier blob and take its next continuation.
/// (Most tracks never do; with a depth image to say which whole tracks are wrong, seed 8
/// image 35 took 25 goes and seed 5 image 161 over 48: 24 left them wrong. Since a blob
/// looked past again goes on outwards past the ways out already taken, its new ways out
/// are more choices to try: seed 8 image 35 then takes 77 to 82 goes and seed 1 image 256
/// 83 to 88, and 64 left them wrong; 160 would mend one image more in 5,864 than 96.)
const MAX_BACKTRACKS: usize = 96;

/// A choice made at a blob: where the path stood, and the continuations not taken.
struct Decision {
    path_len: usize,
    blobs_len: usize,
    m0: P2,
    d0: V2,
    rest: Vec<Section>,
    /// Whether ending the rope inside this blob is still to be tried (after the continuations):
    /// a free end lying on another strand makes a blob whose way out ahead is that strand's,
    /// and following it runs along the strand again or leaves the rope beyond untraced.
    end: bool,
    /// The curvature the rope came in with, for looking past the blob again.
    kappa: f64,
    /// Whether the blob is still to be looked past again from farther out once the
    /// continuations are used up (before ending the rope there).
    rescan: bool,
    /// The first stretch of each way out taken from here: a way out found again farther
    /// along one of them is not a new choice.
    tried: Vec<Vec<P2>>,
}

impl Decision {
    fn open(&self) -> bool {
        !self.rest.is_empty() || self.rescan || self.end
    }
}

/// A cross-section: the two edge points, left of the direction first.
#[derive(Clone, Copy, Debug)]
struct Section {
    l: P2,
    r: P2,
    d: V2,
}

impl Section {
    fn mid(&self) -> P2 {
        P2::from((self.l.coords + self.r.coords) * 0.5)
    }
    fn width(&self) -> f64 {
        (self.r - self.l).norm()
    }
}

impl<'a> Tracker<'a> {
    pub fn new(ch: &'a Channel) -> Self {
        let max_points = 8 * (ch.width + ch.height) * 4;
        let visits_w = (ch.width as f64 / VISIT_CELL) as usize + 1;
        let visits_h = (ch.height as f64 / VISIT_CELL) as usize + 1;
        Tracker {
            ch,
            w: 0.0,
            widths: Vec::new(),
            max_points,
            visits: vec![u32::MAX; visits_w * visits_h],
            visits_w,
            cum: Vec::new(),
            retrace_run: 0.0,
            retrace_from: 0,
            bridged: Vec::new(),
            judge: None,
            bending_first: false,
            demote: Vec::new(),
        }
    }

    /// Gives the tracker a judge of finished tracks by the crossings a depth image shows
    /// (see `Tracker::judge` and [`super::lifts`]).
    pub fn with_judge(mut self, judge: Option<Judge<'a>>) -> Self {
        self.judge = judge;
        self
    }

    /// Makes the least-bending pairing of a crossing's arms go first at every blob, not the
    /// arm opposite the incoming one. The opposite arm is right far more often (see
    /// `pair_arms`), so this search is run only where the usual one left a whole track that
    /// is still doubted, and its track is taken only if it is not.
    pub fn bending_first(mut self) -> Self {
        self.bending_first = true;
        self
    }

    /// Makes the first way out of every blob entered within three widths of one of `points`
    /// go last (the places a track was doubted at, searched again).
    pub fn demoting(mut self, points: Vec<P2>) -> Self {
        self.demote = points;
        self
    }

    fn visit_cell(&self, p: P2) -> Option<(i64, i64)> {
        let (cx, cy) = (
            crate::geometry::floor_i64(p.x / VISIT_CELL),
            crate::geometry::floor_i64(p.y / VISIT_CELL),
        );
        let h = (self.visits.len() / self.visits_w) as i64;
        (cx >= 0 && cy >= 0 && cx < self.visits_w as i64 && cy < h).then_some((cx, cy))
    }

    /// Registers the path points not yet in the visit grid, and tells whether the midline has
    /// been running along rope it traced before, in the same direction, for more than three
    /// rope widths: a rope cannot pass the same place twice in the same direction, so the
    /// tracker has gone round a loop again after a wrong turn. Returns the path index where
    /// the retraced stretch began.
    fn retracing(&mut self, path: &[P2]) -> Option<usize> {
        let w = self.w.max(2.0);
        for i in self.cum.len()..path.len() {
            let c = if i == 0 {
                0.0
            } else {
                self.cum[i - 1] + (path[i] - path[i - 1]).norm()
            };
            self.cum.push(c);
            if i < 2 {
                continue;
            }
            let p = path[i];
            let d = p - path[i - 2];
            let dn = d.norm();
            if dn < 1e-9 {
                continue;
            }
            let d = d / dn;
            // Compare with old points near p, then register p. A point of a midline drawn
            // through a blob neither counts towards a retraced stretch nor breaks one: two
            // strands lying side by side between two crossings make one long blob, and each
            // pass drawn through it runs along the band's middle, where the other was drawn
            // (in the same direction when the strands run alike), though neither retraces
            // the other. A rope truly gone round again runs on along measured rope.
            let bridged = self.bridged.iter().any(|r| (r.0..r.1).contains(&i));
            let mut hit = false;
            if let Some((cx, cy)) = self.visit_cell(p) {
                'near: for dy in (-1..=1).filter(|_| !bridged) {
                    for dx in -1..=1 {
                        let (x, y) = (cx + dx, cy + dy);
                        if x < 0 || y < 0 || x >= self.visits_w as i64 {
                            continue;
                        }
                        let Some(&j) = self.visits.get(y as usize * self.visits_w + x as usize)
                        else {
                            continue;
                        };
                        if j == u32::MAX {
                            continue;
                        }
                        let j = j as usize;
                        if j < 2 || c - self.cum[j] < 8.0 * w {
                            continue;
                        }
                        let q = path[j];
                        let e = q - path[j - 2];
                        let en = e.norm();
                        // Within half a width of an old midpoint (plus the cell's spread), in
                        // the same direction to within 14°: crossing strands meet at 25° or
                        // more, so only rope traced again passes this.
                        if (q - p).norm() < 0.5 * w + 2.0 && en > 1e-9 && d.dot(&e) / en > 0.97 {
                            hit = true;
                            break 'near;
                        }
                    }
                }
                self.visits[cy as usize * self.visits_w + cx as usize] = i as u32;
            }
            if bridged {
                continue;
            }
            if hit {
                if self.retrace_run == 0.0 {
                    self.retrace_from = i;
                }
                self.retrace_run += (path[i] - path[i - 1]).norm().max(1e-3);
                if self.retrace_run > 3.0 * w {
                    return Some(self.retrace_from);
                }
            } else {
                self.retrace_run = 0.0;
            }
        }
        None
    }

    /// Where along `p + t·n` the channel crosses the threshold going outward, searching from
    /// `t = 0` outward up to `out` or inward up to `inn`.
    fn snap(&self, p: P2, n: V2, out: f64, inn: f64) -> Snap {
        self.snap_from(p, self.ch.sample(p), n, out, inn)
    }

    /// [`Tracker::snap`] given the channel value at `p` (a section snaps both ways from one
    /// point).
    fn snap_from(&self, p: P2, at_p: f32, n: V2, out: f64, inn: f64) -> Snap {
        let th = self.ch.threshold;
        let step = 0.5;
        let f0 = at_p - th;
        if f0 > 0.0 {
            let (mut t, mut fp) = (0.0, f0);
            while t < out {
                let t2 = t + step;
                let f = self.ch.sample(p + n * t2) - th;
                if f <= 0.0 {
                    let te = t + step * (fp / (fp - f)) as f64;
                    return Snap::At(p + n * te);
                }
                t = t2;
                fp = f;
            }
            Snap::Open
        } else {
            let (mut t, mut fp) = (0.0, f0);
            while t < inn {
                let t2 = t + step;
                let f = self.ch.sample(p - n * t2) - th;
                if f > 0.0 {
                    let te = t + step * (fp / (fp - f)) as f64;
                    return Snap::At(p - n * te);
                }
                t = t2;
                fp = f;
            }
            Snap::Gone
        }
    }

    /// The cross-section through `p` perpendicular to `d`, searching up to `reach` each way.
    fn section(&self, p: P2, d: V2, reach: f64) -> Option<Section> {
        let at_p = self.ch.sample(p);
        if at_p <= self.ch.threshold {
            return None;
        }
        let n = perp(d);
        let l = match self.snap_from(p, at_p, n, reach, 0.0) {
            Snap::At(q) => q,
            _ => return None,
        };
        let r = match self.snap_from(p, at_p, -n, reach, 0.0) {
            Snap::At(q) => q,
            _ => return None,
        };
        Some(Section { l, r, d })
    }

    /// The narrowest cross-section through `p` for directions within `span` of `d`, re-centred
    /// on its midpoint: the rope's direction is the one across which it is narrowest.
    fn acquire(&self, p: P2, d: V2, span: f64, reach: f64) -> Option<Section> {
        self.acquire_if(p, d, span, reach, &|_| true)
    }

    /// [`Tracker::acquire`] among the sections that pass `ok`.
    fn acquire_if(
        &self,
        p: P2,
        d: V2,
        span: f64,
        reach: f64,
        ok: &dyn Fn(&Section) -> bool,
    ) -> Option<Section> {
        let mut best: Option<(f64, Section)> = None;
        let try_dir = |a: f64, best: &mut Option<(f64, Section)>| {
            let dd = rot(d, a);
            if let Some(s) = self.section(p, dd, reach).filter(ok) {
                let w = s.width();
                if best.as_ref().is_none_or(|b| w < b.0) {
                    *best = Some((w, s));
                }
            }
        };
        let coarse = 4f64.to_radians();
        let k = (span / coarse).ceil() as i32;
        for i in -k..=k {
            try_dir(i as f64 * coarse, &mut best);
        }
        let (_, s0) = best?;
        let base = s0.d;
        let mut best2: Option<(f64, Section)> = None;
        for i in -4..=4 {
            let a = i as f64 * 1f64.to_radians();
            let dd = rot(base, a);
            // The unturned section is the coarse sweep's best (rot by 0 is exact).
            let s = if i == 0 {
                Some(s0)
            } else {
                self.section(p, dd, reach).filter(ok)
            };
            if let Some(s) = s {
                let w = s.width();
                if best2.as_ref().is_none_or(|b| w < b.0) {
                    best2 = Some((w, s));
                }
            }
        }
        let (_, s1) = best2?;
        // Re-centre: the section through its own midpoint.
        self.section(s1.mid(), s1.d, reach).filter(ok).or(Some(s1))
    }

    /// Tracks from a border run to the free end.
    pub fn track(&mut self, run: &BorderRun) -> Option<Track> {
        let with_untraced = |(_, gap, track): (i32, usize, Track)| Track {
            untraced: gap,
            ..track
        };
        let reach0 = (self.ch.width.max(self.ch.height) as f64 / 8.0).max(8.0);
        // A step and a half in from the run's centre, or, where that is off the rope (a thin
        // rope leaving at a slant: its run's centre is past the rope's middle a row in), the
        // nearest rope point that far in along the run.
        let along = perp(run.inward);
        let steps = (run.length / 2.0).ceil() as i32 + 2;
        let p0 = (0..=steps)
            .flat_map(|t| [t, -t])
            .map(|t| run.centre + run.inward * 1.5 + along * t as f64)
            .find(|&p| self.ch.inside(p))
            .unwrap_or(run.centre + run.inward * 1.5);
        let (wx, wy) = ((self.ch.width - 1) as f64, (self.ch.height - 1) as f64);
        let cut = |q: P2| q.x < 0.25 || q.y < 0.25 || q.x > wx - 0.25 || q.y > wy - 0.25;
        let uncut = |s: &Section| !cut(s.l) && !cut(s.r);
        let s0 = self.acquire(p0, run.inward, 80f64.to_radians(), reach0)?;
        // A section the border cuts short is narrowest tilted, whatever the rope's direction
        // (a rope leaving the image at a shallow angle, or past a crossing at the entry, is
        // then set off along the border): when the narrowest uncut section points more than
        // 25° away, the track from it is tried as well, and the better kept.
        let other = if uncut(&s0) {
            None
        } else {
            self.acquire_if(p0, run.inward, 80f64.to_radians(), reach0, &uncut)
                .filter(|u| u.d.dot(&s0.d).abs() < 25f64.to_radians().cos())
        };
        let a = self.track_from_border(p0, run, s0, reach0, &uncut);
        let found = match other {
            Some(u) if !a.as_ref().is_some_and(|a| a.2.settled()) => {
                self.restart();
                let b = self.track_from_border(p0, run, u, reach0, &uncut);
                Self::better(a, b)
            }
            _ => a,
        };
        // A rope running along the border (a sliver of it in the image, the rest beyond the
        // edge) gives a start pointing along the border, which may be the way the rope leaves
        // the image as well as the way it comes in: unless the track is the answer, the other
        // way is tried too (seed 33 image 170).
        let found = if s0.d.dot(&run.inward).abs() < 0.5
            && !found.as_ref().is_some_and(|f| f.2.settled())
        {
            let back = Section {
                l: s0.r,
                r: s0.l,
                d: -s0.d,
            };
            self.restart();
            let b = self.track_from_border(p0, run, back, reach0, &uncut);
            Self::better(found, b)
        } else {
            found
        };
        // That is the track unless every start at the border ended at once (or none began): a
        // rope leaving at a steep slant may have no whole section on its border run (each
        // one across the rope there meets the border, and the narrowest runs along it). It
        // is then started again a few widths in, where it is whole.
        if found
            .as_ref()
            .is_some_and(|f| !length_at_most(&f.2.path, 2.0 * self.w))
        {
            return found.map(with_untraced);
        }
        let Some(deep) = self.deeper_start(run, reach0, &uncut) else {
            return found.map(with_untraced);
        };
        // Its midline starts where the rope's line meets the border, or at the run's centre
        // where that is off the run.
        let exit = back_to_border(self.ch, deep.mid(), -deep.d);
        let start = if (exit - run.centre).norm() <= 0.5 * run.length + deep.width() {
            exit
        } else {
            run.centre
        };
        self.restart();
        let c = self.track_from_at(deep, start);
        Self::better(found, c).map(with_untraced)
    }

    /// An uncut section two to four widths in from a border run: on the line that far in,
    /// parallel to the border, the rope crossing it nearest the run's centre.
    fn deeper_start(
        &self,
        run: &BorderRun,
        reach: f64,
        uncut: &dyn Fn(&Section) -> bool,
    ) -> Option<Section> {
        let w = self.w;
        let along = perp(run.inward);
        [2.0, 3.0, 4.0].into_iter().find_map(|k| {
            let c = run.centre + run.inward * (k * w + 1.5);
            let (a, b) = self
                .runs_across(c, along, run.length + 2.0 * k * w)
                .into_iter()
                .min_by(|x, y| (x.0 + x.1).abs().total_cmp(&(y.0 + y.1).abs()))?;
            let q = c + along * (0.5 * (a + b));
            self.acquire_if(q, run.inward, 85f64.to_radians(), reach, uncut)
        })
    }

    /// Of two tracks with their ranks and untraced rope, the one that ranks higher, then
    /// is whole with nothing doubting it, then leaves less rope untraced (the first on a tie).
    fn better(
        a: Option<(i32, usize, Track)>,
        b: Option<(i32, usize, Track)>,
    ) -> Option<(i32, usize, Track)> {
        let key = |t: &(i32, usize, Track)| (t.0, t.2.settled(), -(t.1 as i64));
        match (a, b) {
            (Some(a), Some(b)) => Some(if key(&b) > key(&a) { b } else { a }),
            (a, b) => a.or(b),
        }
    }

    /// Tracks from the border's section `s0` at `p0`: stepping in by a width first.
    fn track_from_border(
        &mut self,
        p0: P2,
        run: &BorderRun,
        s0: Section,
        reach0: f64,
        uncut: &dyn Fn(&Section) -> bool,
    ) -> Option<(i32, usize, Track)> {
        self.w = s0.width().max(1.0);
        // Step in by a width, where the border no longer truncates the sections.
        let p1 = s0.mid() + s0.d * self.w.max(2.0);
        let s1 = self
            .acquire(p1, s0.d, 35f64.to_radians(), 2.0 * self.w + 2.0)
            .unwrap_or(s0);
        // Unless that lands in a crossing right at the entry: the section there is then much
        // wider than the rope at the border, and tracking starts from the border's section
        // instead, meeting the crossing as a blob. The border's section is measured among
        // those the image border does not cut short (a cut one is narrower than the rope
        // whatever its direction, tilted ones most, so the narrowest is often a cut one).
        // Both starts are tried then, the one a width in first (a wide section there may also
        // be a real photo's rope, darker and narrower at the image edge: there it tracks well
        // and is the only attempt), and the better track kept.
        let wide = |s: &Section| s1.width() > 1.25 * s.width() + 0.5;
        let at_border = if wide(&s0) {
            self.acquire_if(p0, run.inward, 80f64.to_radians(), reach0, uncut)
                .filter(wide)
        } else {
            None
        };
        let a = self.track_from(s1);
        // The second start: the uncut border section when the one a width in was wide and
        // the track from it is not the answer; else the border's own section when the track
        // ended at once (a thin rope in noise, its direction a width in measured far off).
        let retry = match at_border {
            Some(u) if !a.as_ref().is_some_and(|a| a.2.settled()) => Some(u),
            None if a
                .as_ref()
                .is_none_or(|a| length_at_most(&a.2.path, 2.0 * self.w)) =>
            {
                Some(s0)
            }
            _ => None,
        };
        let Some(second) = retry else { return a };
        self.restart();
        let b = self.track_from(second);
        Self::better(a, b)
    }

    /// Forgets the widths and the visits of the track before, for a track from another start.
    fn restart(&mut self) {
        self.widths.clear();
        self.forget_visits();
    }

    /// Tracks from the first section `s1` (a width in from the border, or on it) to the free
    /// end: the best track with its rank (free end 2, border 1, else 0), its untraced rope
    /// (pixels), and whether that is little enough to be the answer.
    fn track_from(&mut self, s1: Section) -> Option<(i32, usize, Track)> {
        // The midline starts on the border, on the line back along the rope's direction.
        let start = onto_border(self.ch, s1.mid(), -s1.d, 3.0 * s1.width().max(1.0));
        self.track_from_at(s1, start)
    }

    /// [`Tracker::track_from`] with the midline's first point given.
    fn track_from_at(&mut self, s1: Section, start: P2) -> Option<(i32, usize, Track)> {
        self.w = s1.width().max(1.0);
        let mut path = vec![start];
        self.bridged.clear();
        let mut blobs = Vec::new();
        let mut sec = s1;
        // Choices made at blobs, for going back when the track runs into traced rope again or
        // ends leaving rope untraced.
        let mut decisions: Vec<Decision> = Vec::new();
        let mut backtracks = 0usize;
        // The best finished track so far, with its untraced rope (pixels).
        // (rank, gap, track, touches: `usize::MAX` unless the track is whole.)
        let mut best: Option<(i32, usize, Track, usize)> = None;
        // Set when going back ended the rope inside a blob: that attempt is finished as it is.
        let mut ended = false;
        loop {
            let event = if std::mem::take(&mut ended) {
                Event::Ended
            } else {
                self.follow(&mut sec, &mut path)
            };
            let last = *path.last().unwrap_or(&start);
            // A finished attempt: (path, stop) to be judged.
            let done: Option<(Vec<P2>, Stop)> = match event {
                Event::Border => {
                    path.push(onto_border(self.ch, last, sec.d, 3.0 * self.w));
                    Some((std::mem::take(&mut path), Stop::Border(last)))
                }
                Event::Limit => Some((std::mem::take(&mut path), Stop::Lost(last))),
                Event::Ended => Some((std::mem::take(&mut path), Stop::FreeEnd)),
                Event::Retrace(k) => {
                    // A wrong turn at a blob before here: take the next choice at the latest
                    // blob that has one (depth first, a bounded number of times).
                    while decisions.last().is_some_and(|d| !d.open()) {
                        decisions.pop();
                    }
                    if backtracks < MAX_BACKTRACKS && !decisions.is_empty() {
                        backtracks += 1;
                        let i = decisions.len() - 1;
                        match self.take_alternative(&mut decisions, i, &mut path, &mut blobs) {
                            Some(s) => sec = s,
                            None => ended = true,
                        }
                        continue;
                    }
                    // Keep the path up to where it began to retrace.
                    path.truncate(k.max(1));
                    let at = *path.last().unwrap_or(&start);
                    Some((std::mem::take(&mut path), Stop::Retraced(at)))
                }
                Event::Blob => {
                    // The incoming direction from before the blob began to pull the edges.
                    let d0 = self
                        .direction_between(&path, 0.4 * self.w, 2.0 * self.w)
                        .unwrap_or(sec.d);
                    let kappa = self.curvature(&path);
                    match self.exit(last, d0, kappa, &path, 0.8 * self.w + 1.0, false) {
                        Exit::Continue(mut cands) => {
                            if self.demote.iter().any(|p| (p - last).norm() < 3.0 * self.w) {
                                cands.rotate_left(1);
                            }
                            let s = cands.remove(0);
                            decisions.push(Decision {
                                path_len: path.len(),
                                blobs_len: blobs.len(),
                                m0: last,
                                d0,
                                rest: cands,
                                end: true,
                                kappa,
                                rescan: true,
                                tried: Vec::new(),
                            });
                            let m = s.mid();
                            let from = path.len();
                            hermite(&mut path, last, d0, m, s.d);
                            self.bridged.push((from, path.len()));
                            blobs.push((last, m));
                            sec = s;
                            None
                        }
                        Exit::End => {
                            self.end_cap(&mut path, d0);
                            Some((std::mem::take(&mut path), Stop::FreeEnd))
                        }
                        // No clean way out, but the blob ahead is rope traced before: the free
                        // end lies on that strand (its way on, if any, is the traced strand's).
                        Exit::Ambiguous if self.earlier_rope(&path, last + d0 * (0.5 * self.w)) => {
                            self.end_cap(&mut path, d0);
                            Some((std::mem::take(&mut path), Stop::FreeEnd))
                        }
                        Exit::Ambiguous => Some((std::mem::take(&mut path), Stop::Lost(last))),
                    }
                }
            };
            let done = match done {
                Some(d) => Some(d),
                None if path.len() > self.max_points => {
                    let last = *path.last().unwrap_or(&start);
                    Some((std::mem::take(&mut path), Stop::Lost(last)))
                }
                None => None,
            };
            let Some((p, stop)) = done else { continue };
            // Judge the attempt: a track to the free end that leaves no rope untraced is the
            // answer; otherwise a wrong turn was taken somewhere, most likely at the blob
            // nearest the untraced rope (a skipped loop hangs off the crossing where it was
            // skipped), so its next continuation is tried, a bounded number of times.
            let can_go_back = decisions.iter().any(Decision::open);
            // (The last attempt is judged too when an earlier one was kept: it is compared
            // with that one, not taken as it is; and so is a track under 10 widths long: a
            // start set off the wrong way may end at once, and is compared with another
            // start's track.)
            let (gap, missed) = if can_go_back
                || stop != Stop::FreeEnd
                || best.is_some()
                || length_at_most(&p, 10.0 * self.w)
            {
                self.untraced(&p)
            } else {
                (0, Vec::new())
            };
            let rank = match stop {
                Stop::FreeEnd => 2,
                Stop::Border(_) => 1,
                _ => 0,
            };
            let tolerable = self.tolerable(gap);
            let attempt_path = p.clone();
            let track = self.finish(p, stop, blobs.clone());
            // A whole track can still have taken two V turns where the strands cross (both
            // passes of a crossing bent back into the arms on their own side): its two passes
            // then touch there without crossing, which a rope lying on the table does not do
            // away from its crossings. Such a track is kept, and the other choices near the
            // touch tried first; the first whole track without a touch is the answer.
            // (Two V turns take two passes of a blob: a track with fewer has none.) With a
            // depth image, a crossing the track makes where no strand lies on another, or a
            // strand lying on another where it makes none, counts as a touch too: the depth
            // shows every crossing, where the silhouette can pass one for a touch and the
            // touch test sees only the passes that come close without crossing.
            let touches = if rank == 2 && tolerable {
                let mut t = if track.blobs.len() < 2 {
                    Vec::new()
                } else {
                    self.touches(&track.path)
                };
                if let Some(judge) = self.judge {
                    t = judge(&track.path, track.width, t);
                }
                if t.is_empty() {
                    let track = Track {
                        whole: true,
                        ..track
                    };
                    return Some((rank, gap, track));
                }
                t
            } else {
                Vec::new()
            };
            let whole = rank == 2 && tolerable;
            let better = best.as_ref().is_none_or(|b| {
                let bw = b.0 == 2 && b.3 != usize::MAX;
                if whole != bw {
                    return whole;
                }
                if whole {
                    return touches.len() < b.3;
                }
                rank > b.0 || rank == b.0 && gap < b.1
            });
            if better {
                let t = if whole { touches.len() } else { usize::MAX };
                let mut track = track;
                if whole {
                    track.doubts = touches.clone();
                }
                best = Some((rank, gap, track, t));
            }
            let missed = if whole { touches } else { missed };
            // A whole track's touches are mended by another way out of a blob, or by ending
            // the rope inside one where what followed ran along rope traced before (a free end
            // lying on a strand): an end that leaves rope untraced never gives a better whole
            // track, and going back to such a blob would drop the choices made after it (the
            // blob where the passes were paired wrongly is often farther from the touch than
            // the blobs hopped through on the way to it, inside the merged strands). So a blob
            // still to be looked past again is looked past now, and a blob with no way out
            // left is gone back to only when ending the rope there leaves none untraced.
            if whole {
                for d in decisions.iter_mut().filter(|d| d.rest.is_empty() && d.end) {
                    let kept = &attempt_path[..d.path_len.min(attempt_path.len())];
                    if std::mem::take(&mut d.rescan) {
                        d.tried.push(self.trail(&attempt_path, d.path_len));
                        d.rest = self.rescan(d, kept);
                    }
                    if d.rest.is_empty() {
                        let mut ended = kept.to_vec();
                        self.end_cap(&mut ended, d.d0);
                        d.end = self.tolerable(self.untraced(&ended).0);
                    }
                }
            }
            // The open blob nearest the untraced rope or the touch; of blobs about as near
            // (within a width and a half), one with a way out still to take goes first:
            // looking past a blob again, or ending the rope there, drops the choices made
            // after it, and a later blob's untaken way out is then never tried.
            let open: Vec<(usize, f64)> = decisions
                .iter()
                .enumerate()
                .filter(|(_, d)| d.open())
                .map(|(i, d)| (i, nearest(&missed, d.m0)))
                .collect();
            let near_miss = open.iter().map(|o| o.1).fold(f64::INFINITY, f64::min);
            let way_left_near = |&(i, dist): &(usize, f64)| {
                !decisions[i].rest.is_empty() && dist <= near_miss + 1.5 * self.w
            };
            let target = open
                .iter()
                .min_by(|a, b| {
                    way_left_near(b)
                        .cmp(&way_left_near(a))
                        .then(a.1.total_cmp(&b.1))
                        .then(b.0.cmp(&a.0))
                })
                .map(|o| o.0);
            match target {
                Some(i) if backtracks < MAX_BACKTRACKS => {
                    backtracks += 1;
                    path = attempt_path;
                    match self.take_alternative(&mut decisions, i, &mut path, &mut blobs) {
                        Some(s) => sec = s,
                        None => ended = true,
                    }
                }
                _ => {
                    return best.map(|(rank, gap, mut track, touches)| {
                        track.whole = touches != usize::MAX;
                        (rank, gap, track)
                    });
                }
            }
        }
    }

    /// Goes back to decision `i` (dropping the later ones) and takes its next continuation:
    /// the path and blobs are cut back to where they stood there and joined to it. When the
    /// continuations are used up, the blob is looked past again from farther out (once) for
    /// ways out not taken yet; when there are none, the rope is ended inside the blob instead
    /// (the path capped there) and `None` is returned.
    fn take_alternative(
        &mut self,
        decisions: &mut Vec<Decision>,
        i: usize,
        path: &mut Vec<P2>,
        blobs: &mut Vec<(P2, P2)>,
    ) -> Option<Section> {
        decisions.truncate(i + 1);
        let trail = self.trail(path, decisions[i].path_len);
        let d = &mut decisions[i];
        d.tried.push(trail);
        path.truncate(d.path_len);
        blobs.truncate(d.blobs_len);
        self.forget_visits();
        let kept = path.len();
        self.bridged.retain(|r| r.0 < kept);
        if d.rest.is_empty() && std::mem::take(&mut d.rescan) {
            d.rest = self.rescan(d, path);
        }
        let d = &mut decisions[i];
        if d.rest.is_empty() {
            d.end = false;
            let d0 = d.d0;
            self.end_cap(path, d0);
            return None;
        }
        let s = d.rest.remove(0);
        let m = s.mid();
        let from = path.len();
        hermite(path, d.m0, d.d0, m, s.d);
        self.bridged.push((from, path.len()));
        blobs.push((d.m0, m));
        Some(s)
    }

    /// Whether `gap` untraced rope pixels are few enough for a track to be whole (stray
    /// pixels of the rope's outline and its ends, not a strand).
    fn tolerable(&self, gap: usize) -> bool {
        gap as f64 <= 3.0 * self.w * self.w + 20.0
    }

    /// The way out taken from the blob where the path stood at `from`: the path's first four
    /// widths of arc past there.
    fn trail(&self, path: &[P2], from: usize) -> Vec<P2> {
        let w = self.w;
        let mut acc = 0.0;
        path.get(from..)
            .unwrap_or(&[])
            .windows(2)
            .take_while(|s| {
                acc += (s[1] - s[0]).norm();
                acc < 4.0 * w
            })
            .map(|s| s[1])
            .collect()
    }

    /// The ways out of a blob whose continuations are used up, looked for again from two and
    /// a half widths out: the first look stops at the nearest radius where a strand comes
    /// clear, and inside a crossing (a few rope widths of merged strands, holes in the
    /// thresholded rope) that can be a short hop still inside the blob, whose strands ahead
    /// then look like no rope at all. Farther out the arms have separated. The ways out that
    /// lie along one already taken (within half a width of its first stretch) are left out,
    /// and where that leaves none the look goes on from past them, until it finds a way out
    /// not taken yet: a way out can be a hop still inside merged strands, or a thin rope's
    /// band (two strands side by side) that measures as one clean strand, which the first
    /// look took and which then ran along the strand traced before, while the true way out
    /// leaves the band farther on. (Each new way out is one more choice for the search, whose
    /// budget, `MAX_BACKTRACKS`, allows for them.)
    fn rescan(&self, d: &Decision, path: &[P2]) -> Vec<Section> {
        let w = self.w;
        let mut r0 = 2.5 * w + 1.0;
        while r0 <= 14.0 * w + 4.0 {
            let Exit::Continue(cands) = self.exit(d.m0, d.d0, d.kappa, path, r0, true) else {
                return Vec::new();
            };
            let farthest = cands
                .iter()
                .map(|s| (s.mid() - d.m0).norm())
                .fold(0.0, f64::max);
            let new: Vec<Section> = cands
                .into_iter()
                .filter(|s| d.tried.iter().all(|t| nearest(t, s.mid()) > 0.5 * w))
                .collect();
            if !new.is_empty() {
                return new;
            }
            r0 = farthest.max(r0) + 0.5 * w.max(2.0);
        }
        Vec::new()
    }

    /// Rope pixels of the traced rope's blob (the rope pixels joined to the path) farther than
    /// half a width and a pixel and a half from the path: how many, and up to 256 of them.
    fn untraced(&self, path: &[P2]) -> (usize, Vec<P2>) {
        use crate::geometry::{ceil_i64, floor_i64, round_i64};
        let (w, h) = (self.ch.width, self.ch.height);
        if path.is_empty() {
            return (0, Vec::new());
        }
        // One byte a pixel: near the path, and reached by the flood.
        const NEAR: u8 = 1;
        const SEEN: u8 = 2;
        let mut flags = vec![0u8; w * h];
        let rad = 0.5 * self.w + 1.5;
        // Discs every `gap` px of path, a little larger so together they cover the band.
        let gap = (0.5 * rad).max(0.7);
        let rad = (rad * rad + 0.25 * gap * gap).sqrt();
        let ri = ceil_i64(rad);
        let r2 = rad * rad;
        let mut last: Option<P2> = None;
        for (k, &p) in path.iter().enumerate() {
            if k + 1 < path.len() && last.is_some_and(|q| (q - p).norm() < gap) {
                continue;
            }
            last = Some(p);
            let cy = round_i64(p.y);
            // Each row of the disc is one span: fill it, no per-pixel distance test (only
            // `NEAR` is set yet, so filling is setting it).
            for y in (cy - ri).max(0)..=(cy + ri).min(h as i64 - 1) {
                let dy = y as f64 - p.y;
                let half = r2 - dy * dy;
                if half < 0.0 {
                    continue;
                }
                let half = half.sqrt();
                let x0 = ceil_i64(p.x - half).max(0);
                let x1 = floor_i64(p.x + half).min(w as i64 - 1);
                if x0 <= x1 {
                    let row = y as usize * w;
                    flags[row + x0 as usize..=row + x1 as usize].fill(NEAR);
                }
            }
        }
        // Flood the rope blob from the path's rope pixels (4-neighbours), depth first. The
        // stack holds (index, column): no division to find a pixel's neighbours.
        let (data, above) = (&self.ch.data, self.ch.rope_above());
        let mut stack: Vec<(usize, usize)> = Vec::new();
        // Seeded from every path point: every fourth would seed a path of a few points (a
        // start that met a blob at once) from its first only, on the border, which may not
        // be a rope pixel, and the flood would find nothing untraced.
        for p in path {
            let (x, y) = (round_i64(p.x), round_i64(p.y));
            if x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
                let i = y as usize * w + x as usize;
                if data[i] > above && flags[i] & SEEN == 0 {
                    flags[i] |= SEEN;
                    stack.push((i, x as usize));
                }
            }
        }
        // A path of a point or two on the border may have none on rope (it is extrapolated to
        // the image's edge): the flood is then seeded from the rope pixels next to it, and
        // with none there either, the path traced no rope and all of it is untraced.
        if stack.is_empty() {
            for (i, f) in flags.iter_mut().enumerate() {
                if *f & NEAR != 0 && data[i] > above {
                    *f |= SEEN;
                    stack.push((i, i % w));
                }
            }
        }
        if stack.is_empty() {
            let rope: Vec<usize> = (0..w * h).filter(|&i| data[i] > above).collect();
            let missed = rope
                .iter()
                .step_by(3)
                .take(256)
                .map(|&i| P2::new((i % w) as f64, (i / w) as f64))
                .collect();
            return (rope.len(), missed);
        }
        let (mut count, mut missed) = (0usize, Vec::new());
        let n = w * h;
        while let Some((i, x)) = stack.pop() {
            if flags[i] & NEAR == 0 {
                count += 1;
                if missed.len() < 256 && count % 3 == 1 {
                    missed.push(P2::new(x as f64, (i / w) as f64));
                }
            }
            // Right, left, down, up, as (in the image, index, column).
            for (ok, j, nx) in [
                (x + 1 < w, i + 1, x + 1),
                (x > 0, i.wrapping_sub(1), x.wrapping_sub(1)),
                (i + w < n, i + w, x),
                (i >= w, i.wrapping_sub(w), x),
            ] {
                if ok && flags[j] & SEEN == 0 && data[j] > above {
                    flags[j] |= SEEN;
                    stack.push((j, nx));
                }
            }
        }
        (count, missed)
    }

    /// Where a whole track's passes touch without crossing: points of the midline within 1.3
    /// widths of a stretch more than four widths of arc away, neither within 4.5 widths of a
    /// crossing (an intersection of the midline with an odd number of them, itself included,
    /// within 1.5 widths: a pair that close is weaving through one patch, not a crossing). Away from its crossings a
    /// rope lying on the table keeps clear of its other strands, and its free end too.
    fn touches(&self, path: &[P2]) -> Vec<P2> {
        let w = self.w.max(2.0);
        let n = path.len();
        if n < 4 {
            return Vec::new();
        }
        let cum = super::arc_lengths(path);
        // Points on a grid of 1.3-width cells (every other point: they are about a pixel
        // apart), as linked lists from each cell.
        let cell = 1.3 * w;
        let gw = (self.ch.width as f64 / cell) as usize + 1;
        let gh = (self.ch.height as f64 / cell) as usize + 1;
        let key = |p: &P2| {
            let cx = crate::geometry::floor_i64(p.x / cell).clamp(0, gw as i64 - 1);
            let cy = crate::geometry::floor_i64(p.y / cell).clamp(0, gh as i64 - 1);
            (cx, cy)
        };
        // A point goes on the grid once the query has moved four widths of arc past it, so
        // the grid holds only points far enough back along the path.
        let mut head = vec![u32::MAX; gw * gh];
        let mut next = vec![u32::MAX; n];
        let mut added = 0;
        // The close pairs of points far apart along the path, and the intersections of the
        // pieces next to the closest of them (every intersection of stretches more than four
        // widths apart is next to such a pair; nearer ones are small loops, cut out).
        let r2 = (1.3 * w) * (1.3 * w);
        let x2 = (0.6 * w + 2.0) * (0.6 * w + 2.0);
        let mut close: Vec<(usize, usize)> = Vec::new();
        let mut xs: Vec<(usize, usize, P2)> = Vec::new();
        for i in (0..n).step_by(2) {
            while added < i && cum[added] + 4.0 * w < cum[i] {
                let (cx, cy) = key(&path[added]);
                let c = cy as usize * gw + cx as usize;
                next[added] = head[c];
                head[c] = added as u32;
                added += 2;
            }
            let p = path[i];
            let (cx, cy) = key(&p);
            for y in (cy - 1).max(0)..=(cy + 1).min(gh as i64 - 1) {
                for x in (cx - 1).max(0)..=(cx + 1).min(gw as i64 - 1) {
                    let mut j = head[y as usize * gw + x as usize];
                    while j != u32::MAX {
                        let k = j as usize;
                        j = next[k];
                        let d2 = (path[k] - p).norm_squared();
                        if d2 >= r2 {
                            continue;
                        }
                        close.push((i, k));
                        if d2 >= x2 {
                            continue;
                        }
                        for a in i.saturating_sub(1)..(i + 1).min(n - 1) {
                            for b in k.saturating_sub(1)..(k + 1).min(n - 1) {
                                if xs.iter().any(|x| x.0 == a && x.1 == b) {
                                    continue;
                                }
                                if let Some((t, _)) = crate::geometry::segment_intersection(
                                    &path[a],
                                    &path[a + 1],
                                    &path[b],
                                    &path[b + 1],
                                ) {
                                    xs.push((a, b, path[a] + (path[a + 1] - path[a]) * t));
                                }
                            }
                        }
                    }
                }
            }
        }
        // Long pieces (the first, from the border, and a last one out to it) can cross
        // pieces with no point of theirs near: tested against every piece.
        for a in 0..n - 1 {
            if (path[a + 1] - path[a]).norm_squared() <= 4.0 {
                continue;
            }
            for b in 0..n - 1 {
                let (hi, lo) = (a.max(b), a.min(b));
                if cum[lo + 1] + 4.0 * w >= cum[hi] || xs.iter().any(|x| x.0 == hi && x.1 == lo) {
                    continue;
                }
                if let Some((t, _)) = crate::geometry::segment_intersection(
                    &path[a],
                    &path[a + 1],
                    &path[b],
                    &path[b + 1],
                ) {
                    xs.push((hi, lo, path[a] + (path[a + 1] - path[a]) * t));
                }
            }
        }
        let crossings: Vec<P2> = xs
            .iter()
            .filter(|a| xs.iter().filter(|b| (a.2 - b.2).norm() < 1.5 * w).count() % 2 == 1)
            .map(|a| a.2)
            .collect();
        let clear = |p: P2| crossings.iter().all(|c| (c - p).norm() >= 4.5 * w);
        let mut out: Vec<P2> = Vec::new();
        for (i, k) in close {
            let p = path[i];
            if clear(p) && clear(path[k]) && out.iter().all(|q| (q - p).norm() >= 2.0 * w) {
                out.push(p);
            }
        }
        out
    }

    /// Empties the visit grid (after going back): the kept path is registered again on the
    /// next check.
    fn forget_visits(&mut self) {
        self.visits.fill(u32::MAX);
        self.cum.clear();
        self.retrace_run = 0.0;
    }

    fn finish(&self, path: Vec<P2>, stop: Stop, blobs: Vec<(P2, P2)>) -> Track {
        let path = smooth(&remove_small_loops(path, 4.0 * self.w));
        let path = self.off_the_border(path);
        let path = if matches!(stop, Stop::Border(_)) {
            let mut back = path;
            back.reverse();
            let mut p = self.off_the_border(back);
            p.reverse();
            p
        } else {
            path
        };
        let mut ws = self.widths.clone();
        let width = if ws.is_empty() {
            self.w
        } else {
            let k = ws.len() / 2;
            ws.select_nth_unstable_by(k, |a, b| a.total_cmp(b));
            ws[k] as f64
        };
        Track {
            path,
            stop,
            width,
            blobs,
            whole: false,
            doubts: Vec::new(),
            untraced: 0,
        }
    }

    /// The path without a leading stretch along the image border. A rope leaving the image at
    /// a shallow angle shows only a sliver of itself along the edge, its midline beyond it,
    /// and the sliver traced is the rope's edge, not its middle (a whole rope width off). The
    /// path then starts where its midline first lies half a width inside the image, continued
    /// straight back to the border along its direction there. A stretch of under two widths
    /// (a rope entering at more than about 15 degrees) is kept as it is, and so is one whose
    /// straight continuation would meet the border more than four widths away.
    fn off_the_border(&self, path: Vec<P2>) -> Vec<P2> {
        let (wx, wy) = ((self.ch.width - 1) as f64, (self.ch.height - 1) as f64);
        let inside = |p: &P2| p.x.min(p.y).min(wx - p.x).min(wy - p.y);
        let Some(k) = path.iter().position(|p| inside(p) >= 0.5 * self.w) else {
            return path;
        };
        if k == 0 || super::length(&path[..=k]) <= 2.0 * self.w {
            return path;
        }
        let Some(ahead) = path[k..]
            .iter()
            .find(|q| (**q - path[k]).norm() >= self.w.max(2.0))
        else {
            return path;
        };
        let d = (*ahead - path[k]).normalize();
        let start = back_to_border(self.ch, path[k], -d);
        if (start - path[k]).norm() > 4.0 * self.w {
            return path;
        }
        let mut out = Vec::with_capacity(path.len() - k + 1);
        out.push(start);
        out.extend_from_slice(&path[k..]);
        out
    }

    /// Parallel edge tracking until something other than plain rope is met.
    fn follow(&mut self, sec: &mut Section, path: &mut Vec<P2>) -> Event {
        let h = 1.0;
        let mut last_emit = *path.last().unwrap_or(&sec.mid());
        let mut good = 0usize;
        let mut iterations = 0usize;
        loop {
            iterations += 1;
            if iterations > 4 * self.max_points {
                return Event::Limit;
            }
            let m = sec.mid();
            let nl = perp(sec.d);
            let adv_left = (sec.l - m).dot(&sec.d) <= (sec.r - m).dot(&sec.d);
            let (e, nout) = if adv_left { (sec.l, nl) } else { (sec.r, -nl) };
            let w = self.w;
            let ahead = e + sec.d * h;
            let snapped = self.snap(ahead, nout, 0.45 * w + 1.0, 0.6 * w + 1.0);
            let q = match snapped {
                Snap::At(q) => q,
                // The channel fades to background over the last half pixel of the image, so
                // an edge stepping into that band finds no rope before the midline has left
                // the image: that is the rope running out of view, not a blob or an end.
                Snap::Gone if !self.ch.contains_inset(ahead, 0.5) => return Event::Border,
                Snap::Open | Snap::Gone => return Event::Blob,
            };
            if adv_left {
                sec.l = q;
            } else {
                sec.r = q;
            }
            let width = sec.width();
            if width > 1.45 * w + 1.0 || width < 0.45 * w {
                return Event::Blob;
            }
            let m2 = sec.mid();
            if !self.ch.contains(m2) {
                return Event::Border;
            }
            // Only forward progress makes a midpoint: a midline that steps back would cross
            // itself in the graph.
            if (m2 - last_emit).dot(&sec.d) >= 0.6 {
                // A midpoint counts once the section is about perpendicular to the rope.
                let skew = (sec.r - sec.l).dot(&sec.d).abs();
                if skew < 1.5 {
                    path.push(m2);
                    last_emit = m2;
                    good += 1;
                    if let Some(k) = self.retracing(path) {
                        return Event::Retrace(k);
                    }
                    if good > 2 && (0.7 * w..1.3 * w).contains(&width) {
                        self.widths.push(width as f32);
                        self.w = 0.97 * self.w + 0.03 * width;
                    }
                    if let Some(d) = self.direction(path, (0.5 * w).max(3.0)) {
                        sec.d = d;
                    }
                }
            }
            if path.len() > self.max_points {
                return Event::Limit;
            }
        }
    }

    /// Direction of the midline over its last `span` pixels.
    fn direction(&self, path: &[P2], span: f64) -> Option<V2> {
        let last = *path.last()?;
        let mut acc = 0.0;
        for k in (0..path.len() - 1).rev() {
            acc += (path[k + 1] - path[k]).norm();
            if acc >= span {
                let d = last - path[k];
                return (d.norm() > 1e-9).then(|| d / d.norm());
            }
        }
        None
    }

    /// Direction of the midline from `far` to `near` pixels of arc before its end.
    fn direction_between(&self, path: &[P2], near: f64, far: f64) -> Option<V2> {
        let n = path.len();
        if n < 2 {
            return None;
        }
        let (mut acc, mut a, mut b) = (0.0, None, None);
        for k in (0..n - 1).rev() {
            acc += (path[k + 1] - path[k]).norm();
            if b.is_none() && acc >= near {
                b = Some(path[k]);
            }
            if acc >= far {
                a = Some(path[k]);
                break;
            }
        }
        let a = a.unwrap_or(path[0]);
        let d = b? - a;
        (d.norm() > 1e-9).then(|| d / d.norm())
    }

    /// Mean curvature (rad/px, counterclockwise in image axes positive) over the last two
    /// rope widths, clamped so a prediction never bends tighter than the rope can.
    fn curvature(&self, path: &[P2]) -> f64 {
        let span = 1.2 * self.w;
        let n = path.len();
        if n < 3 {
            return 0.0;
        }
        // Find points one and two spans back.
        let mut acc = 0.0;
        let mut idx = Vec::new();
        for k in (0..n - 1).rev() {
            acc += (path[k + 1] - path[k]).norm();
            if idx.is_empty() && acc >= span || idx.len() == 1 && acc >= 2.0 * span {
                idx.push(k);
            }
            if idx.len() == 2 {
                break;
            }
        }
        if idx.len() < 2 {
            return 0.0;
        }
        let (a, b, c) = (path[idx[1]], path[idx[0]], path[n - 1]);
        let (u, v) = (b - a, c - b);
        let turn = (u.x * v.y - u.y * v.x).atan2(u.dot(&v));
        let k = turn / (0.5 * (u.norm() + v.norm())).max(1e-9);
        let kmax = 1.0 / (2.0 * self.w);
        k.clamp(-kmax, kmax)
    }

    /// Looks past a blob for the continuation, on arcs from radius `r0` out.
    ///
    /// A way out that runs along rope traced before, the same way (`runs_along`), is no
    /// new rope: most often it is the waist of a shallow crossing with that rope, at the end
    /// of a band of two strands side by side, and the way on lies farther out. So where every
    /// way out at the nearest clear radius runs along traced rope, the look goes on farther,
    /// and a way out found there goes first (seed 6 image 42: a loop hung off both ends of
    /// a band was skipped, as following the waist ran along the band's first pass and the
    /// blob had no other way out). The ways along traced rope are kept as later choices, and
    /// taken when nothing else is found (the second pass of a band whose strands overlap
    /// does run along the first), and they go after the other ways out at one radius too.
    /// With `shun_traced` (looking past a blob again, its first ways out having failed) they
    /// are left out.
    fn exit(&self, m0: P2, d0: V2, kappa: f64, path: &[P2], r0: f64, shun_traced: bool) -> Exit {
        let w = self.w;
        let th = self.ch.threshold;
        let window = 80f64.to_radians();
        let mut r = r0;
        let r_max = 14.0 * w + 4.0;
        // The best strand seen while the predicted one was still merged: used when the blob
        // never resolves (a fallback, so tracking goes on rather than stopping).
        let mut fallback: Option<(f64, Section)> = None;
        // The ways out at the first radius where all of them ran along rope traced before
        // (the same way): the waist of a crossing with that rope, most often, whose true way
        // out lies farther on; they go after any way out found farther out.
        let mut along: Vec<Section> = Vec::new();
        while r <= r_max {
            // The chord of a constant-curvature arc turns by half the arc's turn; never
            // predict more than 35°, whatever the curvature estimate.
            let pred = (kappa * r * 0.5).clamp(-0.6, 0.6);
            let centre = rot(d0, pred);
            let da = (0.7 / r).min(0.05);
            let k = (window / da).ceil() as i32;
            // Runs of rope along the arc: (first index, last index).
            let mut runs: Vec<(i32, i32)> = Vec::new();
            let mut open: Option<i32> = None;
            for i in -k..=k {
                let p = m0 + rot(centre, i as f64 * da) * r;
                let inside = self.ch.contains(p) && self.ch.sample(p) > th;
                match (inside, open) {
                    (true, None) => open = Some(i),
                    (false, Some(s)) => {
                        runs.push((s, i - 1));
                        open = None;
                    }
                    _ => {}
                }
            }
            if let Some(s) = open {
                runs.push((s, k));
            }
            runs.retain(|&(a, b)| (b - a + 1) as f64 * da * r >= 0.3 * w);
            if runs.is_empty() {
                // Nothing ahead: the rope ended (possibly on top of another strand), unless
                // a way out along traced rope was seen nearer.
                if !along.is_empty() {
                    return Exit::Continue(along);
                }
                return Exit::End;
            }
            // The run nearest the predicted direction: while it is still merged with another
            // strand, the blob has not been passed yet.
            let dist = |&(a, b): &(i32, i32)| {
                if a <= 0 && b >= 0 {
                    0
                } else {
                    a.abs().min(b.abs())
                }
            };
            let clean = |&(a, b): &(i32, i32)| {
                a > -k && b < k && (b - a + 1) as f64 * da * r <= 1.6 * w + 1.0
            };
            let Some(nearest) = runs.iter().min_by_key(|run| dist(run)) else {
                r += 0.5 * w.max(2.0);
                continue;
            };
            let resolved = clean(nearest);
            if resolved || r >= 3.0 * w {
                // Every clean strand here is a candidate; the continuation is the one joined to
                // the incoming rope with the least bending (mBEST's criterion).
                let mut cands: Vec<(f64, Section)> = Vec::new();
                for run in runs.iter().filter(|run| clean(run)) {
                    let (a, b) = *run;
                    let mid = (a + b) as f64 * 0.5 * da;
                    let chord = rot(centre, mid);
                    if chord.dot(&d0) < 0.2 {
                        continue;
                    }
                    let p = m0 + chord * r;
                    let Some(s) = self.acquire(p, chord, 35f64.to_radians(), 1.5 * w + 2.0) else {
                        continue;
                    };
                    let sw = s.width();
                    if !(0.6 * w..1.4 * w + 1.0).contains(&sw)
                        || s.d.dot(&chord) <= 0.0
                        || retraces(path, s.mid(), s.d, 0.8 * w)
                        || self.off_rope(m0, d0, s.mid(), s.d) > w
                        || self.waist(&s)
                    {
                        continue;
                    }
                    cands.push((bending(m0, d0, s.mid(), s.d), s));
                }
                cands.sort_by(|a, b| a.0.total_cmp(&b.0));
                if resolved {
                    self.pair_arms(m0, path, &mut cands);
                }
                let runs_along =
                    |c: &(f64, Section)| self.runs_along(path, c.1.mid(), c.1.d, 0.5 * w);
                if shun_traced {
                    cands.retain(|c| !runs_along(c));
                }
                if resolved && !cands.is_empty() {
                    if cands.iter().all(runs_along) {
                        if along.is_empty() {
                            along = cands.into_iter().map(|c| c.1).collect();
                        }
                        r += 0.5 * w.max(2.0);
                        continue;
                    }
                    let (free, on): (Vec<_>, Vec<_>) =
                        cands.into_iter().partition(|c| !runs_along(c));
                    let mut out: Vec<Section> = free.into_iter().chain(on).map(|c| c.1).collect();
                    out.extend(along);
                    return Exit::Continue(out);
                }
                if let Some(&(e, s)) = cands.first()
                    && fallback.as_ref().is_none_or(|f| e < f.0)
                {
                    fallback = Some((e, s));
                }
            }
            r += 0.5 * w.max(2.0);
        }
        if !along.is_empty() {
            return Exit::Continue(along);
        }
        match fallback {
            Some((_, s)) => Exit::Continue(vec![s]),
            None => Exit::Ambiguous,
        }
    }

    /// Whether `s` is the waist of an X, not a way out of its blob: where two thin strands
    /// cross at a shallow angle their union along the bisector is little wider than one
    /// strand, so a section there passes for clean, and the track, turned onto the bisector,
    /// left the X by whichever arm ahead bent least from it (often the other strand's: a V).
    /// A waist is somewhat wider than the rope (a width and a tenth or more; a true way out
    /// measures the rope's width); two widths ahead the arms have not parted yet (the rope
    /// there is wider than one strand: at crossings of about 30–40°, with the camera's blur
    /// joining the arms' near edges); and four widths ahead they have, into two strands about
    /// equally far either side of the axis. (A band of two strands side by side stays merged,
    /// and a strand leaving a loop at a tangent has both strands on one side: sections of
    /// those are ways on.)
    fn waist(&self, s: &Section) -> bool {
        let w = self.w;
        if s.width() <= 1.1 * w {
            return false;
        }
        // Two widths ahead: rope, and wider than one strand (the arms not yet parted).
        let ahead = s.mid() + s.d * (2.0 * w);
        if !(self.ch.contains(ahead) && self.ch.sample(ahead) > self.ch.threshold)
            || self
                .section(ahead, s.d, 1.5 * w + 2.0)
                .is_some_and(|a| a.width() <= 1.4 * w + 1.0)
        {
            return false;
        }
        // Four widths ahead: two strands about equally far either side of the axis (the
        // arms of an X about its bisector), parted by a gap.
        let far = self.runs_across(s.mid() + s.d * (4.0 * w), perp(s.d), 3.0 * w);
        let centre = |&(a, b): &(f64, f64)| 0.5 * (a + b);
        far.len() == 2
            && far.iter().all(|&(a, b)| b - a <= 1.6 * w + 1.0)
            && (centre(&far[0]) + centre(&far[1])).abs()
                <= 0.35 * (centre(&far[1]) - centre(&far[0]))
            && far[1].0 - far[0].1 >= 0.5 * w
    }

    /// The runs of rope (at least 0.4 widths long) along `p + t·n` for |t| ≤ `half`, as
    /// (first t, last t); none when rope runs on past the far end.
    fn runs_across(&self, p: P2, n: V2, half: f64) -> Vec<(f64, f64)> {
        let th = self.ch.threshold;
        let rope = |q: P2| self.ch.contains(q) && self.ch.sample(q) > th;
        let mut runs = Vec::new();
        let mut open: Option<f64> = None;
        let mut t = -half;
        while t <= half {
            match (rope(p + n * t), open) {
                (true, None) => open = Some(t),
                (false, Some(a)) => {
                    runs.push((a, t));
                    open = None;
                }
                _ => {}
            }
            t += 0.5;
        }
        if open.is_some() {
            return Vec::new();
        }
        runs.retain(|&(a, b)| b - a >= 0.4 * self.w);
        runs
    }

    /// How much of the midline through a blob, the cubic Hermite from `a` (direction `da`) to
    /// `b` (direction `db`), lies off the rope (px): a way out of a blob is reached through
    /// the blob. Looking past a blob on wide arcs also meets other strands across the
    /// background (a free end lying on a strand, with rope beyond the gap ahead), and joining
    /// one would draw the midline over the table. Holes in the thresholded rope inside a
    /// crossing are shorter than a width.
    fn off_rope(&self, a: P2, da: V2, b: P2, db: V2) -> f64 {
        let mut pts = vec![a];
        hermite(&mut pts, a, da, b, db);
        pts.windows(2)
            .filter(|s| !self.ch.inside(P2::from((s[0].coords + s[1].coords) * 0.5)))
            .map(|s| (s[1] - s[0]).norm())
            .sum()
    }

    /// Rope arms leaving a blob: where a circle of `radius` about `c` meets rope, each as a
    /// section directed outward. Empty when the circle still runs along merged rope.
    fn arms(&self, c: P2, radius: f64) -> Vec<Section> {
        let w = self.w;
        let th = self.ch.threshold;
        let da = (0.7 / radius).min(0.05);
        let n = (std::f64::consts::TAU / da).ceil() as usize;
        let da = std::f64::consts::TAU / n as f64;
        let at = |i: usize| rot(V2::new(1.0, 0.0), i as f64 * da);
        let inside: Vec<bool> = (0..n)
            .map(|i| {
                let p = c + at(i) * radius;
                self.ch.contains(p) && self.ch.sample(p) > th
            })
            .collect();
        let Some(first_out) = inside.iter().position(|&b| !b) else {
            return Vec::new();
        };
        let mut arms = Vec::new();
        let mut k = 0;
        while k < n {
            if !inside[(first_out + k) % n] {
                k += 1;
                continue;
            }
            let a = k;
            while k < n && inside[(first_out + k) % n] {
                k += 1;
            }
            let len = (k - a) as f64 * da * radius;
            if len < 0.3 * w {
                continue;
            }
            if len > 2.5 * w + 2.0 {
                return Vec::new();
            }
            let mid = first_out as f64 + (a + k - 1) as f64 * 0.5;
            let dir = rot(V2::new(1.0, 0.0), mid * da);
            let p = c + dir * radius;
            let Some(mut s) = self.acquire(p, dir, 50f64.to_radians(), 1.5 * w + 2.0) else {
                return Vec::new();
            };
            if !(0.6 * w..1.4 * w + 1.0).contains(&s.width()) {
                return Vec::new();
            }
            if s.d.dot(&dir) < 0.0 {
                s.d = -s.d;
                std::mem::swap(&mut s.l, &mut s.r);
            }
            arms.push(s);
        }
        arms
    }

    /// Orders the continuations at a crossing by the pairing of all four arms (mBEST): the
    /// incoming arm joins one arm and the two arms left join each other, and the pairing with
    /// the least total bending wins. Choosing by the incoming strand's bending alone, or among
    /// the strands seen first on the look-ahead arcs, takes a V (a bounce onto the other
    /// strand) whenever the crossing is shallow: the other strand's near arm separates from
    /// the blob before the incoming strand's own continuation does, and a path that bounces
    /// at every pass of a crossing covers the rope as well as the right one, so nothing later
    /// tells it apart. Two strands touching is not what a crossing looks like; an X is.
    ///
    /// The arms are looked for on circles about the blob (between where it was entered and
    /// the candidates), growing from the candidates' distance to 3.5 widths, until exactly
    /// four separate rope runs are seen; the candidates are then the three arms other than
    /// the incoming one, best pairing first, followed by any earlier candidate that is not
    /// one of them (kept for going back). Left as it was unless four arms are seen.
    fn pair_arms(&self, m0: P2, path: &[P2], cands: &mut Vec<(f64, Section)>) {
        let w = self.w;
        if cands.is_empty() {
            return;
        }
        let mean = cands.iter().fold(V2::zeros(), |a, c| a + c.1.mid().coords) / cands.len() as f64;
        let c = m0 + (P2::from(mean) - m0) * 0.5;
        let mut radius = (cands.iter().map(|k| (k.1.mid() - c).norm()).sum::<f64>()
            / cands.len() as f64
            + 0.25 * w)
            .max(1.2 * w);
        let arms = loop {
            let arms = self.arms(c, radius);
            if arms.len() == 4 {
                break arms;
            }
            radius += 0.5 * w.max(2.0);
            if radius > 3.5 * w + 2.0 {
                return;
            }
        };
        let unit = |v: V2| v / v.norm().max(1e-9);
        // The incoming arm: the one in the direction back to where the blob was entered. Where
        // the blob was entered within a width of the circle's centre, that direction says
        // little (it may point between two arms, or at the other strand's), and the incoming
        // arm is the one on the rope just traced, which the path's last six widths of arc run
        // along.
        let back = unit(m0 - c);
        let toward = |i: usize| unit(arms[i].mid() - c).dot(&back);
        let Some(mut inc) = (0..4).max_by(|&i, &j| toward(i).total_cmp(&toward(j))) else {
            return;
        };
        // Whether the circle's order is no guide (see below).
        let mut by_bending = false;
        if (m0 - c).norm() < w {
            let tail = &path[arc_back(path, 6.0 * w)..];
            let off_tail = |i: usize| nearest(tail, arms[i].mid());
            if let Some(on) = (0..4).min_by(|&i, &j| off_tail(i).total_cmp(&off_tail(j)))
                && off_tail(on) <= w
            {
                by_bending = on != inc;
                inc = on;
            }
        } else if toward(inc) < 0.5 {
            return;
        }
        let join = |a: &Section, b: &Section| {
            bending(a.mid(), -a.d, b.mid(), b.d).min(bending(b.mid(), -b.d, a.mid(), a.d))
        };
        // The arms come in order round the circle, so the arm opposite the incoming one is
        // the pairing whose two strands cross: it goes first whatever the bending says (at a
        // shallow crossing of curving strands the three pairings bend about equally, and the
        // arm directions measured two widths out are too rough to tell them apart). Not where
        // the two readings of the incoming arm disagree: the blob, entered at its centre, is
        // then a long merge (two strands side by side, which keep to their own sides, or a
        // crossing inside such a band), whose arms come round the circle in the same order
        // as an X's, and the least bending decides.
        let opposite = (inc + 2) % 4;
        let mut paired: Vec<(f64, Section)> = (0..4)
            .filter(|&j| {
                // Tested a width further out: next to the patch the traced strand through it
                // is within reach of every arm.
                let (a, d) = (arms[j].mid(), arms[j].d);
                j != inc && !retraces(path, a + d * w, d, 0.8 * w)
            })
            .map(|j| {
                let rest: Vec<usize> = (0..4).filter(|&k| k != inc && k != j).collect();
                let cost = join(&arms[inc], &arms[j]) + join(&arms[rest[0]], &arms[rest[1]]);
                (
                    if j == opposite && !by_bending && !self.bending_first {
                        -1.0
                    } else {
                        cost
                    },
                    arms[j],
                )
            })
            .collect();
        if paired.is_empty() {
            return;
        }
        paired.sort_by(|a, b| a.0.total_cmp(&b.0));
        // Earlier candidates along none of the arms stay as later choices.
        for k in cands.drain(..) {
            let dir = unit(k.1.mid() - c);
            if paired.iter().all(|p| unit(p.1.mid() - c).dot(&dir) < 0.8) {
                paired.push((f64::INFINITY, k.1));
            }
        }
        *cands = paired;
    }

    /// Whether a section at `p` heading along `d` lies on rope traced before, heading the
    /// same way: within `within` of a measured midline point (not one drawn through a blob)
    /// of the path up to four widths of arc back.
    ///
    /// Where the path's arc lengths are registered (`retracing`), the scan hops over points
    /// that cannot come within reach: those less arc away from a far point than it is out of
    /// reach.
    fn runs_along(&self, path: &[P2], p: P2, d: V2, within: f64) -> bool {
        let w2 = within * within;
        let end = self.earlier_end(path);
        let drawn = |k: usize| self.bridged.iter().any(|r| r.0 <= k && k < r.1);
        let cum = (self.cum.len() >= end).then(|| &self.cum[..end]);
        let mut k = 1;
        while k < end {
            let d2 = (path[k] - p).norm_squared();
            if d2 < w2 {
                if !drawn(k) && !drawn(k - 1) {
                    let t = path[k] - path[k - 1];
                    if t.norm() > 1e-9 && t.dot(&d) / t.norm() > 0.8 {
                        return true;
                    }
                }
                k += 1;
                continue;
            }
            let out_of_reach = d2.sqrt() - within;
            k = match cum {
                Some(cum) if out_of_reach > 2.0 => {
                    let target = cum[k] + out_of_reach;
                    cum.partition_point(|&c| c < target).max(k + 1)
                }
                _ => k + 1,
            };
        }
        false
    }

    /// Index of the last path point more than four widths of arc before the end: the points
    /// up to there are rope traced before, not the stretch that just arrived.
    fn earlier_end(&self, path: &[P2]) -> usize {
        arc_back(path, 4.0 * self.w)
    }

    /// Whether `p` lies on rope traced before (within a width and a half of its midline).
    fn earlier_rope(&self, path: &[P2], p: P2) -> bool {
        let k = self.earlier_end(path);
        nearest(&path[..k], p) < 1.5 * self.w
    }

    /// Puts the free end of the midline half a width inside the rope's tip (the centre of the
    /// end cap), where a round-capped rope of this width ends at the tip. An end lying on a
    /// strand traced before, within half a width of its midline, is put a third of a width
    /// past that midline: the end's cap is then inside the strand's silhouette wherever on
    /// its middle it lies, so the image cannot tell, and a rope end that reaches onto a
    /// strand's middle is taken to cross it (a crossing with the end just past it, not a
    /// touch: what the image shows is rope reaching the strand's far edge).
    fn end_cap(&self, path: &mut Vec<P2>, d0: V2) {
        self.end_cap_at_tip(path, d0);
        let n = path.len();
        if n < 2 {
            return;
        }
        let end = path[n - 1];
        let w = self.w;
        let k = self.earlier_end(path);
        let (a, b) = (end - d0 * (0.5 * w), end + d0 * (0.5 * w));
        let hit = path[..=k.min(n - 1)].windows(2).find_map(|s| {
            crate::geometry::segment_intersection(&a, &b, &s[0], &s[1]).map(|(t, _)| t)
        });
        if let Some(t) = hit {
            let x = a + (b - a) * t;
            let target = x + d0 * (w / 3.0);
            if (target - end).dot(&d0) > 0.0 {
                path.push(target);
            }
        }
    }

    fn end_cap_at_tip(&self, path: &mut Vec<P2>, d0: V2) {
        let Some(&last) = path.last() else { return };
        let mut t = 0.0;
        while t < 3.0 * self.w && self.ch.contains(last + d0 * t) && self.ch.inside(last + d0 * t) {
            t += 0.5;
        }
        let tip_t = t - 0.25;
        let target = tip_t - 0.5 * self.w;
        if target > 0.5 {
            let mut s = 1.0;
            while s < target {
                path.push(last + d0 * s);
                s += 1.0;
            }
            path.push(last + d0 * target);
        } else if target < 0.0 {
            // Trim back along the path by the overshoot.
            let mut need = -target;
            while path.len() > 2 && need > 0.0 {
                let n = path.len();
                let seg = (path[n - 1] - path[n - 2]).norm();
                if seg <= need {
                    path.pop();
                    need -= seg;
                } else {
                    let dir = (path[n - 2] - path[n - 1]) / seg;
                    path[n - 1] += dir * need;
                    need = 0.0;
                }
            }
        }
    }
}

enum Event {
    Blob,
    Border,
    Limit,
    /// Running along traced rope again from this path index.
    Retrace(usize),
    /// Going back ended the rope inside a blob.
    Ended,
}

enum Exit {
    /// The candidate continuations, least bending first.
    Continue(Vec<Section>),
    End,
    Ambiguous,
}

/// Whether the polyline's arc length is at most `len`.
fn length_at_most(path: &[P2], len: f64) -> bool {
    let mut acc = 0.0;
    for s in path.windows(2) {
        acc += (s[1] - s[0]).norm();
        if acc > len {
            return false;
        }
    }
    true
}

/// Index of the last point of the polyline more than `len` of arc before its end (0 when
/// it is no longer).
fn arc_back(path: &[P2], len: f64) -> usize {
    let mut k = path.len().saturating_sub(1);
    let mut acc = 0.0;
    while k > 0 && acc < len {
        acc += (path[k] - path[k - 1]).norm();
        k -= 1;
    }
    k
}

/// Distance from `p` to the nearest of `pts` (infinite when there are none).
fn nearest(pts: &[P2], p: P2) -> f64 {
    pts.iter()
        .map(|q| (q - p).norm_squared())
        .fold(f64::INFINITY, f64::min)
        .sqrt()
}

/// Where the ray `p + t·d` (t ≥ 0) leaves the image rectangle, or, when that is more than
/// `reach` away, the nearest point of the border: a rope's direction measured at the image
/// edge can run nearly along it (a rope leaving at a slant, its section cut by the border),
/// and the ray then meets the border far away, joining the midline to it by a long straight
/// line over the table.
fn onto_border(ch: &Channel, p: P2, d: V2, reach: f64) -> P2 {
    let q = back_to_border(ch, p, d);
    if (q - p).norm() <= reach {
        return q;
    }
    let (wx, wy) = ((ch.width - 1) as f64, (ch.height - 1) as f64);
    let sides = [
        (p.x, P2::new(0.0, p.y)),
        (wx - p.x, P2::new(wx, p.y)),
        (p.y, P2::new(p.x, 0.0)),
        (wy - p.y, P2::new(p.x, wy)),
    ];
    let nearest = sides
        .iter()
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map_or(q, |s| s.1);
    P2::new(nearest.x.clamp(0.0, wx), nearest.y.clamp(0.0, wy))
}

/// Where the ray `p + t·d` (t ≥ 0) leaves the image rectangle.
fn back_to_border(ch: &Channel, p: P2, d: V2) -> P2 {
    let (wx, wy) = ((ch.width - 1) as f64, (ch.height - 1) as f64);
    let mut t = f64::INFINITY;
    if d.x > 1e-9 {
        t = t.min((wx - p.x) / d.x);
    } else if d.x < -1e-9 {
        t = t.min(-p.x / d.x);
    }
    if d.y > 1e-9 {
        t = t.min((wy - p.y) / d.y);
    } else if d.y < -1e-9 {
        t = t.min(-p.y / d.y);
    }
    if !t.is_finite() || t < 0.0 {
        return p;
    }
    let q = p + d * t;
    P2::new(q.x.clamp(0.0, wx), q.y.clamp(0.0, wy))
}

/// Appends a cubic Hermite curve from `a` (direction `da`) to `b` (direction `db`), ~1 px
/// apart, ending at `b`.
fn hermite(path: &mut Vec<P2>, a: P2, da: V2, b: P2, db: V2) {
    let len = (b - a).norm();
    let n = len.ceil().max(1.0) as usize;
    let (ta, tb) = (da * len, db * len);
    for i in 1..=n {
        let t = i as f64 / n as f64;
        let (t2, t3) = (t * t, t * t * t);
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        path.push(P2::from(
            a.coords * h00 + ta * h10 + b.coords * h01 + tb * h11,
        ));
    }
}

/// Appends `p` to a polyline and its arc length (from the first point) to `arc`.
fn push_with_arc(out: &mut Vec<P2>, arc: &mut Vec<f64>, p: P2) {
    let a = match (out.last(), arc.last()) {
        (Some(q), Some(s)) => s + (p - q).norm(),
        _ => 0.0,
    };
    out.push(p);
    arc.push(a);
}

/// Cuts the loop closed where the newest piece meets piece `k` (points `k - 2`, `k - 1`) at
/// `q`: the points after `k - 2` go, and the path runs on through `q` to the newest point.
fn cut_loop(out: &mut Vec<P2>, arc: &mut Vec<f64>, k: usize, q: P2) {
    let Some(&b) = out.last() else { return };
    out.truncate(k - 1);
    arc.truncate(k - 1);
    push_with_arc(out, arc, q);
    push_with_arc(out, arc, b);
}

/// Cuts out loops shorter than `max_len` pixels: a rope cannot cross itself within a few
/// widths of arc, so such a loop is a tracking wobble, not a crossing.
fn remove_small_loops(path: Vec<P2>, max_len: f64) -> Vec<P2> {
    let mut out: Vec<P2> = Vec::with_capacity(path.len());
    // Arc length up to each point of `out`, kept alongside (no square roots in the search).
    let mut arc: Vec<f64> = Vec::with_capacity(path.len());
    let push = push_with_arc;
    for p in path {
        push(&mut out, &mut arc, p);
        let n = out.len();
        if n < 4 {
            continue;
        }
        let (a, b) = (out[n - 2], out[n - 1]);
        let reach = (b - a).norm();
        let mut k = n - 2;
        while k >= 2 {
            if arc[n - 2] - arc[k - 1] > max_len {
                break;
            }
            let (c, d) = (out[k - 2], out[k - 1]);
            // Every point within arc `gap` of `d` is farther than `reach` from `a`, so no
            // piece lying wholly within that arc can meet `ab`: skip those pieces at once.
            // (Without this the search costs a box test per point of arc, and the
            // loop-length window is four widths of arc behind every new point.)
            let gap = (d - a).norm() - reach - 1e-9;
            if gap > 0.0 {
                // Piece `j` runs from point `j - 2`; arc is non-decreasing, so the pieces
                // starting after the last point at or before `limit` are the ones skipped.
                let limit = arc[k - 1] - gap;
                let j = arc[..k - 1].partition_point(|&s| s <= limit) + 1;
                if j < k {
                    k = j;
                    continue;
                }
            }
            // Boxes that do not overlap cannot intersect: most pieces are far from `ab`.
            let apart = c.x.max(d.x) < a.x.min(b.x)
                || c.x.min(d.x) > a.x.max(b.x)
                || c.y.max(d.y) < a.y.min(b.y)
                || c.y.min(d.y) > a.y.max(b.y);
            if !apart && let Some((_, t)) = crate::geometry::segment_intersection(&c, &d, &a, &b) {
                cut_loop(&mut out, &mut arc, k, a + (b - a) * t);
                break;
            }
            k -= 1;
        }
    }
    out
}

/// A light [1 2 1]/4 smoothing, twice, ends fixed: averages the sub-pixel noise of the edges.
fn smooth(path: &[P2]) -> Vec<P2> {
    let mut a = path.to_vec();
    for _ in 0..2 {
        if a.len() < 3 {
            break;
        }
        let b = a.clone();
        for i in 1..a.len() - 1 {
            a[i] = P2::from((b[i - 1].coords + b[i].coords * 2.0 + b[i + 1].coords) * 0.25);
        }
    }
    a
}

/// Whether continuing at `p` in direction `d` would run back along rope already traced.
fn retraces(path: &[P2], p: P2, d: V2, within: f64) -> bool {
    // (Measured to each piece, not to its end: the first piece, from the border to a width
    // in, is longer than the rope is wide, and a way out back along the standing part, just
    // in from the border, passed for fresh rope.)
    let w2 = within * within;
    path.windows(2).any(|s| {
        let t = s[1] - s[0];
        let len2 = t.norm_squared();
        // (within + len)² ≤ 2 (within² + len²): most pieces are out of reach at that.
        len2 > 1e-18
            && (s[1] - p).norm_squared() < 2.0 * (w2 + len2)
            && t.dot(&d) < -0.3 * len2.sqrt()
            && crate::geometry::distance_to_polyline(p, s) < within
    })
}

/// Bending of the cubic Hermite joining (a, da) to (b, db): the sum of squared turning angles
/// along it, including the turns into and out of it. Scale-free, so candidates at the same
/// distance compare fairly.
fn bending(a: P2, da: V2, b: P2, db: V2) -> f64 {
    let mut pts = vec![a];
    hermite(&mut pts, a, da, b, db);
    let step = (pts.len() / 8).max(1);
    let mut sample: Vec<P2> = pts.iter().step_by(step).copied().collect();
    if sample.last() != pts.last() {
        sample.push(b);
    }
    let mut dirs = vec![da];
    for w in sample.windows(2) {
        let v = w[1] - w[0];
        if v.norm() > 1e-9 {
            dirs.push(v / v.norm());
        }
    }
    dirs.push(db);
    dirs.windows(2)
        .map(|w| {
            let t = (w[0].x * w[1].y - w[0].y * w[1].x).atan2(w[0].dot(&w[1]));
            t * t
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A dark table with bright straight strands `width` px across, each through `c` at the
    /// given angle (degrees from the x axis).
    fn strands(width: f64, c: P2, angles: &[f64]) -> image::RgbImage {
        let mut img = image::RgbImage::from_pixel(200, 200, image::Rgb([90, 70, 50]));
        for y in 0..200 {
            for x in 0..200 {
                let p = P2::new(x as f64, y as f64) - c;
                let on = angles.iter().any(|a| {
                    let d = V2::new(a.to_radians().cos(), a.to_radians().sin());
                    (p.x * d.y - p.y * d.x).abs() <= width / 2.0
                });
                if on {
                    img.put_pixel(x, y, image::Rgb([225, 215, 180]));
                }
            }
        }
        img
    }

    fn tracker_on(ch: &Channel, width: f64) -> Tracker<'_> {
        let mut t = Tracker::new(ch);
        t.w = width;
        t
    }

    #[test]
    fn the_waist_of_a_shallow_x_is_no_way_out_but_a_strand_is() {
        // Two 4 px strands crossing at 36° through (100, 100), along 72° and 108°, blurred as
        // the camera blurs: the narrowest section at the centre runs along the bisector (90°)
        // and is wider than the rope; two widths on, the arms still touch.
        let width = 4.0;
        let c = P2::new(100.0, 100.0);
        let blurred = |angles: &[f64]| {
            let img = strands(width, c, angles);
            image::imageops::blur(&img, 0.8)
        };
        let down = V2::new(0.0, 1.0);
        let span = 35f64.to_radians();
        let img = blurred(&[72.0, 108.0]);
        let ch = Channel::new(&img);
        let t = tracker_on(&ch, width);
        let s = t.acquire(c, down, span, 1.5 * width + 2.0).unwrap();
        assert!(s.width() > 1.1 * width, "waist {:.2} px", s.width());
        assert!(s.d.dot(&down).abs() > 0.95, "waist along {:?}", s.d);
        assert!(t.waist(&s));
        // One arm, eight widths out from the centre: a strand, a way on.
        let d = V2::new(72f64.to_radians().cos(), 72f64.to_radians().sin());
        let arm = t.acquire(c + d * 32.0, d, span, 1.5 * width + 2.0).unwrap();
        assert!(!t.waist(&arm));
        // A steep X (90°): its centre section is not a waist.
        let img = blurred(&[45.0, 135.0]);
        let ch = Channel::new(&img);
        let t = tracker_on(&ch, width);
        let s = t.acquire(c, down, span, 1.5 * width + 2.0).unwrap();
        assert!(!t.waist(&s), "steep X: {:.2} px along {:?}", s.width(), s.d);
        // Two strands 5° apart (a band parting slowly): two widths ahead of the centre they
        // are still one band, four widths ahead not yet two strands with a gap.
        let img = blurred(&[90.0, 95.0]);
        let ch = Channel::new(&img);
        let t = tracker_on(&ch, width);
        let s = t.acquire(c, down, span, 1.5 * width + 2.0).unwrap();
        assert!(!t.waist(&s), "band: {:.2} px along {:?}", s.width(), s.d);
    }

    /// The loop cut without the skip or the box test: every piece within the window is
    /// intersected with the new one.
    fn remove_small_loops_plain(path: Vec<P2>, max_len: f64) -> Vec<P2> {
        let mut out: Vec<P2> = Vec::new();
        let mut arc: Vec<f64> = Vec::new();
        let push = push_with_arc;
        for p in path {
            push(&mut out, &mut arc, p);
            let n = out.len();
            if n < 4 {
                continue;
            }
            let (a, b) = (out[n - 2], out[n - 1]);
            let mut k = n - 2;
            while k >= 2 && arc[n - 2] - arc[k - 1] <= max_len {
                let (c, d) = (out[k - 2], out[k - 1]);
                if let Some((_, t)) = crate::geometry::segment_intersection(&c, &d, &a, &b) {
                    cut_loop(&mut out, &mut arc, k, a + (b - a) * t);
                    break;
                }
                k -= 1;
            }
        }
        out
    }

    proptest! {
        /// Skipping the pieces that cannot reach the new piece changes nothing: the same loops
        /// are cut, on wandering paths with steps of any length (tracker paths step 0.6 px,
        /// chords and end caps step further).
        #[test]
        fn loop_cut_with_skips_equals_the_plain_search(
            steps in prop::collection::vec((0.0f64..std::f64::consts::TAU, 0.05f64..6.0), 4..300),
            max_len in 2.0f64..80.0,
        ) {
            let mut p = P2::new(0.0, 0.0);
            let mut heading = 0.0f64;
            let mut path = vec![p];
            for (turn, len) in steps {
                heading += 0.6 * (turn - std::f64::consts::PI);
                p += V2::new(heading.cos(), heading.sin()) * len;
                path.push(p);
            }
            prop_assert_eq!(
                remove_small_loops(path.clone(), max_len),
                remove_small_loops_plain(path, max_len)
            );
        }
    }

    proptest! {
        /// The midline's ends land on the image border, at the ray's exit when that is within
        /// reach, and otherwise no farther than the nearest border point.
        #[test]
        fn ends_go_onto_the_border_within_reach(
            x in 0.0f64..63.0,
            y in 0.0f64..47.0,
            angle in 0.0f64..std::f64::consts::TAU,
            reach in 1.0f64..40.0,
        ) {
            let ch = Channel::new(&image::RgbImage::new(64, 48));
            let (wx, wy) = (63.0, 47.0);
            let p = P2::new(x, y);
            let d = V2::new(angle.cos(), angle.sin());
            let q = onto_border(&ch, p, d, reach);
            let on_border = |q: P2| {
                (q.x.abs() < 1e-9 || (q.x - wx).abs() < 1e-9 || q.y.abs() < 1e-9
                    || (q.y - wy).abs() < 1e-9)
                    && (0.0..=wx).contains(&q.x)
                    && (0.0..=wy).contains(&q.y)
            };
            prop_assert!(on_border(q), "{q:?}");
            let exit = back_to_border(&ch, p, d);
            let nearest = x.min(y).min(wx - x).min(wy - y);
            if (exit - p).norm() <= reach {
                prop_assert_eq!(q, exit);
            } else {
                prop_assert!(((q - p).norm() - nearest).abs() < 1e-9, "{q:?} from {p:?}");
            }
        }
    }
}
