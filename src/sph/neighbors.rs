//! Uniform cell-linked list rebuilt by a counting sort: O(N) construction, and every neighbour
//! within one cell size found in the 3×3 block of cells around a point.

use crate::Real;

/// Particles binned into square cells of side `cell_size` covering their bounding box.
/// `sorted` lists particle indices cell by cell (row-major, x fastest), `cell_start[c]..
/// cell_start[c+1]` being the slice of cell c.
#[derive(Debug, Clone, Default)]
pub struct CellList {
    cell_size: Real,
    origin: [Real; 2],
    columns: usize,
    rows: usize,
    cell_start: Vec<usize>,
    sorted: Vec<usize>,
    cell_of: Vec<usize>,
    cursor: Vec<usize>,
    /// Whether `sorted` is the identity (the particles were permuted into cell order).
    identity: bool,
}

impl CellList {
    /// An empty list whose cells have side `cell_size` (m), at least the interaction range.
    pub fn new(cell_size: Real) -> Self {
        Self {
            cell_size,
            ..Self::default()
        }
    }

    /// Cell side (m).
    pub fn cell_size(&self) -> Real {
        self.cell_size
    }

    /// Bins the points (`x[k]`, `y[k]`). Buffers are reused: no allocation once sizes are stable.
    pub fn build(&mut self, x: &[Real], y: &[Real]) {
        let n = x.len();
        let (mut x_min, mut y_min) = (Real::INFINITY, Real::INFINITY);
        let (mut x_max, mut y_max) = (Real::NEG_INFINITY, Real::NEG_INFINITY);
        for k in 0..n {
            x_min = x_min.min(x[k]);
            x_max = x_max.max(x[k]);
            y_min = y_min.min(y[k]);
            y_max = y_max.max(y[k]);
        }
        if n == 0 {
            (x_min, x_max, y_min, y_max) = (0.0, 0.0, 0.0, 0.0);
        }
        self.origin = [x_min, y_min];
        self.columns = ((x_max - x_min) / self.cell_size) as usize + 1;
        self.rows = ((y_max - y_min) / self.cell_size) as usize + 1;
        let cells = self.columns * self.rows;
        self.cell_start.clear();
        self.cell_start.resize(cells + 1, 0);
        self.cell_of.resize(n, 0);
        for k in 0..n {
            let c = self.cell_index(x[k], y[k]);
            self.cell_of[k] = c;
            self.cell_start[c + 1] += 1;
        }
        for c in 0..cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.sorted.resize(n, 0);
        self.identity = false;
        // Counting sort, stable: particles keep their relative order inside a cell.
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.cell_start);
        for (k, &cell) in self.cell_of.iter().enumerate() {
            let slot = &mut self.cursor[cell];
            self.sorted[*slot] = k;
            *slot += 1;
        }
    }

    /// Particle indices in cell order: permuting the particles by it makes them contiguous per cell.
    pub fn sorted_order(&self) -> &[usize] {
        &self.sorted
    }

    /// After the particles were permuted by `sorted_order()`, the list indexes them directly.
    pub fn mark_permuted(&mut self) {
        for (k, slot) in self.sorted.iter_mut().enumerate() {
            *slot = k;
        }
        self.identity = true;
    }

    fn cell_coordinates(&self, x: Real, y: Real) -> (usize, usize) {
        // Points outside the box are clamped to the edge cells; distances are checked by callers.
        let cx = ((x - self.origin[0]) / self.cell_size).max(0.0) as usize;
        let cy = ((y - self.origin[1]) / self.cell_size).max(0.0) as usize;
        (cx.min(self.columns - 1), cy.min(self.rows - 1))
    }

    fn cell_index(&self, x: Real, y: Real) -> usize {
        let (cx, cy) = self.cell_coordinates(x, y);
        cy * self.columns + cx
    }

    /// Calls `visit(k)` for every particle k in the 3×3 cells around (x, y): a superset of those
    /// within one cell size, in a fixed order.
    #[inline]
    pub fn for_each_candidate(&self, x: Real, y: Real, mut visit: impl FnMut(usize)) {
        for range in self.candidate_ranges(x, y) {
            for &k in &self.sorted[range] {
                visit(k);
            }
        }
    }

    /// The three ranges of `sorted_order()` (one per row of the 3×3 block around the point)
    /// that hold every point within one cell size of (x, y); empty when nothing was built.
    #[inline]
    pub fn candidate_ranges(&self, x: Real, y: Real) -> [std::ops::Range<usize>; 3] {
        let mut ranges = [0..0, 0..0, 0..0];
        if self.sorted.is_empty() {
            return ranges;
        }
        let (cx, cy) = self.cell_coordinates(x, y);
        let (x0, x1) = (cx.saturating_sub(1), (cx + 1).min(self.columns - 1));
        let (y0, y1) = (cy.saturating_sub(1), (cy + 1).min(self.rows - 1));
        for (slot, row) in ranges.iter_mut().zip(y0..=y1) {
            // Cells x0..=x1 of a row are contiguous in `sorted`.
            *slot = self.cell_start[row * self.columns + x0]
                ..self.cell_start[row * self.columns + x1 + 1];
        }
        ranges
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_exactly_the_brute_force_neighbours() {
        let mut seed: u64 = 42;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as Real / (1u64 << 53) as Real
        };
        let n = 2000;
        let x: Vec<Real> = (0..n).map(|_| next() * 0.7 - 0.3).collect();
        let y: Vec<Real> = (0..n).map(|_| next() * 0.2 + 0.1).collect();
        let range = 0.009;
        let mut list = CellList::new(range);
        list.build(&x, &y);
        for i in (0..n).step_by(7) {
            let mut found = Vec::new();
            list.for_each_candidate(x[i], y[i], |k| {
                if (x[k] - x[i]).powi(2) + (y[k] - y[i]).powi(2) < range * range {
                    found.push(k);
                }
            });
            found.sort();
            let brute: Vec<usize> = (0..n)
                .filter(|&k| (x[k] - x[i]).powi(2) + (y[k] - y[i]).powi(2) < range * range)
                .collect();
            assert_eq!(found, brute, "particle {i}");
        }
        // The Verlet list holds exactly the pairs within range, each particle without itself.
        let mut verlet = NeighborList::default();
        verlet.build(&x, &y, &list, &x, &y, range, Queries::SamePoints);
        for i in (0..n).step_by(7) {
            let mut found: Vec<usize> = verlet.of(i).iter().map(|&j| j as usize).collect();
            found.sort();
            let brute: Vec<usize> = (0..n)
                .filter(|&k| {
                    k != i && (x[k] - x[i]).powi(2) + (y[k] - y[i]).powi(2) < range * range
                })
                .collect();
            assert_eq!(found, brute, "Verlet list of particle {i}");
        }
        // Each pair once, in its lower index's list.
        let mut upper = NeighborList::default();
        upper.build(&x, &y, &list, &x, &y, range, Queries::HigherIndices);
        for i in (0..n).step_by(7) {
            let mut found: Vec<usize> = upper.of(i).iter().map(|&j| j as usize).collect();
            found.sort();
            let brute: Vec<usize> = verlet
                .of(i)
                .iter()
                .map(|&j| j as usize)
                .filter(|&j| j > i)
                .collect::<std::collections::BTreeSet<_>>()
                .into_iter()
                .collect();
            assert_eq!(found, brute, "upper list of particle {i}");
        }
        assert_eq!(2 * upper.pair_count(), verlet.pair_count());
        // The same with the points put in cell order, where the search skips the lower
        // positions of each cell row.
        let order = list.sorted_order().to_vec();
        let (sx, sy): (Vec<Real>, Vec<Real>) = order.iter().map(|&k| (x[k], y[k])).unzip();
        list.mark_permuted();
        upper.build(&sx, &sy, &list, &sx, &sy, range, Queries::HigherIndices);
        for i in 0..n {
            let found: Vec<usize> = upper.of(i).iter().map(|&j| j as usize).collect();
            let mut sorted_found = found.clone();
            sorted_found.sort();
            let brute: Vec<usize> = (i + 1..n)
                .filter(|&k| (sx[k] - sx[i]).powi(2) + (sy[k] - sy[i]).powi(2) < range * range)
                .collect();
            assert_eq!(
                sorted_found, brute,
                "upper list of particle {i} in cell order"
            );
        }
        // The order is a permutation.
        let mut order = list.sorted_order().to_vec();
        order.sort();
        assert_eq!(order, (0..n).collect::<Vec<_>>());
    }
}

