//! RRT-Connect (Kuffner and LaValle, 2000) in joint space: two trees, one from the start and
//! one from the goal, each grown towards random postures and then towards the other tree's
//! newest node until they meet; the path found is then shortened by random shortcuts.
//!
//! Pure: the caller gives the sampler (postures within the joint limits) and the posture check
//! (within the box, clear of the scene and the other arm). An edge is clear when every posture
//! along it, no more than `edge_step_rad` apart in any joint, is. The planner checks the path
//! it builds from these waypoints again, with its own margins, before it moves an arm.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How hard to search.
#[derive(Debug, Clone, Copy)]
pub struct RrtConfig {
    /// Random postures drawn before giving up.
    pub max_samples: usize,
    /// Longest step a tree grows by (rad, largest joint).
    pub extend_rad: f64,
    /// Posture checks along an edge at most this far apart (rad, largest joint).
    pub edge_step_rad: f64,
    /// Shortcut attempts on the path found.
    pub shortcuts: usize,
    pub seed: u64,
}

impl Default for RrtConfig {
    fn default() -> Self {
        RrtConfig { max_samples: 3000, extend_rad: 0.3, edge_step_rad: 0.02, shortcuts: 100, seed: 0 }
    }
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn lerp(a: &[f64], b: &[f64], s: f64) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + s * (y - x)).collect()
}

/// Whether every posture from `a` to `b`, `step` apart at most, passes `clear` (`a` is taken as
/// checked).
fn edge_clear(a: &[f64], b: &[f64], step: f64, clear: &impl Fn(&[f64]) -> bool) -> bool {
    let n = (dist(a, b) / step).ceil().max(1.0) as usize;
    (1..=n).all(|k| clear(&lerp(a, b, k as f64 / n as f64)))
}

struct Tree {
    nodes: Vec<Vec<f64>>,
    parent: Vec<usize>,
}

impl Tree {
    fn new(root: &[f64]) -> Self {
        Tree { nodes: vec![root.to_vec()], parent: vec![0] }
    }

    fn nearest(&self, q: &[f64]) -> usize {
        (0..self.nodes.len())
            .min_by(|&i, &j| dist(&self.nodes[i], q).total_cmp(&dist(&self.nodes[j], q)))
            .unwrap_or(0)
    }

    /// Grows one step from the nearest node towards `q`; the new node, if its edge is clear.
    fn extend(&mut self, q: &[f64], cfg: &RrtConfig, clear: &impl Fn(&[f64]) -> bool) -> Option<usize> {
        let i = self.nearest(q);
        let from = &self.nodes[i];
        let d = dist(from, q);
        let to = if d <= cfg.extend_rad { q.to_vec() } else { lerp(from, q, cfg.extend_rad / d) };
        if !edge_clear(from, &to, cfg.edge_step_rad, clear) {
            return None;
        }
        self.nodes.push(to);
        self.parent.push(i);
        Some(self.nodes.len() - 1)
    }

    /// Grows towards `q` step by step until it reaches it (true) or is blocked.
    fn connect(&mut self, q: &[f64], cfg: &RrtConfig, clear: &impl Fn(&[f64]) -> bool) -> bool {
        loop {
            match self.extend(q, cfg, clear) {
                Some(k) if dist(&self.nodes[k], q) < 1e-12 => return true,
                Some(_) => {}
                None => return false,
            }
        }
    }

    /// The nodes from the root to `k`.
    fn path_to(&self, mut k: usize) -> Vec<Vec<f64>> {
        let mut out = vec![self.nodes[k].clone()];
        while k != 0 {
            k = self.parent[k];
            out.push(self.nodes[k].clone());
        }
        out.reverse();
        out
    }
}

/// Waypoints from `start` to `goal` (both included) whose edges are clear, or `None` when none
/// was found within `max_samples`. `start` and `goal` must be clear themselves.
pub fn connect(
    start: &[f64],
    goal: &[f64],
    mut sample: impl FnMut(&mut ChaCha8Rng) -> Vec<f64>,
    clear: impl Fn(&[f64]) -> bool,
    cfg: &RrtConfig,
) -> Option<Vec<Vec<f64>>> {
    if edge_clear(start, goal, cfg.edge_step_rad, &clear) {
        return Some(vec![start.to_vec(), goal.to_vec()]);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let (mut a, mut b) = (Tree::new(start), Tree::new(goal));
    let mut a_is_start = true;
    for _ in 0..cfg.max_samples {
        let q = sample(&mut rng);
        if let Some(k) = a.extend(&q, cfg, &clear) {
            let new = a.nodes[k].clone();
            if b.connect(&new, cfg, &clear) {
                let (from_a, from_b) = (a.path_to(k), b.path_to(b.nodes.len() - 1));
                let (mut s, mut g) = if a_is_start { (from_a, from_b) } else { (from_b, from_a) };
                g.pop(); // the meeting node, in both
                g.reverse();
                s.extend(g);
                return Some(shortcut(s, &mut rng, &clear, cfg));
            }
        }
        std::mem::swap(&mut a, &mut b);
        a_is_start = !a_is_start;
    }
    None
}

/// Removes the waypoints between two random ones whenever the edge joining them is clear.
fn shortcut(
    mut path: Vec<Vec<f64>>,
    rng: &mut ChaCha8Rng,
    clear: &impl Fn(&[f64]) -> bool,
    cfg: &RrtConfig,
) -> Vec<Vec<f64>> {
    for _ in 0..cfg.shortcuts {
        if path.len() < 3 {
            break;
        }
        let i = rng.gen_range(0..path.len() - 2);
        let j = rng.gen_range(i + 2..path.len());
        if edge_clear(&path[i], &path[j], cfg.edge_step_rad, clear) {
            path.drain(i + 1..j);
        }
    }
    path
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wall across the plane with a gap at the top: the straight line is blocked, RRT-Connect
    /// goes through the gap, and every edge of its path is clear.
    #[test]
    fn finds_a_way_round_a_wall_and_fails_when_there_is_none() {
        let wall = |gap: bool| move |q: &[f64]| !(q[0].abs() < 0.1 && (!gap || q[1] < 0.8));
        let sample = |r: &mut ChaCha8Rng| vec![r.gen_range(-1.0..1.0), r.gen_range(-1.0..1.0)];
        let cfg = RrtConfig::default();
        let (start, goal) = ([-0.5, 0.0], [0.5, 0.0]);
        let path = connect(&start, &goal, sample, wall(true), &cfg).expect("a path through the gap");
        assert_eq!(path.first().unwrap().as_slice(), start);
        assert_eq!(path.last().unwrap().as_slice(), goal);
        assert!(path.len() >= 3, "{path:?}");
        for e in path.windows(2) {
            assert!(edge_clear(&e[0], &e[1], cfg.edge_step_rad, &wall(true)), "{e:?}");
        }
        assert!(path.iter().any(|q| q[1] >= 0.8), "{path:?}");
        let cfg = RrtConfig { max_samples: 300, ..cfg };
        assert!(connect(&start, &goal, sample, wall(false), &cfg).is_none());
        // Deterministic by seed.
        let again = connect(&start, &goal, sample, wall(true), &RrtConfig::default()).unwrap();
        assert_eq!(again, path);
    }
}
