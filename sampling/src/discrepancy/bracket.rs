//! The bracketing of the star discrepancy in any dimension ([`star_bounds`]): a
//! branch-and-bound over cells `[a, b]` of box corners. For every corner `y ∈ [a, b]`,
//! `δ(y) ≤ λ(b) − A([0,a))/N` and `δ̄(y) ≤ A([0,b])/N − λ(a)` bound the cell from above,
//! while the four boxes at its corners are real boxes whose local discrepancies bound `D*`
//! from below (the star module's docs give the notation).

use super::PointSet;
use super::star::{AnchoredBox, StarDiscrepancy, StarOptions, fractions, sweep2};
use rayon::prelude::*;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A cell `[a, b]` of corners of the branch-and-bound, with `na = A([0,a))` and the points
/// of `[0,b]` not in `[0,a)` (so `A([0,b]) = na + list.len()`).
struct Cell {
    upper: f64,
    a: Vec<f64>,
    b: Vec<f64>,
    na: usize,
    list: Vec<u32>,
}

impl PartialEq for Cell {
    fn eq(&self, o: &Self) -> bool {
        self.upper.total_cmp(&o.upper) == Ordering::Equal
    }
}
impl Eq for Cell {}
impl PartialOrd for Cell {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Cell {
    fn cmp(&self, o: &Self) -> Ordering {
        self.upper.total_cmp(&o.upper)
    }
}

/// Largest `C(d,2)·N²` for which [`star_bounds`] seeds its lower bound with the exact
/// star discrepancies of all 2-D projections.
const PROJECTION_SEED_WORK: f64 = 2e9;

/// Total list entries the frontier may hold (bounds the memory of the bracketing).
const MAX_LIST_ENTRIES: usize = 40_000_000;

/// Bytes the frontier of [`star_bounds`] may hold: its cells' corners (`2·d` numbers each)
/// and point lists. In high dimension the corners dominate (16 KB a cell at `d = 1000`), so
/// the cell budget alone would let the frontier grow to gigabytes; past this the
/// bracketing stops with the interval reached, which still contains `D*`.
pub const MAX_FRONTIER_BYTES: usize = 1 << 30;

/// Bytes one cell of [`star_bounds`] in `d` dimensions holds, apart from its point list.
fn cell_bytes(d: usize) -> usize {
    d.saturating_mul(2 * std::mem::size_of::<f64>())
        .saturating_add(std::mem::size_of::<Cell>())
}

fn strictly_below(p: &[f64], c: &[f64]) -> bool {
    p.iter().zip(c).all(|(x, y)| x < y)
}

fn up_to(p: &[f64], c: &[f64]) -> bool {
    p.iter().zip(c).all(|(x, y)| x <= y)
}

/// The running lower bound and the box that attains it.
struct Lower<'p, 'a> {
    points: &'p PointSet<'a>,
    value: f64,
    witness: AnchoredBox,
}

impl Lower<'_, '_> {
    fn frac(&self, c: usize) -> f64 {
        c as f64 / self.points.len() as f64
    }

    /// Keeps the box `[0, corner)` (or `]` when `closed`) holding `count` points if its local
    /// discrepancy `v` beats the bound.
    fn offer(&mut self, v: f64, corner: &[f64], closed: bool, count: usize) {
        if v > self.value {
            self.value = v;
            self.witness = AnchoredBox {
                corner: corner.to_vec(),
                closed,
                count,
            };
        }
    }

    /// The local discrepancies of the four corner boxes of a cell: real boxes, lower bounds.
    fn corners(&mut self, cell: &Cell) {
        let (va, vb): (f64, f64) = (cell.a.iter().product(), cell.b.iter().product());
        let mut open_b = cell.na;
        let mut closed_a = cell.na;
        for &i in &cell.list {
            let p = self.points.point(i as usize);
            open_b += usize::from(strictly_below(p, &cell.b));
            closed_a += usize::from(up_to(p, &cell.a));
        }
        let closed_b = cell.na + cell.list.len();
        self.offer(vb - self.frac(open_b), &cell.b, false, open_b);
        self.offer(va - self.frac(cell.na), &cell.a, false, cell.na);
        self.offer(self.frac(closed_b) - vb, &cell.b, true, closed_b);
        self.offer(self.frac(closed_a) - va, &cell.a, true, closed_a);
    }

