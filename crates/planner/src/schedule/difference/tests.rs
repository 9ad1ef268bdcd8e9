use proptest::prelude::*;

use super::*;

#[test]
fn earliest_times_follow_the_longest_paths() {
    // 0 = origin; x1 >= 2; x2 >= x1 + 1; x2 >= 5; x3 = x2 - 4.
    let mut s = System::new(4);
    for v in 1..4 {
        s.at_least(0, v, 0.0, 0);
    }
    s.at_least(0, 1, 2.0, 1);
    s.at_least(1, 2, 1.0, 2);
    s.at_least(0, 2, 5.0, 3);
    s.equal(2, 3, -4.0, 4);
    let d = s.longest_from(0).unwrap();
    assert_eq!(d, vec![0.0, 2.0, 5.0, 1.0]);
}

#[test]
fn an_equality_pulls_a_point_later_through_the_chain() {
    // x3 = x1 - 3 and x3 >= 0 force x1 >= 3.
    let mut s = System::new(4);
    for v in 1..4 {
        s.at_least(0, v, 0.0, 0);
    }
    s.equal(1, 3, -3.0, 7);
    let d = s.longest_from(0).unwrap();
    assert_eq!(d[1], 3.0);
    assert_eq!(d[3], 0.0);
}

#[test]
fn a_positive_cycle_is_reported_with_its_edges() {
    // start = 2, end = 0, end >= start + 0.5: infeasible.
    let mut s = System::new(3);
    s.at_least(0, 1, 0.0, 0);
    s.at_least(0, 2, 0.0, 0);
    s.equal(0, 1, 2.0, 10);
    s.equal(0, 2, 0.0, 11);
    s.at_least(1, 2, 0.5, 12);
    let cycle = s.longest_from(0).unwrap_err();
    let mut tags: Vec<u32> = cycle.iter().map(|e| e.tag).collect();
    tags.sort();
    tags.dedup();
    // Either start = 2 or nothing before the block start closes the cycle.
    assert!(tags == [10, 11, 12] || tags == [0, 11, 12], "{tags:?}");
    let total: f64 = cycle.iter().map(|e| e.weight).sum();
    assert!(total > 0.0, "cycle weight {total}");
    // The cycle is closed.
    for w in cycle.windows(2) {
        assert_eq!(w[0].to, w[1].from);
    }
    assert_eq!(cycle.last().unwrap().to, cycle[0].from);
}

#[test]
fn consistent_equality_cycles_are_feasible_despite_rounding() {
    // x1 = x0 + 0.1, x2 = x1 + 0.2, x2 = x0 + 0.3 (0.1 + 0.2 != 0.3 in binary).
    let mut s = System::new(3);
    s.equal(0, 1, 0.1, 0);
    s.equal(1, 2, 0.2, 0);
    s.equal(0, 2, 0.3, 0);
    assert!(s.longest_from(0).is_ok());
}

#[test]
fn a_star_of_equalities_stays_where_it_is_put() {
    // One speech start with 300 words tied to it at irregular offsets, the
    // shape that made an all-pairs table grow by rounding.
    let n = 302;
    let mut s = System::new(n);
    for v in 1..n {
        s.at_least(0, v, 0.0, 0);
    }
    for v in 2..n {
        s.equal(1, v, 0.1 * (v as f64) + 1.0 / 3.0, 1);
    }
    let earliest = s.longest_from(0).unwrap();
    assert_eq!(earliest[1], 0.0);
    let mut fixing = Fixing::new(&s, earliest);
    for v in 2..n - 1 {
        let got = fixing.fix_nearest(v, v + 1, 7.0);
        assert!((got - 0.1).abs() < 1e-9, "{got}");
    }
    let times = fixing.earliest_from(0);
    assert!(times[1].abs() < 1e-9, "{}", times[1]);
    assert!((times[n - 1] - (0.1 * (n - 1) as f64 + 1.0 / 3.0)).abs() < 1e-9);
}

