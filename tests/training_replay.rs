#![cfg(feature = "train")]
//! Replay buffer: capacity, oldest-first eviction, mini-batches that always hold the newest episode.

use ocean_nav::training::replay::ReplayBuffer;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn capacity_is_kept_by_evicting_the_oldest_items_first() {
    let mut b: ReplayBuffer<(u32, u32)> = ReplayBuffer::new(25).unwrap();
    let lengths = [7u32, 3, 10, 6, 9, 1, 12];
    let mut all = Vec::new();
    for (e, &n) in lengths.iter().enumerate() {
        let items: Vec<(u32, u32)> = (0..n).map(|s| (e as u32, s)).collect();
        all.extend(items.clone());
        b.push_episode(items);
        assert!(b.len() <= 25);
        // What is stored is exactly the newest items, in order.
        let stored: Vec<(u32, u32)> = b.iter().map(|e| e.item).collect();
        let start = all.len().saturating_sub(25);
        assert_eq!(stored, all[start..].to_vec());
    }
    assert_eq!(b.episodes_pushed(), lengths.len() as u64);
    assert_eq!(b.newest_episode(), Some(6));
    // An episode longer than the capacity keeps its last items.
    b.push_episode((0..40).map(|s| (99, s)));
    assert_eq!(b.len(), 25);
    assert_eq!(b.get(0).unwrap().item, (99, 15));
    // Empty episodes change nothing.
    b.push_episode(Vec::new());
    assert_eq!(b.newest_episode(), Some(7));
    assert!(ReplayBuffer::<u8>::new(0).is_err());
}

#[test]
fn every_batch_holds_the_whole_newest_episode_and_distinct_items() {
    let mut b: ReplayBuffer<(u32, u32)> = ReplayBuffer::new(100).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut older_seen = std::collections::HashSet::new();
    for e in 0..30u32 {
        let n = 3 + (e * 7) % 11;
        b.push_episode((0..n).map(|s| (e, s)));
        for batch in [1usize, 5, 16, 40, 500] {
            let idx = b.batch_indices(batch, &mut rng);
            assert_eq!(idx.len(), batch.min(b.len()));
            let mut sorted = idx.clone();
            sorted.dedup();
            assert_eq!(sorted.len(), idx.len(), "indices repeat");
            let newest: Vec<usize> = (0..b.len()).filter(|&i| b.get(i).unwrap().item.0 == e).collect();
            let in_batch = idx.iter().filter(|&&i| b.get(i).unwrap().item.0 == e).count();
            // The newest episode is in the batch whole, or fills it.
            assert_eq!(in_batch, newest.len().min(batch), "episode {e}, batch {batch}");
            for &i in &idx {
                if b.get(i).unwrap().item.0 != e {
                    older_seen.insert(b.get(i).unwrap().item);
                }
            }
        }
    }
    // The rest of the batches is spread over the older items, not stuck on a few.
    assert!(older_seen.len() > 150, "{}", older_seen.len());
    // Batches are a function of the generator.
    let a = b.batch_indices(40, &mut ChaCha8Rng::seed_from_u64(9));
    assert_eq!(a, b.batch_indices(40, &mut ChaCha8Rng::seed_from_u64(9)));
}

/// The warm start clones every guiding sample, not only those the replay keeps (issue #18: the
/// default recipe's 120 warm-start episodes, 36 000 samples, overflowed the 10 000-sample
/// replay, so behaviour cloning saw the newest 33 episodes).
#[test]
fn the_warm_start_passes_over_all_its_guiding_samples_when_the_replay_is_smaller() {
    use ocean_nav::training::{TrainConfig, Trainer};
    let updates = |all: bool| {
        let mut c = TrainConfig::preset("tiny").unwrap();
        c.warm_start_all_samples = all;
        c.warm_start_episodes = 3;
        c.warm_start_epochs = 1;
        c.warm_start_batch_size = 16;
        c.batch_size = 16;
        c.chunk_size = 16;
        c.replay_capacity = 40;
        c.threads = 1;
        let mut t = Trainer::new(c).unwrap();
        let log = t.warm_start(std::time::Instant::now()).unwrap();
        // The replay keeps its capacity either way.
        assert!(t.replay_len() <= 40);
        (log.updates, log.guide_episodes)
    };
    let (all, episodes) = updates(true);
    let (kept, _) = updates(false);
    assert_eq!(episodes, 3);
    // 3 tiny episodes of up to 40 steps: more than the 40 the replay keeps.
    assert!(all > kept, "{all} updates over all samples, {kept} over the replay's");
    assert_eq!(kept, 40usize.div_ceil(16));
}
