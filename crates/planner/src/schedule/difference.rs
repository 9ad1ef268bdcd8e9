//! Systems of difference constraints `x_to - x_from >= weight` on adjacency
//! lists, in memory linear in nodes and edges: the earliest consistent times
//! (longest paths, queue-based Bellman–Ford), the positive cycles that make a
//! system infeasible, and fixing one difference after another to the value
//! nearest a target that keeps the system consistent.
//!
//! An equality `x_b = x_a + c` is the two inequalities `x_b - x_a >= c` and
//! `x_a - x_b >= -c`. An inequality may also carry a preferred weight at
//! least as large: the longest paths with some edges at their preferred
//! weights are the earliest times with those preferences met as well, found
//! on the same adjacency and components.
//!
//! The fixing keeps a feasible solution `p` as a potential: with reduced
//! costs `p[v] - p[u] - w >= 0`, longest paths become shortest paths with
//! non-negative weights (Johnson 1977), so the feasible range of one
//! difference is a Dijkstra search that stops as soon as the target is known
//! to fit, and moving the solution to a new equality touches only the nodes
//! that search reached (incremental propagation after Cotton & Maler 2006).
//!
//! Node and edge indices are stored as `u32` and the adjacency as compressed
//! rows with the head and weight of each edge side by side: a block of
//! 10,000 behaviours has 70,000 nodes, and what the searches walk should
//! stay in as few cache lines as it can.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, VecDeque};

/// Slack under which two times count as equal (a nanosecond); keeps rounding
/// from turning a consistent cycle of equalities into an "infeasible" one.
pub const EPS: f64 = 1e-9;

/// `x_to >= x_from + weight`; `tag` says who asked for it; `preferred`
/// (at least `weight`) is the weight it has where preferences are met.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    pub from: u32,
    pub to: u32,
    pub tag: u32,
    pub weight: f64,
    pub preferred: f64,
}

#[derive(Debug, Clone, Default)]
pub struct System {
    pub nodes: usize,
    pub edges: Vec<Edge>,
}

/// Index to `u32`: a block's nodes and edges are bounded by the reader's
/// caps far below 4·10⁹.
fn index(i: usize) -> u32 {
    u32::try_from(i).expect("a system has fewer than 2^32 nodes and edges")
}

/// The kept edges leaving each node, in compressed rows: for each position
/// its head, its weight and the edge it stands for.
struct Rows {
    start: Vec<u32>,
    to: Vec<u32>,
    weight: Vec<f64>,
    edge: Vec<u32>,
}

impl Rows {
    fn new(system: &System, keep: impl Fn(&Edge) -> bool) -> Self {
        let n = system.nodes;
        let mut start = vec![0u32; n + 1];
        for e in system.edges.iter().filter(|e| keep(e)) {
            start[e.from as usize + 1] += 1;
        }
        for v in 0..n {
            start[v + 1] += start[v];
        }
        let m = start[n] as usize;
        let mut fill: Vec<u32> = start[..n].to_vec();
        let mut to = vec![0u32; m];
        let mut weight = vec![0f64; m];
        let mut edge = vec![0u32; m];
        for (k, e) in system.edges.iter().enumerate() {
            if !keep(e) {
                continue;
            }
            let p = fill[e.from as usize] as usize;
            fill[e.from as usize] += 1;
            to[p] = e.to;
            weight[p] = e.weight;
            edge[p] = index(k);
        }
        Self {
            start,
            to,
            weight,
            edge,
        }
    }

    fn of(&self, v: usize) -> std::ops::Range<usize> {
        self.start[v] as usize..self.start[v + 1] as usize
    }
}

impl System {
    pub fn new(nodes: usize) -> Self {
        Self::with_capacity(nodes, 0)
    }

    /// A system with room for `edges` edges.
    pub fn with_capacity(nodes: usize, edges: usize) -> Self {
        Self {
            nodes,
            edges: Vec::with_capacity(edges),
        }
    }

    /// `x_to >= x_from + weight`.
    pub fn at_least(&mut self, from: usize, to: usize, weight: f64, tag: usize) {
        self.at_least_preferring(from, to, weight, weight, tag);
    }

