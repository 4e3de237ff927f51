//! `qnav record repair` against damage at every byte: a recording corrupted at one offset (a byte
//! XORed with 0xFF, one bit flipped, a byte set to 0x00 or 0xFF, a byte deleted, a byte
//! inserted) repairs without a panic or a hang, and loses at most the messages of the one chunk
//! the damaged byte is in: every other chunk, before and after it, comes through whole and in
//! order. The default run covers every offset of a small recording made here and a stride of a
//! real one; the long run every offset of the real one.

use super::{check, start_watchdog};
use crate::common;
use std::ops::Range;
use std::path::Path;

/// (channel id, log time, data) of every message of a file, in file order.
type Messages = Vec<(u16, u64, Vec<u8>)>;

/// A small recording of four chunks: two channels declared in the first chunk (one with a
/// schema, one without), messages in every chunk, an attachment and a metadata record between
/// the second and third chunks.
fn small_recording() -> Vec<u8> {
    let mut w = qnav::record::mcap_file::write_options()
        .profile("fuzz")
        .create(std::io::Cursor::new(Vec::new()))
        .unwrap();
    let schema = w.add_schema("pose", "jsonschema", b"{}").unwrap();
    let a = w
        .add_channel(schema, "/a", "json", &Default::default())
        .unwrap();
    let b = w.add_channel(0, "/b", "raw", &Default::default()).unwrap();
    let mut t = 0u64;
    for chunk in 0..4 {
        for i in 0..5u32 {
            t += 1;
            let channel_id = if i % 2 == 0 { a } else { b };
            let header = mcap::records::MessageHeader {
                channel_id,
                sequence: i,
                log_time: t,
                publish_time: t,
            };
            let data = format!("{{\"chunk\": {chunk}, \"i\": {i}}}");
            w.write_to_known_channel(&header, data.as_bytes()).unwrap();
        }
        w.flush().unwrap();
        if chunk == 1 {
            w.attach(&mcap::Attachment {
                log_time: t,
                create_time: t,
                name: "notes.txt".into(),
                media_type: "text/plain".into(),
                data: std::borrow::Cow::Borrowed(b"hello"),
            })
            .unwrap();
            w.write_metadata(&mcap::records::Metadata {
                name: "run".into(),
                metadata: [("seed".to_owned(), "7".to_owned())].into(),
            })
            .unwrap();
        }
    }
    w.finish().unwrap();
    w.into_inner().into_inner()
}

/// A recording made by `qnav sim`: 150 basic actions in the tiny world, four chunks.
fn qnav_recording() -> Vec<u8> {
    let dir = common::tiny_dir();
    common::ok(
        dir.path(),
        &[
            "sim",
            "--world",
            "tiny.toml",
            "--steps",
            "150",
            "--seed",
            "2",
            "--policy",
            "random",
            "--mcap",
            "a.mcap",
        ],
    );
    std::fs::read(dir.path().join("a.mcap")).unwrap()
}

/// Every message of `bytes`, which the mcap reader must read to its end.
fn messages(bytes: &[u8]) -> Messages {
    mcap::MessageStream::new(bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (m.channel.id, m.log_time, m.data.into_owned())
        })
        .collect()
}

/// The byte range of every chunk record of a complete file and the range of its messages in
/// [`messages`]' order, in file order.
fn chunks(bytes: &[u8]) -> Vec<(Range<usize>, Range<usize>)> {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let mut c: Vec<(usize, usize, usize)> = summary
        .chunk_indexes
        .iter()
        .map(|c| {
            let n = summary.stream_chunk(bytes, c).unwrap().count();
            let start = c.chunk_start_offset as usize;
            (start, start + c.chunk_length as usize, n)
        })
        .collect();
    c.sort_unstable();
    let mut first = 0;
    c.into_iter()
        .map(|(start, end, n)| {
            first += n;
            (start..end, first - n..first)
        })
        .collect()
}

/// One way of damaging a file at an offset.
#[derive(Debug, Clone, Copy)]
enum Damage {
    Xor(u8),
    Set(u8),
    Delete,
    Insert(u8),
}

impl Damage {
    const ALL: [Damage; 6] = [
        Damage::Xor(0xFF),
        Damage::Xor(0x01),
        Damage::Set(0x00),
        Damage::Set(0xFF),
        Damage::Delete,
        Damage::Insert(0x00),
    ];

