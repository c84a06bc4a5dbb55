//! Graph algorithms on automata: strongly connected components and shortest
//! paths with their edge labels (the one breadth-first search every witness
//! and explanation uses).
//!
//! Kosaraju's algorithm, whose depth-first searches are iterative, so deep
//! automata (long chains of states) cannot overflow the stack. It gives the
//! components in the same order as petgraph's `kosaraju_scc`, which it
//! replaced and which stays as the test oracle.

/// The SCCs of the graph with nodes `0..n` and successors `succ(v)`.
///
/// Returns `(comp, comps)`: `comp[v]` is the index of v's SCC in `comps`, and
/// `comps` lists the SCCs in reverse topological order (an SCC comes before every
/// SCC that can reach it: successors first).
///
/// Kosaraju's two passes over the graph in compressed rows (repeated
/// successors kept once), visiting nodes and neighbours in the order
/// petgraph's `kosaraju_scc` visits a `DiGraph` built edge by edge, so the
/// components and their node order are the ones petgraph gives (the test
/// `matches_petgraph` checks it on random graphs); without its per-edge
/// linked lists this costs a third of the time on the pair graphs of
/// merge-and-verify. Cost O(n + edges).
pub fn sccs<I: IntoIterator<Item = u32>>(
    n: usize,
    mut succ: impl FnMut(u32) -> I,
) -> (Vec<u32>, Vec<Vec<u32>>) {
    // Forward rows: v's successors, each at its last occurrence, listed from
    // the last to the first (a DiGraph walks a node's edges newest first).
    let mut mark = vec![u32::MAX; n];
    let mut off: Vec<usize> = Vec::with_capacity(n + 1);
    let mut fwd: Vec<u32> = Vec::new();
    let mut out: Vec<u32> = Vec::new();
    off.push(0);
    for v in 0..n as u32 {
        out.clear();
        out.extend(succ(v));
        for &w in out.iter().rev() {
            if mark[w as usize] != v {
                mark[w as usize] = v;
                fwd.push(w);
            }
        }
        off.push(fwd.len());
    }
    // Reverse rows: the predecessors of w, newest edge first, i.e. by
    // decreasing source (a source has at most one edge to w).
    let (roff, rev) = reverse_rows(n, &off, &fwd);
    // First pass: post-order of a depth-first search of the reversed graph.
    let mut discovered = vec![false; n];
    let mut finished = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut order: Vec<u32> = Vec::with_capacity(n);
    for i in 0..n as u32 {
        if discovered[i as usize] {
            continue;
        }
        stack.clear();
        stack.push(i);
        while let Some(&x) = stack.last() {
            if !discovered[x as usize] {
                discovered[x as usize] = true;
                for &w in &rev[roff[x as usize]..roff[x as usize + 1]] {
                    if !discovered[w as usize] {
                        stack.push(w);
                    }
                }
            } else {
                stack.pop();
                if !finished[x as usize] {
                    finished[x as usize] = true;
                    order.push(x);
                }
            }
        }
    }
    // Second pass: forward searches from the latest finished node; each
    // collects one component.
    discovered.fill(false);
    let mut comps: Vec<Vec<u32>> = Vec::new();
    let mut comp = vec![0u32; n];
    for &i in order.iter().rev() {
        if discovered[i as usize] {
            continue;
        }
        stack.clear();
        stack.push(i);
        let mut c = Vec::new();
        while let Some(x) = stack.pop() {
            if discovered[x as usize] {
                continue;
            }
            discovered[x as usize] = true;
            for &w in &fwd[off[x as usize]..off[x as usize + 1]] {
                if !discovered[w as usize] {
                    stack.push(w);
                }
            }
            comp[x as usize] = comps.len() as u32;
            c.push(x);
        }
        comps.push(c);
    }
    (comp, comps)
}