/// Query points per parallel block of a list build.
const BUILD_BLOCK: usize = 512;

/// One block's part of a list build: its neighbour indices and the running count after each of
/// its query points. Kept between builds so that rebuilding allocates nothing once warm.
#[derive(Debug, Clone, Default)]
struct BlockList {
    indices: Vec<u32>,
    ends: Vec<usize>,
}

/// Whose neighbours a `NeighborList` holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Queries {
    /// The listed points' own (fluid pairs): a point is not its own neighbour.
    SamePoints,
    /// The listed points' own, each pair once, in the list of its lower index (j > i only): for
    /// pair loops that use a pair for both its particles.
    HigherIndices,
    /// Other points' (fluid particles near wall particles).
    OtherPoints,
}

/// Compressed lists of neighbour indices, one slice per particle (Verlet list): the candidates
/// within `radius` when it was built, in the cell list's fixed order.
#[derive(Debug, Clone, Default)]
pub struct NeighborList {
    offsets: Vec<usize>,
    indices: Vec<u32>,
    blocks: Vec<BlockList>,
}

impl NeighborList {
    /// Rebuilds the list of, for every query point (`qx[i]`, `qy[i]`), the points of `cells` (built
    /// on `px`, `py`) closer than `radius`; with `Queries::SamePoints` each point's list skips
    /// the point itself, with `Queries::HigherIndices` every point up to itself.
    /// Blocks of query points are searched in parallel, then joined in order: the result does
    /// not depend on the thread count.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        &mut self,
        qx: &[Real],
        qy: &[Real],
        cells: &CellList,
        px: &[Real],
        py: &[Real],
        radius: Real,
        queries: Queries,
    ) {
        use rayon::prelude::*;
        debug_assert!(radius <= cells.cell_size() * (1.0 + 1e-12));
        let radius_squared = radius * radius;
        let exclude_self = queries != Queries::OtherPoints;
        let exclude_lower = queries == Queries::HigherIndices;
        let skip_lower_positions = exclude_lower && cells.identity;
        let sorted = cells.sorted_order();
        let block_count = qx.len().div_ceil(BUILD_BLOCK);
        self.blocks.resize_with(block_count, BlockList::default);
        self.blocks
            .par_iter_mut()
            .enumerate()
            .for_each(|(b, block)| {
                let mut count = 0;
                block.ends.clear();
                for i in b * BUILD_BLOCK..((b + 1) * BUILD_BLOCK).min(qx.len()) {
                    let (x, y) = (qx[i], qy[i]);
                    let ranges = cells.candidate_ranges(x, y);
                    let candidates: usize = ranges.iter().map(|r| r.len()).sum();
                    if block.indices.len() < count + candidates {
                        // A quarter of slack: blocks grow rarely, and their copy of the pairs
                        // is most of the lists' memory.
                        block.indices.resize((count + candidates) * 5 / 4, 0);
                    }
                    for mut range in ranges {
                        if skip_lower_positions {
                            // Cell order is index order: the indices up to i come first.
                            range.start = range.start.max(i + 1).min(range.end);
                        }
                        for &j in &sorted[range] {
                            let dx = x - px[j];
                            let dy = y - py[j];
                            // Branch-free append: the slot is always written and kept only when
                            // the point is in range (the test is unpredictable, a third pass).
                            let keep = (dx * dx + dy * dy < radius_squared)
                                & !(exclude_self && i == j)
                                & !(exclude_lower && j < i);
                            block.indices[count] = j as u32;
                            count += keep as usize;
                        }
                    }
                    block.ends.push(count);
                }
            });
        self.offsets.clear();
        self.offsets.push(0);
        self.indices.clear();
        for block in &self.blocks {
            let base = self.indices.len();
            let used = block.ends.last().copied().unwrap_or(0);
            self.indices.extend_from_slice(&block.indices[..used]);
            self.offsets.extend(block.ends.iter().map(|end| base + end));
        }
    }

    /// Where each query point's neighbours start in the flat list (one more entry than points),
    /// for per-pair arrays aligned with the list.
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// Total number of stored pairs.
    pub fn pair_count(&self) -> usize {
        self.indices.len()
    }

    /// Neighbours of query point i.
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.indices[self.offsets[i]..self.offsets[i + 1]]
    }
}