#[test]
fn ranges_and_nearest_fixing() {
    // x1 - x0 in [1, 4] (x1 >= x0 + 1, x0 >= x1 - 4); x2 >= x1 + 1; x2 <= x0 + 6.
    let mut s = System::new(3);
    s.at_least(0, 1, 1.0, 0);
    s.at_least(1, 0, -4.0, 0);
    s.at_least(1, 2, 1.0, 0);
    s.at_least(2, 0, -6.0, 0);
    let earliest = s.longest_from(0).unwrap();
    let mut d = Fixing::new(&s, earliest.clone());
    assert_eq!(d.range(0, 1), (1.0, 4.0));
    assert_eq!(d.range(1, 2), (1.0, 5.0));
    // Wanting x2 - x1 = 10 gives the largest feasible 5, which pins x1 - x0 to 1.
    assert_eq!(d.fix_nearest(1, 2, 10.0), 5.0);
    assert_eq!(d.range(0, 1), (1.0, 1.0));
    assert_eq!(d.range(0, 2), (6.0, 6.0));
    // A target inside the range is taken as it is.
    let mut d = Fixing::new(&s, earliest);
    assert_eq!(d.fix_nearest(0, 1, 2.5), 2.5);
    assert_eq!(d.range(1, 2), (1.0, 3.5));
    assert_eq!(d.earliest_from(0), vec![0.0, 2.5, 3.5]);
}

/// Longest paths from `source` by plain Bellman–Ford over an edge list:
/// the reference the sparse searches are checked against.
fn reference_longest(n: usize, edges: &[(usize, usize, f64)], source: usize) -> Vec<f64> {
    let mut d = vec![f64::NEG_INFINITY; n];
    d[source] = 0.0;
    for _ in 0..n {
        for &(a, b, w) in edges {
            if d[a] > f64::NEG_INFINITY && d[a] + w > d[b] {
                d[b] = d[a] + w;
            }
        }
    }
    d
}

/// Whether the edges have a positive cycle (a relaxation still possible
/// after n rounds from a virtual source reaching every node).
fn reference_feasible(n: usize, edges: &[(usize, usize, f64)]) -> bool {
    let mut d = vec![0.0f64; n];
    for _ in 0..n {
        for &(a, b, w) in edges {
            if d[a] + w > d[b] {
                d[b] = d[a] + w;
            }
        }
    }
    edges.iter().all(|&(a, b, w)| d[a] + w <= d[b] + 1e-9)
}

/// The greedy fixing done the slow way: the range of each difference from
/// two full Bellman–Ford runs on everything fixed so far.
fn reference_fixing(
    n: usize,
    edges: &[(usize, usize, f64)],
    wishes: &[(usize, usize, f64)],
) -> (Vec<f64>, Vec<f64>) {
    let mut edges = edges.to_vec();
    let mut values = Vec::new();
    for &(i, j, target) in wishes {
        let lo = reference_longest(n, &edges, i)[j];
        let hi = -reference_longest(n, &edges, j)[i];
        let value = if hi < lo { lo } else { target.clamp(lo, hi) };
        edges.push((i, j, value));
        edges.push((j, i, -value));
        values.push(value);
    }
    (values, reference_longest(n, &edges, 0))
}

/// Small random systems: node 0 is the block start, every node lies at or
/// after it, and random inequalities and equalities on a 0.05 s grid.
fn small_system() -> impl Strategy<Value = (usize, Vec<(usize, usize, f64)>)> {
    (2usize..9).prop_flat_map(|n| {
        let edge = (0..n, 0..n, -40i32..60, any::<bool>());
        (Just(n), prop::collection::vec(edge, 0..16)).prop_map(|(n, raw)| {
            let mut edges: Vec<(usize, usize, f64)> = (1..n).map(|v| (0, v, 0.0)).collect();
            for (a, b, w, equal) in raw {
                if a == b {
                    continue;
                }
                let w = w as f64 * 0.05;
                edges.push((a, b, w));
                if equal {
                    edges.push((b, a, -w));
                }
            }
            (n, edges)
        })
    })
}

fn system_of(n: usize, edges: &[(usize, usize, f64)]) -> System {
    let mut s = System::new(n);
    for &(a, b, w) in edges {
        s.at_least(a, b, w, 0);
    }
    s
}