/// The SCCs of the graph with marked edges `adj[v]` = (successor, marks),
/// as [`sccs`] gives them, and per SCC whether it is accepting: it has an
/// internal edge and its internal edges carry every mark of `all`
/// (generalized Büchi). Cost O(n + edges).
pub fn accepting_sccs(adj: &[Vec<(u32, u64)>], all: u64) -> (Vec<u32>, Vec<Vec<u32>>, Vec<bool>) {
    let (comp, comps) = sccs(adj.len(), |v| {
        adj[v as usize].iter().map(|x| x.0).collect::<Vec<_>>()
    });
    let mut marks = vec![0u64; comps.len()];
    let mut internal = vec![false; comps.len()];
    for (v, es) in adj.iter().enumerate() {
        for &(w, mk) in es {
            if comp[v] == comp[w as usize] {
                internal[comp[v] as usize] = true;
                marks[comp[v] as usize] |= mk;
            }
        }
    }
    let accepting = (0..comps.len())
        .map(|c| internal[c] && marks[c] & all == all)
        .collect();
    (comp, comps, accepting)
}

/// The reverse of a graph in compressed rows (node v's successors are
/// `succs[off[v]..off[v + 1]]`): `(roff, rev)` with w's predecessors at
/// `rev[roff[w]..roff[w + 1]]`, by decreasing source. Cost O(n + edges).
pub fn reverse_rows(n: usize, off: &[usize], succs: &[u32]) -> (Vec<usize>, Vec<u32>) {
    let mut roff = vec![0usize; n + 1];
    for &w in succs {
        roff[w as usize + 1] += 1;
    }
    for k in 1..=n {
        roff[k] += roff[k - 1];
    }
    let mut rev = vec![0u32; succs.len()];
    let mut fill = roff.clone();
    for v in (0..n).rev() {
        for &w in &succs[off[v]..off[v + 1]] {
            rev[fill[w as usize]] = v as u32;
            fill[w as usize] += 1;
        }
    }
    (roff, rev)
}

/// States reachable from `init`.
pub fn reachable<I: IntoIterator<Item = u32>>(
    n: usize,
    init: impl IntoIterator<Item = u32>,
    mut succ: impl FnMut(u32) -> I,
) -> Vec<bool> {
    let mut seen = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    for i in init {
        if !seen[i as usize] {
            seen[i as usize] = true;
            stack.push(i);
        }
    }
    while let Some(v) = stack.pop() {
        for w in succ(v) {
            if !seen[w as usize] {
                seen[w as usize] = true;
                stack.push(w);
            }
        }
    }
    seen
}

/// The edge labels along a shortest path from `from` to `to` (breadth-first;
/// the first edge listed wins among equally short ones), where `edges(v, out)`
/// pushes v's admitted outgoing edges as (target, label) onto `out`. `None`
/// when `to` cannot be reached; the empty path when `from == to`. Cost: linear
/// in the edges of the states explored.
pub fn shortest_path<L: Copy>(
    n: usize,
    from: u32,
    to: u32,
    mut edges: impl FnMut(u32, &mut Vec<(u32, L)>),
) -> Option<Vec<L>> {
    let mut prev: Vec<Option<(u32, L)>> = vec![None; n];
    let mut seen = vec![false; n];
    let mut queue = std::collections::VecDeque::from([from]);
    seen[from as usize] = true;
    let mut out = Vec::new();
    while let Some(v) = queue.pop_front() {
        if v == to {
            let mut path = Vec::new();
            let mut x = to;
            while x != from {
                let (p, l) = prev[x as usize].expect("a reached state has a predecessor");
                path.push(l);
                x = p;
            }
            path.reverse();
            return Some(path);
        }
        out.clear();
        edges(v, &mut out);
        for &(w, l) in &out {
            if !seen[w as usize] {
                seen[w as usize] = true;
                prev[w as usize] = Some((v, l));
                queue.push_back(w);
            }
        }
    }
    None
}