/// A list of pairs seen from its other end: for every column point, the rows that list it, in
/// increasing row order, and the slot where each row lists it. Built by a stable counting sort;
/// kept between builds, so that rebuilding allocates nothing once warm.
#[derive(Debug, Clone, Default)]
pub struct Transpose {
    offsets: Vec<usize>,
    /// Slot indices as u32: a list of more than 2³² pairs (over 150 GB of pair arrays) is
    /// refused by the memory check long before (`resources`).
    slots: Vec<u32>,
    rows: Vec<u32>,
    /// Scratch: the next free entry of each column point.
    cursor: Vec<usize>,
}

impl Transpose {
    /// Rebuilds it for `column_count` column points from `rows`: for each row in order, the slot
    /// of its first entry and its entries (column indices below `column_count`).
    pub fn build<'a>(
        &mut self,
        column_count: usize,
        rows: impl Iterator<Item = (usize, &'a [u32])> + Clone,
    ) {
        self.offsets.clear();
        self.offsets.resize(column_count + 1, 0);
        for (_, entries) in rows.clone() {
            for &column in entries {
                self.offsets[column as usize + 1] += 1;
            }
        }
        for k in 0..column_count {
            self.offsets[k + 1] += self.offsets[k];
        }
        let total = self.offsets[column_count];
        self.slots.resize(total, 0);
        self.rows.resize(total, 0);
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.offsets[..column_count]);
        for (row, (first, entries)) in rows.enumerate() {
            for (slot, &column) in (first..).zip(entries) {
                let entry = &mut self.cursor[column as usize];
                self.slots[*entry] =
                    u32::try_from(slot).expect("the memory check refuses 2^32 pairs");
                self.rows[*entry] = row as u32;
                *entry += 1;
            }
        }
    }

    /// The slots and the rows of the pairs that list column point `column`.
    #[inline]
    pub fn of(&self, column: usize) -> (&[u32], &[u32]) {
        let range = self.offsets[column]..self.offsets[column + 1];
        (&self.slots[range.clone()], &self.rows[range])
    }
}

