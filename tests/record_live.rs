//! The live view (`--features live`): `qnav eval --live` serves a run over the Foxglove
//! WebSocket protocol. A client written here on std::net (a WebSocket dev-dependency would slow
//! every `cargo test` build) connects on loopback, subscribes to every advertised channel,
//! receives a message on each topic and the server's simulation time, and disconnects; qnav then
//! ends on its own.
#![cfg(feature = "live")]

use crate::common;

use common::ok;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

/// Every topic of an evaluation.
const TOPICS: [&str; 11] = [
    "/tf",
    "/scene/walls",
    "/scene/goal",
    "/scene/robot",
    "/scan",
    "/landmarks",
    "/rlpr",
    "/trajectory",
    "/pose",
    "/rl/step",
    "/log",
];

struct Frame {
    opcode: u8,
    payload: Vec<u8>,
}

fn read_frame(s: &mut TcpStream) -> Frame {
    let mut head = [0u8; 2];
    s.read_exact(&mut head).unwrap();
    assert!(head[0] & 0x80 != 0, "the server sends whole frames");
    assert!(head[1] & 0x80 == 0, "server frames are not masked");
    let len = match head[1] & 0x7f {
        126 => {
            let mut b = [0u8; 2];
            s.read_exact(&mut b).unwrap();
            u64::from(u16::from_be_bytes(b))
        }
        127 => {
            let mut b = [0u8; 8];
            s.read_exact(&mut b).unwrap();
            u64::from_be_bytes(b)
        }
        n => u64::from(n),
    };
    let mut payload = vec![0u8; len as usize];
    s.read_exact(&mut payload).unwrap();
    Frame {
        opcode: head[0] & 0x0f,
        payload,
    }
}

/// A client frame: always masked (RFC 6455, 5.3); the mask need not be random for a test.
fn write_frame(s: &mut TcpStream, opcode: u8, payload: &[u8]) {
    let mask = [0x37u8, 0xfa, 0x21, 0x3d];
    let mut f = vec![0x80 | opcode];
    match payload.len() {
        n if n < 126 => f.push(0x80 | n as u8),
        n if n < 65536 => {
            f.push(0x80 | 126);
            f.extend_from_slice(&(n as u16).to_be_bytes());
        }
        n => {
            f.push(0x80 | 127);
            f.extend_from_slice(&(n as u64).to_be_bytes());
        }
    }
    f.extend_from_slice(&mask);
    f.extend(payload.iter().enumerate().map(|(i, b)| b ^ mask[i % 4]));
    s.write_all(&f).unwrap();
}

fn connect(port: u16) -> TcpStream {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    write!(
        s,
        "GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
         Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\
         Sec-WebSocket-Protocol: foxglove.sdk.v1\r\n\r\n"
    )
    .unwrap();
    let mut response = Vec::new();
    let mut byte = [0u8; 1];
    while !response.ends_with(b"\r\n\r\n") {
        s.read_exact(&mut byte).unwrap();
        response.push(byte[0]);
    }
    let text = String::from_utf8_lossy(&response);
    assert!(text.starts_with("HTTP/1.1 101"), "{text}");
    assert!(text.to_lowercase().contains("foxglove.sdk.v1"), "{text}");
    s
}

#[test]
fn a_client_on_loopback_receives_every_topic_and_the_simulation_time() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("tiny.toml"), common::TINY_WORLD).unwrap();
    ok(d, &common::tiny_train("run", "20", &["--test-every", "10"]));
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_qnav"))
        .current_dir(d)
        .args([
            "eval",
            "--policy",
            "run/policy.qnav",
            "--max-actions",
            "200",
            "--live",
            "127.0.0.1:0",
            "--live-speed",
            "0",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    stderr.read_line(&mut line).unwrap();
    let port: u16 = line
        .trim()
        .strip_prefix("live: serving ws://127.0.0.1:")
        .unwrap_or_else(|| panic!("{line}"))
        .parse()
        .unwrap();
    // Keep reading qnav's stderr so that it never blocks on a full pipe.
    let rest = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });

    let mut s = connect(port);
    let mut channels: Vec<(u64, String)> = Vec::new();
    while channels.len() < TOPICS.len() {
        let f = read_frame(&mut s);
        if f.opcode != 1 {
            continue;
        }
        let v: serde_json::Value = serde_json::from_slice(&f.payload).unwrap();
        if v["op"] == "advertise" {
            for c in v["channels"].as_array().unwrap() {
                channels.push((
                    c["id"].as_u64().unwrap(),
                    c["topic"].as_str().unwrap().into(),
                ));
                assert!(c["schemaName"].as_str().is_some(), "{c}");
            }
        }
    }
    let subscriptions: Vec<serde_json::Value> = channels
        .iter()
        .enumerate()
        .map(|(i, (id, _))| serde_json::json!({"id": i, "channelId": id}))
        .collect();
    let subscribe = serde_json::json!({"op": "subscribe", "subscriptions": subscriptions});
    write_frame(&mut s, 1, subscribe.to_string().as_bytes());

    let mut seen = vec![false; channels.len()];
    let mut times = Vec::new();
    let started = Instant::now();
    while !(seen.iter().all(|x| *x) && times.len() >= 2) {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no message yet on {:?}",
            channels
                .iter()
                .zip(&seen)
                .filter(|(_, s)| !**s)
                .map(|(c, _)| &c.1)
                .collect::<Vec<_>>()
        );
        let f = read_frame(&mut s);
        match (f.opcode, f.payload.first()) {
            // Message data: opcode, subscription id (u32), log time (u64), message.
            (2, Some(1)) => {
                let sub = u32::from_le_bytes(f.payload[1..5].try_into().unwrap()) as usize;
                let log_time = u64::from_le_bytes(f.payload[5..13].try_into().unwrap());
                assert!(log_time >= qnav::record::EPOCH_NS, "simulation time");
                seen[sub] = true;
            }
            // Time: opcode, timestamp (u64).
            (2, Some(2)) => times.push(u64::from_le_bytes(f.payload[1..9].try_into().unwrap())),
            (9, _) => write_frame(&mut s, 10, &f.payload),
            _ => {}
        }
    }
    assert!(times[0] >= qnav::record::EPOCH_NS && times.windows(2).all(|w| w[0] <= w[1]));
    let topics: Vec<&str> = channels.iter().map(|c| c.1.as_str()).collect();
    for t in TOPICS {
        assert!(topics.contains(&t), "{t} advertised: {topics:?}");
    }
    write_frame(&mut s, 8, &1000u16.to_be_bytes());
    drop(s);

    let waited = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if waited.elapsed() > Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("qnav did not end after the viewer left");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let log = rest.join().unwrap();
    assert!(status.success(), "{log}");
    assert!(
        log.contains("a viewer subscribed to 11 of 11 topics"),
        "{log}"
    );
}
