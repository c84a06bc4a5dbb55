//! Strongly connected components of automaton graphs (through petgraph).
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
    for v in 0..n as u32 {
        for w in succ(v) {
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
}