    /// Seeds the bound with the exact 2-D projections when they are cheap: the box
    /// `[0,y_k]×[0,y_l]` of a projection, extended by `[0,1]` (closed) or `[0,1)` (open) in
    /// the other coordinates, is a real box with the same volume and the same count (closed)
    /// or at most the same count (open), so its local discrepancy is at least as large.
    fn seed_with_projections(&mut self) {
        let (points, n, d) = (self.points, self.points.len(), self.points.dims());
        if d <= 2 || (d * (d - 1) / 2) as f64 * (n as f64).powi(2) > PROJECTION_SEED_WORK {
            return;
        }
        // The pairs are generated, not collected: with few points C(d, 2) is affordable
        // work in dimensions where a list of the pairs would take gigabytes.
        let best = (0..d)
            .into_par_iter()
            .flat_map_iter(|k| (k + 1..d).map(move |l| (k, l)))
            .map(|(k, l)| {
                let mut pts: Vec<[f64; 2]> = (0..n)
                    .map(|i| [points.point(i)[k], points.point(i)[l]])
                    .collect();
                pts.sort_by(|a, b| a[0].total_cmp(&b[0]));
                (sweep2(&pts, &fractions(n), 1.0, true, true), k, l)
            })
            .max_by(|a, b| a.0.value.total_cmp(&b.0.value));
        let Some((b, k, l)) = best else { return };
        let mut corner = vec![1.0; d];
        corner[k] = b.xi;
        corner[l] = b.eta;
        let inside = |p: &[f64]| {
            if b.closed {
                up_to(p, &corner)
            } else {
                strictly_below(p, &corner)
            }
        };
        let count = (0..n).filter(|&i| inside(points.point(i))).count();
        let vol: f64 = corner.iter().product();
        let v = if b.closed {
            self.frac(count) - vol
        } else {
            vol - self.frac(count)
        };
        self.offer(v, &corner, b.closed, count);
    }

    /// The upper bound of the discrepancy over the corners of `[a, b]`.
    fn bound(&self, a: &[f64], b: &[f64], na: usize, len: usize) -> f64 {
        let (va, vb): (f64, f64) = (a.iter().product(), b.iter().product());
        (vb - self.frac(na)).max(self.frac(na + len) - va)
    }