/// Whether a neighbour-list rebuild may reorder the particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParticleOrder {
    /// A rebuild puts the particles in cell order, for memory locality in the pair loops.
    SortOnRebuild,
    /// The particles keep their order (per-particle arrays held outside stay aligned).
    Keep,
}

/// Positions recorded when a Verlet list was built, to tell when it may have gone stale.
#[derive(Debug, Clone, Default)]
pub struct BuildPositions {
    x: Vec<Real>,
    y: Vec<Real>,
}

impl BuildPositions {
    /// Records the points (`x[k]`, `y[k]`), reusing the buffers.
    pub fn record(&mut self, x: &[Real], y: &[Real]) {
        self.x.clear();
        self.x.extend_from_slice(x);
        self.y.clear();
        self.y.extend_from_slice(y);
    }

    /// The two largest distances moved by any of the points since they were recorded (largest
    /// first): no pair can have closed in by more than their sum.
    pub fn largest_displacements(&self, x: &[Real], y: &[Real]) -> [Real; 2] {
        use rayon::prelude::*;
        let (x0, y0) = (&self.x, &self.y);
        // The two largest squared displacements, merged pairwise (exact, so in any order).
        let push = |[first, second]: [Real; 2], d: Real| {
            if d > second {
                [d.max(first), d.min(first)]
            } else {
                [first, second]
            }
        };
        let [first, second] = (0..x.len())
            .into_par_iter()
            .with_min_len(super::SERIAL_LOOP)
            .fold(
                || [0.0, 0.0],
                |top, k| push(top, (x[k] - x0[k]).powi(2) + (y[k] - y0[k]).powi(2)),
            )
            .reduce(|| [0.0, 0.0], |a, b| push(push(a, b[0]), b[1]));
        [first.sqrt(), second.sqrt()]
    }
}