proptest! {
    #[test]
    fn feasibility_and_earliest_times_match_the_reference((n, edges) in small_system()) {
        let s = system_of(n, &edges);
        match s.longest_from(0) {
            Ok(d) => {
                prop_assert!(reference_feasible(n, &edges));
                let r = reference_longest(n, &edges, 0);
                for v in 0..n {
                    prop_assert!((d[v] - r[v]).abs() < 1e-6, "node {v}: {} vs {}", d[v], r[v]);
                }
            }
            Err(cycle) => {
                prop_assert!(!reference_feasible(n, &edges));
                let total: f64 = cycle.iter().map(|e| e.weight).sum();
                prop_assert!(total > 0.0);
                prop_assert_eq!(cycle.last().unwrap().to, cycle[0].from);
            }
        }
    }

    #[test]
    fn fixing_matches_the_reference(
        (n, edges) in small_system(),
        raw in prop::collection::vec((0usize..9, 0usize..9, -20i32..80), 1..10),
    ) {
        let s = system_of(n, &edges);
        let Ok(earliest) = s.longest_from(0) else { return Ok(()) };
        let wishes: Vec<(usize, usize, f64)> = raw
            .into_iter()
            .filter(|&(i, j, _)| i < n && j < n && i != j)
            .map(|(i, j, t)| (i, j, t as f64 * 0.05))
            .collect();
        let (values, times) = reference_fixing(n, &edges, &wishes);
        let mut fixing = Fixing::new(&s, earliest);
        for (k, &(i, j, target)) in wishes.iter().enumerate() {
            let got = fixing.fix_nearest(i, j, target);
            prop_assert!((got - values[k]).abs() < 1e-6, "wish {k}: {got} vs {}", values[k]);
        }
        let got = fixing.earliest_from(0);
        for v in 0..n {
            prop_assert!((got[v] - times[v]).abs() < 1e-6, "node {v}: {} vs {}", got[v], times[v]);
        }
    }
    #[test]
    fn preferred_weights_match_the_reference_with_those_weights(
        (n, edges) in small_system(),
        raise in prop::collection::vec((0u8..4, any::<bool>()), 24),
    ) {
        // Each edge may prefer a longer weight; those tagged 1 are searched
        // at it, the others at their own.
        let mut s = System::new(n);
        let mut weighed = Vec::new();
        for (k, &(a, b, w)) in edges.iter().enumerate() {
            let (extra, prefer) = raise[k % raise.len()];
            let preferred = w + f64::from(extra) * 0.05;
            s.at_least_preferring(a, b, w, preferred, usize::from(prefer));
            weighed.push((a, b, if prefer { preferred } else { w }));
        }
        let solver = Solver::new(s);
        match solver.longest_preferring(0, |e| e.tag == 1) {
            Ok(d) => {
                prop_assert!(reference_feasible(n, &weighed));
                let r = reference_longest(n, &weighed, 0);
                for v in 0..n {
                    prop_assert!((d[v] - r[v]).abs() < 1e-6, "node {v}: {} vs {}", d[v], r[v]);
                }
            }
            Err(cycle) => {
                prop_assert!(!reference_feasible(n, &weighed));
                let total: f64 = cycle
                    .iter()
                    .map(|e| if e.tag == 1 { e.preferred } else { e.weight })
                    .sum();
                prop_assert!(total > 0.0);
                prop_assert_eq!(cycle.last().unwrap().to, cycle[0].from);
            }
        }
        // The same adjacency at the plain weights.
        prop_assert_eq!(solver.longest_from(0).is_ok(), reference_feasible(n, &edges));
    }
    #[test]
    fn the_fixed_values_do_not_depend_on_the_solution_started_from(
        (n, edges) in small_system(),
        extra in prop::collection::vec((0usize..9, 0usize..9, 0i32..40), 0..6),
        raw in prop::collection::vec((0usize..9, 0usize..9, -20i32..80), 1..10),
    ) {
        // The scheduler starts the fixing from the earliest times with
        // preferred durations where it can, else from the earliest times.
        let s = system_of(n, &edges);
        let Ok(earliest) = s.longest_from(0) else { return Ok(()) };
        let mut more = s.clone();
        for &(a, b, w) in extra.iter().filter(|&&(a, b, _)| a < n && b < n && a != b) {
            more.at_least(a, b, f64::from(w) * 0.05, 0);
        }
        let Ok(later) = more.longest_from(0) else { return Ok(()) };
        let mut from_earliest = Fixing::new(&s, earliest);
        let mut from_later = Fixing::new(&s, later);
        for (i, j, t) in raw.into_iter().filter(|&(i, j, _)| i < n && j < n && i != j) {
            let target = f64::from(t) * 0.05;
            let a = from_earliest.fix_nearest(i, j, target);
            let b = from_later.fix_nearest(i, j, target);
            prop_assert!((a - b).abs() < 1e-6, "x{j} - x{i}: {a} vs {b}");
        }
        let (a, b) = (from_earliest.earliest_from(0), from_later.earliest_from(0));
        for v in 0..n {
            prop_assert!((a[v] - b[v]).abs() < 1e-6, "node {v}: {} vs {}", a[v], b[v]);
        }
    }
}
