//! Short-term memory: the activation map of one layer (paper Eq. 3) and the clocks that
//! connect the layers.
//!
//! With `A = 1/2` as integer halving and `I = 2^(D-1)`, the activation of a node is a D-bit
//! shift register: bit `D-1-k` is set exactly when the node won `k` updates ago. A node that
//! won twice inside the last D updates has two bits set. Because at most D nodes are non-zero,
//! the map is kept together with a ring of the last D winners, and an update touches only
//! those nodes instead of halving the whole layer.

use crate::error::HsomeError;

/// Largest supported STM capacity `D` (activations are stored as `u16`).
pub const MAX_STM_CAPACITY: usize = 16;

/// An update in which no node won: during reproduction, a completed window that matches no
/// stored node and that nothing above expects (docs/algorithm.md §6). Every activation is
/// halved (Eq. 3 with no winner) and the slot counts as a time step that matches nothing.
pub(crate) const NO_WINNER: u32 = u32::MAX;

/// Checks `1 <= d <= 16`.
pub(crate) fn check_capacity(d: usize) -> Result<(), HsomeError> {
    if (1..=MAX_STM_CAPACITY).contains(&d) {
        Ok(())
    } else {
        Err(HsomeError::config(
            "stm_capacity",
            format!(
                "the short-term memory capacity D must be between 1 and {MAX_STM_CAPACITY}, got {d}"
            ),
        ))
    }
}

/// The activation map of one layer: Eq. 3 applied exactly, as a D-bit shift register per node.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Stm {
    capacity: usize,
    activations: Vec<u16>,
    /// Last `len` winners; `ring[(head + D - 1 - k) % D]` won `k` updates ago.
    ring: [u32; MAX_STM_CAPACITY],
    head: usize,
    len: usize,
}

impl Stm {
    /// An empty map of `nodes` nodes with capacity `capacity` (D, 1..=16).
    pub fn new(nodes: usize, capacity: usize) -> Result<Stm, HsomeError> {
        check_capacity(capacity)?;
        if nodes == 0 || nodes >= NO_WINNER as usize {
            return Err(HsomeError::config(
                "nodes",
                format!(
                    "a layer needs between 1 and {} nodes, got {nodes}",
                    NO_WINNER - 1
                ),
            ));
        }
        Ok(Stm {
            capacity,
            activations: vec![0; nodes],
            ring: [0; MAX_STM_CAPACITY],
            head: 0,
            len: 0,
        })
    }

    /// Capacity D.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Number of nodes of the layer.
    pub fn nodes(&self) -> usize {
        self.activations.len()
    }

    /// Forgets everything (all activations 0).
    pub fn reset(&mut self) {
        self.clear_activations();
        self.len = 0;
        self.head = 0;
    }

    /// One update of Eq. 3: every activation is halved (integer division) and `winner`
    /// gains `2^(D-1)`.
    pub fn activate(&mut self, winner: usize) -> Result<(), HsomeError> {
        if winner >= self.activations.len() {
            return Err(HsomeError::config(
                "winner",
                format!(
                    "node {winner} does not exist in a layer of {} nodes",
                    self.activations.len()
                ),
            ));
        }
        self.activate_unchecked(winner as u32);
        Ok(())
    }

    #[inline]
    pub(crate) fn activate_unchecked(&mut self, winner: u32) {
        let d = self.capacity;
        // Halving drops the oldest bit; shifting every remembered node is equivalent and
        // touches at most D nodes.
        self.clear_activations();
        self.ring[self.head] = winner;
        self.head = if self.head + 1 == d { 0 } else { self.head + 1 };
        if self.len < d {
            self.len += 1;
        }
        for age in 0..self.len {
            let node = self.ring[self.slot(age)];
            if node != NO_WINNER {
                self.activations[node as usize] |= 1 << (d - 1 - age);
            }
        }
    }

    /// Where in `ring` the winner of `age < D` updates ago is: `(head + D - 1 - age) % D`
    /// without the division (`D` is known only at run time, and a 64-bit `div` takes tens
    /// of cycles; a reproduction step took about ten of them).
    #[inline(always)]
    fn slot(&self, age: usize) -> usize {
        let i = self.head + self.capacity - 1 - age;
        if i >= self.capacity {
            i - self.capacity
        } else {
            i
        }
    }

