//! The sequence batches the trainers consume: each step's frames in CNHW, each frame the
//! dataset's own, each action the one between the frames it sits between.

#[path = "common/runs.rs"]
mod runs;
use fisx::data::{Dataset, SequenceSampler, Split};
use rand::SeedableRng;

#[test]
fn batches_hold_the_dataset_frames_in_cnhw_with_their_actions() {
    let d = tempfile::tempdir().unwrap();
    runs::small_lab(&d.path().join("lab"));
    let ds = Dataset::load(&d.path().join("lab")).unwrap();
    let (size, skip, n) = (ds.image_size(), 4, 6);
    let px = size * size;
    let sampler = SequenceSampler::new(&ds, Split::Train, 3, skip, 0).unwrap();
    let b = sampler.sample(&ds, n, &mut rand::rngs::StdRng::seed_from_u64(1));
    // Sample i of step t, read as a CNHW tensor's planes, back to HWC bytes.
    let image = |t: usize, i: usize| -> Vec<u8> {
        let f = b.frames_at(t);
        (0..px).flat_map(|k| (0..3).map(move |c| (f[(c * n + i) * px + k] * 255.0).round() as u8)).collect()
    };
    for i in 0..n {
        let first = image(0, i);
        let (traj, start) = ds
            .train
            .iter()
            .enumerate()
            .find_map(|(ti, tr)| (0..tr.len()).find(|&s| tr.frame(s, size) == first.as_slice()).map(|s| (ti, s)))
            .unwrap_or_else(|| panic!("sample {i} of the batch is no frame of the dataset"));
        let tr = &ds.train[traj];
        for t in 1..3 {
            assert_eq!(image(t, i), tr.frame(start + t * skip, size), "sample {i}, step {t}");
            let want = tr.poses[start + (t - 1) * skip].action_to(tr.poses[start + t * skip]);
            assert_eq!(&b.actions_at(t - 1)[3 * i..3 * i + 3], &want, "action of sample {i}, step {t}");
        }
    }
}