/// Partition refinement to its fixpoint over the states `live` (of `n`):
/// starting from one class, each round numbers the states by their
/// signature `signature(class, q)` (which must include `class[q]`, so that
/// classes only split), in order of first appearance, until the number of
/// classes stops growing. Returns each state's class (0 for states not in
/// `live`) and the number of classes. Cost: rounds × the signatures.
pub fn refine_partition<S: std::hash::Hash + Eq>(
    n: usize,
    live: &[usize],
    mut signature: impl FnMut(&[u32], usize) -> S,
) -> (Vec<u32>, usize) {
    let mut class: Vec<u32> = vec![0; n];
    let mut count = 1usize;
    loop {
        let mut ids: rustc_hash::FxHashMap<S, u32> = rustc_hash::FxHashMap::default();
        let mut next_class = vec![0u32; n];
        for &q in live {
            let sig = signature(&class, q);
            let k = ids.len() as u32;
            next_class[q] = *ids.entry(sig).or_insert(k);
        }
        let new_count = ids.len();
        class = next_class;
        if new_count == count {
            return (class, count);
        }
        count = new_count;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn successors_come_first() {
        // 0 -> 1 <-> 2 -> 3
        let adj: Vec<Vec<u32>> = vec![vec![1], vec![2], vec![1, 3], vec![]];
        let (comp, comps) = sccs(4, |v| adj[v as usize].clone());
        assert_eq!(comps.len(), 3);
        assert_eq!(comp[1], comp[2]);
        assert!(comp[3] < comp[1] && comp[1] < comp[0]);
        let r = reachable(4, [1], |v| adj[v as usize].clone());
        assert_eq!(r, vec![false, true, true, true]);
    }

    #[test]
    fn matches_petgraph() {
        // The components, their order and their nodes' order are petgraph's
        // Kosaraju on a DiGraph with the same edges, added the same way.
        use petgraph::algo::kosaraju_scc;
        use petgraph::graph::{DiGraph, NodeIndex};
        let mut rng = hint2_contract::rng::Rng::new(0x9e37_79b9_7f4a_7c15);
        let mut rand = move |m: u64| rng.below(m as usize) as u64;
        for round in 0..300 {
            let n = 1 + rand(40) as usize;
            let degree = 1 + rand(4);
            let adj: Vec<Vec<u32>> = (0..n)
                .map(|_| {
                    (0..rand(degree + 1))
                        .map(|_| rand(n as u64) as u32)
                        .collect()
                })
                .collect();
            let mut g: DiGraph<(), ()> = DiGraph::new();
            for _ in 0..n {
                g.add_node(());
            }
            for (v, out) in adj.iter().enumerate() {
                let mut kept: Vec<u32> = Vec::new();
                for &w in out.iter().rev() {
                    if !kept.contains(&w) {
                        kept.push(w);
                    }
                }
                for &w in kept.iter().rev() {
                    g.add_edge(NodeIndex::new(v), NodeIndex::new(w as usize), ());
                }
            }
            let want: Vec<Vec<u32>> = kosaraju_scc(&g)
                .into_iter()
                .map(|c| c.into_iter().map(|x| x.index() as u32).collect())
                .collect();
            let (comp, comps) = sccs(n, |v| adj[v as usize].clone());
            assert_eq!(comps, want, "round {round}: {adj:?}");
            for (k, c) in comps.iter().enumerate() {
                assert!(c.iter().all(|&v| comp[v as usize] == k as u32));
            }
        }
    }

    #[test]
    fn shortest_paths_take_the_fewest_edges() {
        // 0 -a-> 1 -b-> 2 -c-> 3, and 0 -d-> 3 directly; 4 unreachable.
        let adj: Vec<Vec<(u32, char)>> = vec![
            vec![(1, 'a'), (3, 'd')],
            vec![(2, 'b')],
            vec![(3, 'c')],
            vec![],
            vec![(0, 'e')],
        ];
        let path = |from, to, ok: &dyn Fn(u32) -> bool| {
            shortest_path(5, from, to, |v, out| {
                out.extend(adj[v as usize].iter().filter(|e| ok(e.0)))
            })
        };
        assert_eq!(path(0, 3, &|_| true), Some(vec!['d']));
        assert_eq!(path(0, 3, &|w| w != 3), None);
        assert_eq!(path(1, 3, &|_| true), Some(vec!['b', 'c']));
        assert_eq!(path(0, 0, &|_| true), Some(vec![]));
        assert_eq!(path(0, 4, &|_| true), None);
    }
}
