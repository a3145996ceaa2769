//! The sample cache: built in one pass over a bag, the same samples as reading the bag (to f16
//! precision), used again while it is fresh, rebuilt with the reason when the bag or the
//! dataset parameters change or the file is damaged.

use irl_costmap::grid::CHANNELS;
use irl_costmap::learn::dataset::{CacheState, DatasetConfig, DatasetError, SampleCache};
use irl_costmap::sim::{Scene, SimConfig};

#[test]
fn the_cache_holds_the_bags_samples_and_is_rebuilt_when_stale() {
    let dir = tempfile::tempdir().unwrap();
    let bags = SimConfig { scene: Scene::City, seed: 3, duration: 25.0, drivers: 1, ..Default::default() }
        .run(&dir.path().join("bags"), &|| {})
        .unwrap();
    let bag = &bags[0];
    let config = DatasetConfig { sample_period: 0.5, ..Default::default() };
    let caches = dir.path().join("cache");

    let mut progress = 0u64;
    let (cache, state) = SampleCache::open(&caches, bag, &config, |bytes| progress = bytes).unwrap();
    assert_eq!(state, CacheState::Built);
    assert!(progress > 0, "the build reports the bytes it read");
    let drive = config.load_drive(bag).unwrap();
    assert_eq!((cache.len(), cache.skipped_short), (drive.samples.len(), drive.skipped_short));
    assert!(cache.len() >= 2, "{} samples", cache.len());
    for (i, expected) in drive.samples.iter().enumerate() {
        let got = cache.get(i).unwrap();
        assert_eq!((&got.demo, &got.demo_path), (&expected.demo, &expected.demo_path));
        assert_eq!(
            (&got.features.header, got.features.spec, got.features.center),
            (&expected.features.header, expected.features.spec, expected.features.center)
        );
        let worst =
            got.features.data.iter().zip(&expected.features.data).map(|(a, b)| (a - b).abs() / b.abs().max(1.0)).fold(0.0f32, f32::max);
        assert!(worst <= 1.0 / 1024.0, "sample {i}: features differ by {worst} (more than f16's precision)");
    }
    // Compact: f16 values of only the cells that hold any (a bit mask for the rest, all zero),
    // for the samples only: the drive's last frames, with too little path ahead, leave nothing
    // behind. How much smaller than f32 depends on the drive (open ground leaves more observed).
    let bytes = std::fs::read(&cache.path).unwrap();
    // The file: its first line (the end mark too), the key line, the features, the table, the
    // table's offset and length, the end mark.
    let lines: Vec<usize> = bytes.iter().enumerate().filter(|&(_, &b)| b == b'\n').map(|(i, _)| i + 1).take(2).collect();
    let (mark, header) = (lines[0], lines[1] as u64);
    let at = bytes.len() - mark - 16;
    let table_offset = u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
    let spec = drive.samples[0].features.spec;
    let records: u64 = drive
        .samples
        .iter()
        .map(|s| {
            let held = (0..spec.cells()).filter(|&k| (0..CHANNELS.len()).any(|c| s.features.channel(c)[k] != 0.0)).count();
            (4 + spec.cells().div_ceil(8) + 2 * CHANNELS.len() * held) as u64
        })
        .sum();
    assert_eq!(
        table_offset - header,
        records,
        "the features held are the samples' records, no skipped frame's ({} skipped)",
        cache.skipped_short
    );
    let size = bytes.len() as u64;
    let f32_size = (cache.len() * spec.cells() * CHANNELS.len() * 4) as u64;
    eprintln!("{} samples: cache {size} bytes, {:.1} % of their f32 features", cache.len(), 100.0 * size as f64 / f32_size as f64);
    assert!(size < f32_size / 4, "compact: {size} bytes for {f32_size} bytes of f32 features");

    // Fresh: used as it is (the file is not rewritten).
    let written = std::fs::metadata(&cache.path).unwrap().modified().unwrap();
    let (_, state) = SampleCache::open(&caches, bag, &config, |_| panic!("a fresh cache reads no bag")).unwrap();
    assert_eq!(state, CacheState::Fresh);
    assert_eq!(std::fs::metadata(&cache.path).unwrap().modified().unwrap(), written);

    // Other dataset parameters: rebuilt, with the reason.
    let other = DatasetConfig { demo_length: 10.0, ..config.clone() };
    let (rebuilt, state) = SampleCache::open(&caches, bag, &other, |_| {}).unwrap();
    assert_eq!(state, CacheState::Rebuilt("the dataset parameters changed".into()));
    assert!(rebuilt.len() >= cache.len(), "shorter demonstrations leave fewer frames without one");

    // The bag changed (a file rewritten, so its modification time moved): rebuilt.
    let mcap = std::fs::read_dir(bag).unwrap().map(|e| e.unwrap().path()).find(|p| p.extension().is_some_and(|e| e == "mcap")).unwrap();
    let later = std::fs::metadata(&mcap).unwrap().modified().unwrap() + std::time::Duration::from_secs(10);
    std::fs::File::options().write(true).open(&mcap).unwrap().set_modified(later).unwrap();
    let (_, state) = SampleCache::open(&caches, bag, &other, |_| {}).unwrap();
    assert_eq!(state, CacheState::Rebuilt("the bag's files changed".into()));

    // A cache cut short: rebuilt, saying so; the samples are whole again.
    let (cache, _) = SampleCache::open(&caches, bag, &config, |_| {}).unwrap();
    let whole = std::fs::read(&cache.path).unwrap();
    std::fs::write(&cache.path, &whole[..whole.len() / 2]).unwrap();
    let (again, state) = SampleCache::open(&caches, bag, &config, |_| {}).unwrap();
    assert!(matches!(&state, CacheState::Rebuilt(why) if why.contains("cut short")), "{state:?}");
    assert_eq!(again.len(), cache.len());
    assert_eq!(std::fs::read(&again.path).unwrap(), whole, "the rebuilt cache is the same file");
}

#[test]
fn a_missing_bag_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no_such_bag");
    let err = SampleCache::open(dir.path(), &missing, &DatasetConfig::default(), |_| {}).unwrap_err();
    assert!(matches!(err, DatasetError::Bag(_)), "{err}");
    assert!(err.to_string().contains("no_such_bag"), "{err}");
}