    fn clear_activations(&mut self) {
        for &node in &self.ring[..self.len] {
            if node != NO_WINNER {
                self.activations[node as usize] = 0;
            }
        }
    }

    /// The activation of every node.
    pub fn activations(&self) -> &[u16] {
        &self.activations
    }

    /// Number of updates remembered (at most D).
    pub fn remembered(&self) -> usize {
        self.len
    }

    /// The winner of `k` updates ago (`k = 0` is the latest), if still remembered and if a
    /// node won that update.
    pub fn winner_ago(&self, k: usize) -> Option<usize> {
        if k >= self.len {
            return None;
        }
        let node = self.ring[self.slot(k)];
        (node != NO_WINNER).then_some(node as usize)
    }

    /// Writes the last `p` winners, oldest first, into `out[..p]` ([`NO_WINNER`] for an
    /// update that no node won).
    ///
    /// # Panics
    /// If `p` exceeds the number of remembered updates or `out` is shorter than `p`.
    #[inline]
    pub(crate) fn window_into(&self, p: usize, out: &mut [u32]) {
        assert!(p <= self.len, "window longer than the memory");
        for (e, slot) in out[..p].iter_mut().enumerate() {
            // Element e of a window of p was won p-1-e updates ago.
            *slot = self.ring[self.slot(p - 1 - e)];
        }
    }

    /// Decodes the activation map itself (not the ring) into the remembered winners, oldest
    /// first, by the positions of the set bits. Allocates; meant for inspection and tests.
    pub fn decode(&self) -> Vec<usize> {
        let d = self.capacity;
        let mut by_bit: Vec<Option<usize>> = vec![None; d];
        for (node, &a) in self.activations.iter().enumerate() {
            for (bit, slot) in by_bit.iter_mut().enumerate() {
                if a & (1 << bit) != 0 {
                    *slot = Some(node);
                }
            }
        }
        by_bit.into_iter().flatten().collect()
    }
}

/// The short-term memory of a whole hierarchy: one [`Stm`] per level and the clocks.
///
/// Level 0 updates on every step; level `l` updates when level `l-1` has completed a window
/// of D updates, i.e. every `D^l` steps. `fill[l]` (l >= 1) counts the level-(l-1) updates in
/// the current level-l window (`p_l` in docs/training.md §3, "Clocks").
#[derive(Debug, Clone)]
pub(crate) struct Memory {
    pub(crate) levels: Vec<Stm>,
    pub(crate) fill: Vec<usize>,
    pub(crate) winners: Vec<Option<usize>>,
    window: [u32; MAX_STM_CAPACITY],
}