    /// `x_to >= x_from + weight`, preferably `x_to >= x_from + preferred`.
    pub fn at_least_preferring(
        &mut self,
        from: usize,
        to: usize,
        weight: f64,
        preferred: f64,
        tag: usize,
    ) {
        self.edges.push(Edge {
            from: index(from),
            to: index(to),
            tag: index(tag),
            weight,
            preferred: preferred.max(weight),
        });
    }

    /// `x_b = x_a + offset`.
    pub fn equal(&mut self, a: usize, b: usize, offset: f64, tag: usize) {
        self.at_least(a, b, offset, tag);
        self.at_least(b, a, -offset, tag);
    }

    /// The longest distance from `source` to every node (`-inf` where there is
    /// no path): with `x_source = 0`, the earliest times that satisfy every
    /// constraint. A positive cycle makes the system infeasible; then the
    /// edges of one such cycle are returned.
    pub fn longest_from(&self, source: usize) -> Result<Vec<f64>, Vec<Edge>> {
        Solver::new(self.clone()).longest_from(source)
    }

    /// A positive cycle of the edges that `keep` accepts, if there is one
    /// (every node starts at 0, as from a source that reaches all of them).
    pub fn positive_cycle(&self, keep: impl Fn(&Edge) -> bool) -> Option<Vec<Edge>> {
        Solver::with(self.clone(), keep)
            .relax(vec![0.0; self.nodes], None)
            .err()
    }
}

/// A system's adjacency and its strongly connected components, made once
/// and searched several times (the earliest times with and without
/// preferences), then handed on to the [`Fixing`].
pub struct Solver {
    system: System,
    rows: Rows,
    /// Each node's component.
    component: Vec<u32>,
    /// The nodes of one component after another ...
    members: Vec<u32>,
    /// ... and where each component's nodes end.
    ends: Vec<u32>,
}

impl Solver {
    pub fn new(system: System) -> Self {
        Self::with(system, |_| true)
    }

    fn with(system: System, keep: impl Fn(&Edge) -> bool) -> Self {
        let rows = Rows::new(&system, keep);
        let (component, members, ends) = components(system.nodes, &rows);
        Self {
            system,
            rows,
            component,
            members,
            ends,
        }
    }

    pub fn system(&self) -> &System {
        &self.system
    }

    /// [`System::longest_from`] on this adjacency.
    pub fn longest_from(&self, source: usize) -> Result<Vec<f64>, Vec<Edge>> {
        let mut dist = vec![f64::NEG_INFINITY; self.system.nodes];
        dist[source] = 0.0;
        self.relax(dist, None)
    }

    /// The longest distances with the edges that `prefer` accepts at their
    /// preferred weights (a positive cycle is returned as its edges are).
    pub fn longest_preferring(
        &self,
        source: usize,
        prefer: impl Fn(&Edge) -> bool,
    ) -> Result<Vec<f64>, Vec<Edge>> {
        let weights: Vec<f64> = self
            .rows
            .edge
            .iter()
            .zip(&self.rows.weight)
            .map(|(&k, &w)| {
                let e = &self.system.edges[k as usize];
                if prefer(e) {
                    e.preferred
                } else {
                    w
                }
            })
            .collect();
        let mut dist = vec![f64::NEG_INFINITY; self.system.nodes];
        dist[source] = 0.0;
        self.relax(dist, Some(&weights))
    }

    /// The fixing of this system, from a solution of it, with room for
    /// `fixes` differences to be fixed.
    pub fn into_fixing(self, potential: Vec<f64>, fixes: usize) -> Fixing {
        Fixing::from_rows(self.rows, potential, fixes)
    }