    /// `cell` split across its widest side in volume (maximising `(b_k − a_k)·∏_{j≠k} b_j`,
    /// i.e. `1 − a_k/b_k`) at the point coordinate inside it nearest the middle, so corners
    /// land on the critical grid (at the middle if there is none); `Err(cell)` when that
    /// side can no longer be split (subnormal width).
    fn split(&self, cell: Cell) -> Result<[Cell; 2], Cell> {
        let points = self.points;
        let k = (0..points.dims())
            .max_by(|&i, &j| {
                let wi = 1.0 - cell.a[i] / cell.b[i];
                let wj = 1.0 - cell.a[j] / cell.b[j];
                wi.total_cmp(&wj)
            })
            .unwrap_or(0);
        let (lo, hi) = (cell.a[k], cell.b[k]);
        let mid = 0.5 * (lo + hi);
        let c = cell
            .list
            .iter()
            .map(|&i| points.point(i as usize)[k])
            .filter(|&x| x > lo && x < hi)
            .min_by(|x, y| (x - mid).abs().total_cmp(&(y - mid).abs()))
            .unwrap_or(mid);
        if !(c > lo && c < hi) {
            return Err(cell);
        }
        let mut b_low = cell.b.clone();
        b_low[k] = c;
        let low_list: Vec<u32> = cell
            .list
            .iter()
            .copied()
            .filter(|&i| points.point(i as usize)[k] <= c)
            .collect();
        let mut a_up = cell.a.clone();
        a_up[k] = c;
        let mut na_up = cell.na;
        let up_list: Vec<u32> = cell
            .list
            .iter()
            .copied()
            .filter(|&i| {
                let inside = strictly_below(points.point(i as usize), &a_up);
                na_up += usize::from(inside);
                !inside
            })
            .collect();
        Ok([
            Cell {
                upper: self.bound(&cell.a, &b_low, cell.na, low_list.len()),
                a: cell.a,
                b: b_low,
                na: cell.na,
                list: low_list,
            },
            Cell {
                upper: self.bound(&a_up, &cell.b, na_up, up_list.len()),
                a: a_up,
                b: cell.b,
                na: na_up,
                list: up_list,
            },
        ])
    }
}

/// A rigorous bracketing interval for the star discrepancy, in any dimension (see the
/// module docs): `lower ≤ D* ≤ upper` always holds.
///
/// ```
/// use sampling::discrepancy::{star_bounds, star_exact, PointSet, StarOptions};
/// let data: Vec<f64> = (0..60).map(|i| ((i * 37 % 61) as f64 + 0.5) / 61.0).collect();
/// let p = PointSet::new(&data, 3)?;
/// let b = star_bounds(&p, &StarOptions { max_cells: 2_000, ..StarOptions::default() });
/// let e = star_exact(&p).lower;
/// assert!(b.lower <= e && e <= b.upper);
/// # Ok::<(), sampling::discrepancy::DiscrepancyError>(())
/// ```
pub fn star_bounds(points: &PointSet<'_>, options: &StarOptions) -> StarDiscrepancy {
    let (n, d) = (points.len(), points.dims());
    let margin = (d as f64 + 2.0) * f64::EPSILON;
    let mut lower = Lower {
        points,
        value: 0.0,
        witness: AnchoredBox {
            corner: vec![0.0; d],
            closed: false,
            count: 0,
        },
    };
    lower.seed_with_projections();
    let root = Cell {
        upper: 1.0,
        a: vec![0.0; d],
        b: vec![1.0; d],
        na: 0,
        list: (0..n as u32).collect(),
    };
    lower.corners(&root);
    let mut entries = root.list.len();
    let mut heap = BinaryHeap::new();
    heap.push(root);
    let mut splits = 0usize;
    let per_cell = cell_bytes(d);
    while let Some(cell) = heap.peek() {
        // A split replaces one cell by at most two: room for one more must be left.
        let frontier = (heap.len() + 1)
            .saturating_mul(per_cell)
            .saturating_add(entries.saturating_mul(std::mem::size_of::<u32>()));
        if cell.upper <= lower.value + options.tolerance
            || splits >= options.max_cells
            || entries > MAX_LIST_ENTRIES
            || frontier > MAX_FRONTIER_BYTES
        {
            break;
        }
        let Some(cell) = heap.pop() else { break };
        entries -= cell.list.len();
        splits += 1;
        let children = match lower.split(cell) {
            Ok(children) => children,
            Err(cell) => {
                // a side that can no longer be split: the bound stays
                heap.push(cell);
                break;
            }
        };
        for child in children {
            lower.corners(&child);
            if child.upper > lower.value {
                entries += child.list.len();
                heap.push(child);
            }
        }
    }
    let upper = heap
        .peek()
        .map_or(lower.value, |c| c.upper.max(lower.value));
    StarDiscrepancy {
        lower: (lower.value - margin).max(0.0),
        upper: (upper + margin).min(1.0),
        witness: lower.witness,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One point in 100,000 dimensions: a cell's corners take 1.6 MB, so the default cell
    /// budget alone would ask for hundreds of gigabytes; the frontier budget stops the
    /// bracketing first, and the interval still holds `D* = 1 − 2^−d` (the closed box up to
    /// the point).
    #[test]
    fn the_frontier_of_a_high_dimensional_bracketing_is_bounded() {
        let d = 100_000;
        let data = vec![0.5; d];
        let p = PointSet::new(&data, d).unwrap();
        let b = star_bounds(&p, &StarOptions::default());
        let exact = 1.0 - 0.5f64.powi(d as i32);
        assert!(b.lower <= exact && exact <= b.upper, "{b:?}");
        assert!(cell_bytes(d) * 1000 > MAX_FRONTIER_BYTES);
    }
}
