//! Graph algorithms on automata: strongly connected components (through
//! petgraph) and shortest paths with their edge labels (the one breadth-first
//! search every witness and explanation uses).
//!
//! Kosaraju's algorithm, whose depth-first searches are iterative, so deep
//! automata (long chains of states) cannot overflow the stack.

use petgraph::algo::kosaraju_scc;
use petgraph::graph::{DiGraph, NodeIndex};

/// The SCCs of the graph with nodes `0..n` and successors `succ(v)`.
///
/// Returns `(comp, comps)`: `comp[v]` is the index of v's SCC in `comps`, and
/// `comps` lists the SCCs in reverse topological order (an SCC comes before every
/// SCC that can reach it: successors first).
pub fn sccs<I: IntoIterator<Item = u32>>(
    n: usize,
    mut succ: impl FnMut(u32) -> I,
) -> (Vec<u32>, Vec<Vec<u32>>) {
    let mut g: DiGraph<(), ()> = DiGraph::with_capacity(n, n * 2);
    for _ in 0..n {
        g.add_node(());
    }
    // Repeated successors (many letters, one target) are added once, at their
    // last occurrence: petgraph walks a node's edges newest first, so the
    // searches meet every node in the same order as with the repeats, and the
    // SCCs come out in the same order; the graph just has fewer edges.
    let mut mark = vec![u32::MAX; n];
    let mut out: Vec<u32> = Vec::new();
    for v in 0..n as u32 {
        out.clear();
        out.extend(succ(v));
        let mut kept: Vec<u32> = Vec::with_capacity(out.len());
        for &w in out.iter().rev() {
            if mark[w as usize] != v {
                mark[w as usize] = v;
                kept.push(w);
            }
        }
        for &w in kept.iter().rev() {
            g.add_edge(NodeIndex::new(v as usize), NodeIndex::new(w as usize), ());
        }
    }
    let comps: Vec<Vec<u32>> = kosaraju_scc(&g)
        .into_iter()
        .map(|c| c.into_iter().map(|x| x.index() as u32).collect())
        .collect();
    let mut comp = vec![0u32; n];
    for (k, c) in comps.iter().enumerate() {
        for &v in c {
            comp[v as usize] = k as u32;
        }
    }
    (comp, comps)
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