    /// Bellman–Ford from `dist`, one strongly connected component after
    /// another in topological order, each with a FIFO queue of its own
    /// nodes (starting with those `dist` already reaches). Taking the
    /// components in order makes the pass over a long chain of behaviours
    /// linear whatever order their nodes were numbered in; a single FIFO
    /// queue would go round the whole queue once per link. Every `nodes`
    /// relaxations the predecessor graph is searched for a cycle, which
    /// appears there soon after a positive cycle is first gone round
    /// (amortised cycle detection, Cherkassky & Goldberg 1999), so an
    /// infeasible system costs little more than a feasible one. `weights`
    /// (by position in the rows) replace the edges' own.
    fn relax(&self, mut dist: Vec<f64>, weights: Option<&[f64]>) -> Result<Vec<f64>, Vec<Edge>> {
        let n = self.system.nodes;
        let rows = &self.rows;
        let weights = weights.unwrap_or(&rows.weight[..]);
        // The position in the rows of each node's last improving edge.
        let mut pred: Vec<u32> = vec![NONE; n];
        let mut queued = vec![false; n];
        let mut queue: VecDeque<u32> = VecDeque::new();
        let mut relaxations = 0usize;
        for c in (0..self.ends.len()).rev() {
            let first = if c == 0 { 0 } else { self.ends[c - 1] as usize };
            let group = &self.members[first..self.ends[c] as usize];
            for &v in group
                .iter()
                .filter(|&&v| dist[v as usize] > f64::NEG_INFINITY)
            {
                queued[v as usize] = true;
                queue.push_back(v);
            }
            while let Some(u) = queue.pop_front() {
                let u = u as usize;
                queued[u] = false;
                let here = self.component[u];
                for p in rows.of(u) {
                    let v = rows.to[p] as usize;
                    let candidate = dist[u] + weights[p];
                    if candidate > dist[v] + EPS {
                        dist[v] = candidate;
                        pred[v] = index(p);
                        // A later component is relaxed when its turn comes.
                        if self.component[v] == here && !queued[v] {
                            queued[v] = true;
                            queue.push_back(index(v));
                        }
                        relaxations += 1;
                        if relaxations.is_multiple_of(n.max(1)) {
                            if let Some(cycle) = self.predecessor_cycle(&pred) {
                                return Err(cycle);
                            }
                        }
                    }
                }
            }
        }
        Ok(dist)
    }

    /// The node a position of the rows leaves from.
    fn tail(&self, p: u32) -> usize {
        self.system.edges[self.rows.edge[p as usize] as usize].from as usize
    }

    /// A cycle of the predecessor graph, as edges in order; with strict
    /// improvements every such cycle is a positive cycle of the system.
    fn predecessor_cycle(&self, pred: &[u32]) -> Option<Vec<Edge>> {
        let n = self.system.nodes;
        // 0: not seen; walk number + 1 otherwise.
        let mut seen = vec![0usize; n];
        for first in 0..n {
            if seen[first] != 0 {
                continue;
            }
            let walk = first + 1;
            let mut v = first;
            loop {
                if seen[v] == walk {
                    // Back on this walk: v lies on a cycle.
                    let mut cycle = Vec::new();
                    let mut u = v;
                    loop {
                        let p = pred[u];
                        if p == NONE {
                            return None;
                        }
                        cycle.push(self.system.edges[self.rows.edge[p as usize] as usize]);
                        u = self.tail(p);
                        if u == v {
                            break;
                        }
                    }
                    cycle.reverse();
                    return Some(cycle);
                }
                if seen[v] != 0 {
                    break;
                }
                seen[v] = walk;
                match pred[v] {
                    NONE => break,
                    p => v = self.tail(p),
                }
            }
        }
        None
    }
}

const NONE: u32 = u32::MAX;

