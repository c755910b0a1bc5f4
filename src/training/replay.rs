//! Experience replay: a capacity-bounded store of per-step samples grouped by episode, oldest
//! evicted first, with mini-batches that always contain the newest episode (the paper's scheme).

use std::collections::VecDeque;

use rand::seq::index::sample as sample_indices;
use rand::Rng;

use crate::error::{Error, Result};

/// One stored item with the episode it came from.
#[derive(Debug, Clone)]
pub struct Entry<T> {
    /// Sequence number of the episode (0 for the first episode ever pushed).
    pub episode: u64,
    pub item: T,
}

/// A first-in-first-out replay buffer of at most `capacity` items.
#[derive(Debug, Clone)]
pub struct ReplayBuffer<T> {
    capacity: usize,
    entries: VecDeque<Entry<T>>,
    episodes_pushed: u64,
}

impl<T> ReplayBuffer<T> {
    /// An empty buffer holding at most `capacity` (> 0) items.
    pub fn new(capacity: usize) -> Result<Self> {
        if capacity == 0 {
            return Err(Error::invalid("replay capacity must be > 0"));
        }
        Ok(ReplayBuffer { capacity, entries: VecDeque::new(), episodes_pushed: 0 })
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Number of episodes pushed so far (evicted ones included).
    pub fn episodes_pushed(&self) -> u64 {
        self.episodes_pushed
    }

    /// Sequence number of the newest episode, if any is stored.
    pub fn newest_episode(&self) -> Option<u64> {
        self.entries.back().map(|e| e.episode)
    }

    /// Adds one episode's items as the newest episode, evicting the oldest items until the
    /// buffer fits its capacity again (an episode longer than the capacity keeps only its last
    /// `capacity` items). Empty episodes are ignored. Returns the episode's sequence number.
    pub fn push_episode(&mut self, items: impl IntoIterator<Item = T>) -> u64 {
        let episode = self.episodes_pushed;
        let before = self.entries.len();
        self.entries.extend(items.into_iter().map(|item| Entry { episode, item }));
        if self.entries.len() > before {
            self.episodes_pushed += 1;
        }
        while self.entries.len() > self.capacity {
            self.entries.pop_front();
        }
        episode
    }

    /// The item at position `i` (0 = oldest).
    pub fn get(&self, i: usize) -> Option<&Entry<T>> {
        self.entries.get(i)
    }

    pub fn iter(&self) -> impl Iterator<Item = &Entry<T>> {
        self.entries.iter()
    }

    /// Positions of a mini-batch of `min(batch_size, len)` distinct items.
    ///
    /// Every stored item of the newest episode is in it; the rest is drawn uniformly without
    /// replacement from the older items. When the newest episode alone holds more than
    /// `batch_size` items, the batch is a uniform subset of that episode.
    pub fn batch_indices(&self, batch_size: usize, rng: &mut impl Rng) -> Vec<usize> {
        let len = self.entries.len();
        let size = batch_size.min(len);
        let Some(newest) = self.newest_episode() else { return Vec::new() };
        // The newest episode occupies the tail of the deque.
        let first_newest = self.entries.iter().rposition(|e| e.episode != newest).map_or(0, |p| p + 1);
        let newest_len = len - first_newest;
        if newest_len >= size {
            let mut idx: Vec<usize> = sample_indices(rng, newest_len, size).into_iter().map(|i| first_newest + i).collect();
            idx.sort_unstable();
            return idx;
        }
        let mut idx: Vec<usize> = sample_indices(rng, first_newest, size - newest_len).into_iter().collect();
        idx.extend(first_newest..len);
        idx.sort_unstable();
        idx
    }
}

impl<T> ReplayBuffer<T> {
    /// One epoch of behaviour cloning: every stored position exactly once, in a uniformly random
    /// order, cut into mini-batches of `batch_size` (the last may be smaller), each sorted.
    ///
    /// Unlike [`ReplayBuffer::batch_indices`], no episode is favoured: cloning a fixed set of
    /// guiding episodes must see all of them alike (with the newest-episode rule and episodes
    /// longer than the batch, every warm-start batch would come from the last episode alone).
    pub fn epoch_batches(&self, batch_size: usize, rng: &mut impl Rng) -> Vec<Vec<usize>> {
        let len = self.entries.len();
        if len == 0 || batch_size == 0 {
            return Vec::new();
        }
        let order: Vec<usize> = sample_indices(rng, len, len).into_iter().collect();
        order
            .chunks(batch_size)
            .map(|c| {
                let mut b = c.to_vec();
                b.sort_unstable();
                b
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn eviction_is_oldest_first_and_batches_hold_the_newest_episode() {
        let mut b = ReplayBuffer::new(10).unwrap();
        b.push_episode(0..4);
        b.push_episode(4..8);
        b.push_episode(8..13);
        assert_eq!(b.len(), 10);
        let items: Vec<i32> = b.iter().map(|e| e.item).collect();
        assert_eq!(items, (3..13).collect::<Vec<_>>());
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let idx = b.batch_indices(7, &mut rng);
        assert_eq!(idx.len(), 7);
        for k in 8..13 {
            assert!(idx.iter().any(|&i| b.get(i).unwrap().item == k));
        }
    }

    #[test]
    fn an_epoch_visits_every_item_once_whatever_the_episodes() {
        let mut b = ReplayBuffer::new(100).unwrap();
        b.push_episode(0..10);
        b.push_episode(10..40);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let batches = b.epoch_batches(16, &mut rng);
        assert_eq!(batches.iter().map(Vec::len).collect::<Vec<_>>(), vec![16, 16, 8]);
        let mut all: Vec<usize> = batches.concat();
        all.sort_unstable();
        assert_eq!(all, (0..40).collect::<Vec<_>>());
        // The older episode is not crowded out by the newer, longer one.
        assert!(batches[0].iter().any(|&i| i < 10) || batches[1].iter().any(|&i| i < 10));
        assert!(ReplayBuffer::<u8>::new(4).unwrap().epoch_batches(2, &mut rng).is_empty());
    }
}