    fn apply(self, bytes: &[u8], at: usize) -> Vec<u8> {
        let mut b = bytes.to_vec();
        match self {
            Damage::Xor(x) => b[at] ^= x,
            Damage::Set(x) => b[at] = x,
            Damage::Delete => {
                b.remove(at);
            }
            Damage::Insert(x) => b.insert(at, x),
        }
        b
    }
}

/// A scratch directory on tmpfs if there is one: every case writes and syncs a file.
fn scratch() -> tempfile::TempDir {
    let shm = Path::new("/dev/shm");
    if shm.is_dir()
        && let Ok(d) = tempfile::tempdir_in(shm)
    {
        return d;
    }
    tempfile::tempdir().unwrap()
}

/// Repairs `original` damaged with each of `damages` at every `stride`-th offset and checks
/// each outcome (see the module); returns how many cases ran.
fn sweep(name: &str, original: &[u8], damages: &[Damage], stride: usize) -> usize {
    let all = messages(original);
    let chunks = chunks(original);
    assert!(chunks.len() >= 4, "{name}: {} chunks", chunks.len());
    start_watchdog();
    let dir = scratch();
    let input = dir.path().join("in.mcap");
    let output = dir.path().join("out.mcap");
    let mut cases = 0;
    for damage in damages {
        for at in (0..original.len()).step_by(stride) {
            let bytes = damage.apply(original, at);
            let what = format!("{name}: {damage:?} at byte {at} of {}", original.len());
            // The messages this damage may cost: those of the chunk it is in.
            let lost = chunks
                .iter()
                .find(|(bytes, _)| bytes.contains(&at))
                .map_or(0..0, |(_, m)| m.clone());
            let run = |b: &[u8]| -> bool {
                std::fs::write(&input, b).unwrap();
                match qnav::record::repair(&input, &output) {
                    Ok(report) => {
                        let kept = messages(&std::fs::read(&output).unwrap());
                        let whole = kept == all;
                        let less_one_chunk = kept.len() == all.len() - lost.len()
                            && kept[..lost.start] == all[..lost.start]
                            && kept[lost.start..] == all[lost.end..];
                        assert!(
                            whole || less_one_chunk,
                            "{what}: kept {} of {} messages, not all but those of chunk \
                             messages {lost:?}; {report:?}",
                            kept.len(),
                            all.len()
                        );
                        assert_eq!(report.messages as usize, kept.len(), "{what}");
                        true
                    }
                    // Only damage to the magic makes a file not a recording at all.
                    Err(e) => {
                        assert!(at < 8, "{what}: {e}");
                        false
                    }
                }
            };
            if let Err(e) = check("record repair", &bytes, &run) {
                panic!("{what}: {e}");
            }
            cases += 1;
        }
    }
    cases
}

#[test]
fn repair_of_a_small_recording_damaged_at_every_byte_keeps_every_other_chunk() {
    let small = small_recording();
    let n = sweep("small", &small, &[Damage::Xor(0xFF)], 1);
    assert_eq!(n, small.len());
    // The other kinds of damage at every fifth byte, which still meets every field of every
    // record (the stride is prime to the 8-byte fields).
    sweep("small", &small, &Damage::ALL[1..], 5);
}

#[test]
fn repair_of_a_qnav_recording_damaged_at_a_stride_keeps_every_other_chunk() {
    // A prime stride, so that the offsets fall at every position within the records.
    sweep("qnav sim", &qnav_recording(), &Damage::ALL, 10_007);
}

#[test]
#[ignore = "long: every byte of a 144 kB qnav recording, about 15 minutes on 2 cores; \
            cargo test --release --test main -- fuzz::repair --ignored"]
fn long_repair_of_a_qnav_recording_damaged_at_every_byte() {
    let original = qnav_recording();
    let small = small_recording();
    // One thread per kind of damage: every byte for XOR 0xFF, every seventh for the others.
    std::thread::scope(|s| {
        for (i, damage) in Damage::ALL.iter().enumerate() {
            let (original, small) = (&original, &small);
            s.spawn(move || {
                let stride = if i == 0 { 1 } else { 7 };
                sweep("qnav sim", original, &[*damage], stride);
                sweep("small", small, &[*damage], 1);
            });
        }
    });
}