/// The strongly connected components of the rows (Tarjan 1972, without
/// recursion, so that a chain of thousands of nodes needs no deep stack):
/// each node's component, the nodes of one component after another, and
/// where each component's nodes end. Components are numbered in reverse
/// topological order: an edge between two leads to the lower number.
fn components(n: usize, rows: &Rows) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
    const UNSEEN: u32 = u32::MAX;
    let mut order = vec![UNSEEN; n];
    let mut low = vec![0u32; n];
    let mut on_stack = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut component = vec![UNSEEN; n];
    let mut members: Vec<u32> = Vec::with_capacity(n);
    let mut ends: Vec<u32> = Vec::new();
    // (node, the position of the next of its edges to follow)
    let mut calls: Vec<(u32, u32)> = Vec::new();
    let mut counter = 0u32;
    for root in 0..n {
        if order[root] != UNSEEN {
            continue;
        }
        order[root] = counter;
        low[root] = counter;
        counter += 1;
        stack.push(index(root));
        on_stack[root] = true;
        calls.push((index(root), rows.start[root]));
        while let Some(&mut (v, ref mut next)) = calls.last_mut() {
            let v = v as usize;
            if *next < rows.start[v + 1] {
                let w = rows.to[*next as usize] as usize;
                *next += 1;
                if order[w] == UNSEEN {
                    order[w] = counter;
                    low[w] = counter;
                    counter += 1;
                    stack.push(index(w));
                    on_stack[w] = true;
                    calls.push((index(w), rows.start[w]));
                } else if on_stack[w] {
                    low[v] = low[v].min(order[w]);
                }
                continue;
            }
            calls.pop();
            if let Some(&(parent, _)) = calls.last() {
                let parent = parent as usize;
                low[parent] = low[parent].min(low[v]);
            }
            if low[v] == order[v] {
                let id = index(ends.len());
                let first = members.len();
                while let Some(w) = stack.pop() {
                    on_stack[w as usize] = false;
                    component[w as usize] = id;
                    members.push(w);
                    if w as usize == v {
                        break;
                    }
                }
                // In the order the nodes were reached.
                members[first..].reverse();
                ends.push(index(members.len()));
            }
        }
    }
    (component, members, ends)
}

/// A non-negative distance in a Dijkstra heap (smallest first).
#[derive(PartialEq)]
struct Reached(f64, u32);

impl Eq for Reached {}

impl PartialOrd for Reached {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Reached {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

/// The edges leaving each node: the system's in compressed rows, and those
/// added since as a list per node in one arena. One allocation for all
/// nodes rather than one each: a block of 10,000 behaviours has 70,000.
struct Graph {
    start: Vec<u32>,
    to: Vec<u32>,
    weight: Vec<f64>,
    /// First added edge of each node (`NONE`: none yet).
    head: Vec<u32>,
    /// (to, next added edge of the same node, weight)
    added: Vec<(u32, u32, f64)>,
}

impl Graph {
    fn add(&mut self, from: usize, to: usize, weight: f64) {
        self.added.push((index(to), self.head[from], weight));
        self.head[from] = index(self.added.len() - 1);
    }
}

/// A feasible system whose differences are fixed one after another
/// ([`Fixing::fix_nearest`]), always staying feasible.
pub struct Fixing {
    graph: Graph,
    /// A solution of every constraint so far.
    potential: Vec<f64>,
    /// Search state, reset after each search (only the nodes it reached).
    dist: Vec<f64>,
    reached: Vec<u32>,
    heap: BinaryHeap<Reached>,
    /// Nodes settled at the distance being settled, not yet expanded.
    level: Vec<u32>,
}

impl Fixing {
    /// `potential` must satisfy every constraint of `system` (for instance
    /// its earliest times, or those of a system with more constraints).
    pub fn new(system: &System, potential: Vec<f64>) -> Self {
        Self::from_rows(Rows::new(system, |_| true), potential, 0)
    }

    fn from_rows(rows: Rows, potential: Vec<f64>, fixes: usize) -> Self {
        let n = potential.len();
        Self {
            graph: Graph {
                start: rows.start,
                to: rows.to,
                weight: rows.weight,
                head: vec![NONE; n],
                // Two edges for each fixed difference.
                added: Vec::with_capacity(2 * fixes),
            },
            potential,
            dist: vec![f64::INFINITY; n],
            reached: Vec::new(),
            heap: BinaryHeap::new(),
            level: Vec::new(),
        }
    }

    /// Follows the edge `u -> v` of weight `w` from `u` settled at `d`.
    /// An edge of no reduced cost settles `v` at `d` too (it goes on the
    /// level, not through the heap: most edges of a solved system are tight).
    fn follow(&mut self, d: f64, u: usize, v: usize, w: f64, bound: f64) {
        // Rounding may leave a tight edge a hair below zero.
        let reduced = (self.potential[v] - self.potential[u] - w).max(0.0);
        let candidate = d + reduced;
        // Nothing at or beyond the bound is settled: no need to queue it.
        if candidate < self.dist[v] && candidate < bound {
            if self.dist[v] == f64::INFINITY {
                self.reached.push(index(v));
            }
            self.dist[v] = candidate;
            if reduced == 0.0 {
                self.level.push(index(v));
            } else {
                self.heap.push(Reached(candidate, index(v)));
            }
        }
    }