impl Memory {
    pub(crate) fn new(sizes: &[usize], d: usize) -> Result<Memory, HsomeError> {
        let levels = sizes
            .iter()
            .map(|&n| Stm::new(n, d))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Memory {
            fill: vec![0; levels.len()],
            winners: vec![None; levels.len()],
            levels,
            window: [0; MAX_STM_CAPACITY],
        })
    }

    pub(crate) fn capacity(&self) -> usize {
        self.levels[0].capacity()
    }

    pub(crate) fn reset(&mut self) {
        for stm in &mut self.levels {
            stm.reset();
        }
        self.fill.fill(0);
        self.winners.fill(None);
    }

    /// The live window of level `l-1` as seen by level `l`: its last `fill[l]` winners.
    #[inline]
    pub(crate) fn live_window(&self, l: usize, out: &mut [u32]) -> usize {
        let p = self.fill[l];
        self.levels[l - 1].window_into(p, out);
        p
    }

    /// Activates `bottom` at level 0 and runs the clocks: each level whose window of D
    /// updates completes activates the node `choose(level, window)` one level up
    /// ([`NO_WINNER`]: an update that no node wins).
    pub(crate) fn step<E>(
        &mut self,
        bottom: u32,
        mut choose: impl FnMut(usize, &[u32]) -> Result<u32, E>,
    ) -> Result<(), E> {
        let d = self.capacity();
        self.levels[0].activate_unchecked(bottom);
        self.winners[0] = Some(bottom as usize);
        for l in 1..self.levels.len() {
            self.fill[l] += 1;
            if self.fill[l] < d {
                break;
            }
            self.complete(l, d, &mut choose)?;
        }
        Ok(())
    }

    /// Encodes every unfinished window as a partial window, lowest level first (the end of a
    /// demonstration). A partial window of level `l` is one update of level `l`, which may in
    /// turn complete or extend the window above.
    pub(crate) fn flush<E>(
        &mut self,
        mut choose: impl FnMut(usize, &[u32]) -> Result<u32, E>,
    ) -> Result<(), E> {
        for l in 1..self.levels.len() {
            let p = self.fill[l];
            if p > 0 {
                self.complete(l, p, &mut choose)?;
                if l + 1 < self.levels.len() {
                    self.fill[l + 1] += 1;
                }
            }
        }
        Ok(())
    }

    fn complete<E>(
        &mut self,
        l: usize,
        p: usize,
        choose: &mut impl FnMut(usize, &[u32]) -> Result<u32, E>,
    ) -> Result<(), E> {
        self.levels[l - 1].window_into(p, &mut self.window);
        self.fill[l] = 0;
        let node = choose(l, &self.window[..p])?;
        self.levels[l].activate_unchecked(node);
        self.winners[l] = (node != NO_WINNER).then_some(node as usize);
        Ok(())
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn activation_is_a_shift_register() {
        let mut stm = Stm::new(5, 4).unwrap();
        stm.activate(2).unwrap();
        assert_eq!(stm.activations(), &[0, 0, 0b1000, 0, 0]);
        stm.activate(2).unwrap();
        assert_eq!(stm.activations(), &[0, 0, 0b1100, 0, 0]);
        stm.activate(4).unwrap();
        assert_eq!(stm.activations(), &[0, 0, 0b0110, 0, 0b1000]);
        stm.activate(0).unwrap();
        stm.activate(1).unwrap();
        // 2 won 3 and 4 updates ago: only the bit of 3 updates ago is left.
        assert_eq!(stm.activations(), &[0b0100, 0b1000, 0b0001, 0, 0b0010]);
        assert_eq!(stm.decode(), vec![2, 4, 0, 1]);
        stm.reset();
        assert!(stm.activations().iter().all(|&a| a == 0));
    }

    #[test]
    fn an_update_without_a_winner_only_decays() {
        let mut stm = Stm::new(3, 2).unwrap();
        stm.activate(1).unwrap();
        stm.activate_unchecked(NO_WINNER);
        assert_eq!(stm.activations(), &[0, 0b01, 0]);
        assert_eq!(stm.winner_ago(0), None);
        assert_eq!(stm.winner_ago(1), Some(1));
        let mut window = [0; 2];
        stm.window_into(2, &mut window);
        assert_eq!(window, [1, NO_WINNER]);
        stm.activate_unchecked(NO_WINNER);
        assert!(stm.activations().iter().all(|&a| a == 0));
        stm.reset();
        assert_eq!(stm.remembered(), 0);
    }

    #[test]
    fn capacity_outside_1_to_16_is_rejected() {
        assert!(Stm::new(3, 0).is_err());
        assert!(Stm::new(3, 17).is_err());
        assert!(Stm::new(3, 16).is_ok());
        assert!(Stm::new(3, 4).unwrap().activate(3).is_err());
    }

    #[test]
    fn clocks_run_level_l_every_d_to_the_l_steps() {
        let mut mem = Memory::new(&[4, 4, 4], 2).unwrap();
        let mut calls = Vec::new();
        for t in 0..8u32 {
            mem.step::<()>(t % 4, |l, w| {
                calls.push((t, l, w.to_vec()));
                Ok(0)
            })
            .unwrap();
        }
        let levels: Vec<(u32, usize)> = calls.iter().map(|(t, l, _)| (*t, *l)).collect();
        assert_eq!(levels, vec![(1, 1), (3, 1), (3, 2), (5, 1), (7, 1), (7, 2)]);
        assert_eq!(calls[0].2, vec![0, 1]);
        assert_eq!(calls[1].2, vec![2, 3]);
    }
}