    /// Dijkstra on reduced costs from `source`, settling nodes closer than
    /// `bound`; stops early when `goal` is settled and returns its distance.
    /// Settled nodes keep their distance in `dist` until [`Self::reset`].
    fn search(&mut self, source: usize, goal: Option<usize>, bound: f64) -> Option<f64> {
        self.dist[source] = 0.0;
        self.reached.push(index(source));
        self.heap.push(Reached(0.0, index(source)));
        let mut found = None;
        'settle: while let Some(Reached(d, u)) = self.heap.pop() {
            if d > self.dist[u as usize] {
                continue;
            }
            if d >= bound {
                break;
            }
            self.level.push(u);
            while let Some(x) = self.level.pop() {
                let x = x as usize;
                if Some(x) == goal {
                    found = Some(d);
                    break 'settle;
                }
                let base = self.graph.start[x] as usize..self.graph.start[x + 1] as usize;
                for p in base {
                    let (v, w) = (self.graph.to[p] as usize, self.graph.weight[p]);
                    self.follow(d, x, v, w, bound);
                }
                let mut k = self.graph.head[x];
                while k != NONE {
                    let (v, next, w) = self.graph.added[k as usize];
                    self.follow(d, x, v as usize, w, bound);
                    k = next;
                }
            }
        }
        self.heap.clear();
        self.level.clear();
        found
    }

    fn reset(&mut self) {
        for &v in &self.reached {
            self.dist[v as usize] = f64::INFINITY;
        }
        self.reached.clear();
    }

    /// The feasible range `[lo, hi]` of `x_j - x_i` (either end may be
    /// infinite).
    pub fn range(&mut self, i: usize, j: usize) -> (f64, f64) {
        let now = self.potential[j] - self.potential[i];
        let below = self.search(i, Some(j), f64::INFINITY);
        self.reset();
        let above = self.search(j, Some(i), f64::INFINITY);
        self.reset();
        (
            below.map_or(f64::NEG_INFINITY, |s| now - s),
            above.map_or(f64::INFINITY, |s| now + s),
        )
    }

    /// Fixes `x_j - x_i` to the value of its feasible range nearest to
    /// `target` and returns it. Always feasible: any value in the range
    /// extends to a solution of the whole system.
    pub fn fix_nearest(&mut self, i: usize, j: usize, target: f64) -> f64 {
        let now = self.potential[j] - self.potential[i];
        // Raising x_j widens the difference, raising x_i narrows it; the
        // other end is how far the raise may go before it reaches back.
        let (raise, other, wanted, sign) = if target >= now {
            (j, i, target - now, 1.0)
        } else {
            (i, j, now - target, -1.0)
        };
        // Within rounding of the target already: nothing to move (a search
        // with so small a bound would still walk every tight edge).
        let shift = if wanted > EPS {
            let shift = self
                .search(raise, Some(other), wanted)
                .unwrap_or(wanted)
                .min(wanted);
            // Everything the raise reaches moves by what is left of it
            // (nodes settled at distance >= shift do not move).
            for &v in &self.reached {
                let d = self.dist[v as usize];
                if d < shift {
                    self.potential[v as usize] += shift - d;
                }
            }
            self.reset();
            shift
        } else {
            0.0
        };
        let value = now + sign * shift;
        self.graph.add(i, j, value);
        self.graph.add(j, i, -value);
        value
    }

    /// The earliest solution of every constraint so far, relative to
    /// `x_source = 0` (`-inf` where `source` does not reach).
    pub fn earliest_from(&mut self, source: usize) -> Vec<f64> {
        self.search(source, None, f64::INFINITY);
        let base = self.potential[source];
        let times = self
            .dist
            .iter()
            .zip(&self.potential)
            .map(|(&d, &p)| {
                if d == f64::INFINITY {
                    f64::NEG_INFINITY
                } else {
                    p - base - d
                }
            })
            .collect();
        self.reset();
        times
    }
}

#[cfg(test)]
mod tests;
