//! The parsers under test, and their seed inputs.

use super::*;

// ---------------------------------------------------------------------------------------------
// Seeds and parsers.

pub(super) fn read_dir(rel: &str, ext: &[&str]) -> Vec<Vec<u8>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(common::repo_path(rel))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            ext.iter().any(|e| name.ends_with(e))
        })
        .collect();
    files.sort();
    files.iter().map(|p| std::fs::read(p).unwrap()).collect()
}

pub(super) fn world_seeds() -> Vec<Vec<u8>> {
    let mut s = read_dir("worlds", &[".toml"]);
    s.push(common::TINY_WORLD.as_bytes().to_vec());
    s
}

pub(super) fn world_case(input: &[u8]) -> bool {
    qnav::world::file::parse(&String::from_utf8_lossy(input), Path::new("fuzz.toml")).is_ok()
}

pub(super) fn urdf_seeds() -> Vec<Vec<u8>> {
    let mut s = read_dir("robots", &[".urdf"]);
    s.extend(read_dir("tests/fixtures/urdf", &[".urdf", ".xacro"]));
    s
}

pub(super) fn urdf_case(input: &[u8]) -> bool {
    use qnav::robot::urdf::{XacroArgs, parse, parse_with_args};
    let text = String::from_utf8_lossy(input);
    let path = Path::new("fuzz.urdf");
    let accepted = parse(&text, path).is_ok();
    // With values for the arguments the text declares (or one it does not): an ordinary one, an
    // empty one or ones that look like substitutions, one per case.
    if text.contains("xacro:arg") {
        let declared: Vec<&str> = text
            .split("xacro:arg")
            .skip(1)
            .filter_map(|r| r.split("name=\"").nth(1)?.split('"').next())
            .collect();
        let values = [
            "tb3_",
            "",
            "${1/0}",
            "$(arg namespace)",
            "${namespace}",
            "<a/>",
        ];
        let args: XacroArgs = match input.len() % (values.len() + 1) {
            k if k < values.len() => declared.iter().map(|n| (*n, values[k])).collect(),
            _ => XacroArgs::new().with("undeclared", "x"),
        };
        let _ = parse_with_args(&text, path, &args);
    }
    accepted
}

pub(super) fn action_seeds() -> Vec<Vec<u8>> {
    let default = toml::to_string(&qnav::sim::ActionSpec::default()).unwrap();
    vec![
        default.clone().into_bytes(),
        b"forward_d = 0.5\nturn_deg = -45.0\n".to_vec(),
        format!("# the paper's actions\n{default}\n").into_bytes(),
        Vec::new(),
    ]
}

/// A file-based loader's case: the input written to `file` in a directory of its own.
pub(super) fn in_file(dir: &Path, file: &str, input: &[u8], load: impl Fn(&Path) -> bool) -> bool {
    let path = dir.join(file);
    std::fs::write(&path, input).unwrap();
    load(&path)
}

pub(super) fn action_case(dir: &Path, input: &[u8]) -> bool {
    let accepted = in_file(dir, "actions.toml", input, |p| {
        qnav::agent::setup::load_actions(Some(p)).is_ok()
    });
    // The same text as a library user parses it.
    if let Ok(spec) = toml::from_str::<qnav::sim::ActionSpec>(&String::from_utf8_lossy(input)) {
        let _ = spec.validate("actions");
    }
    accepted
}

pub(super) fn dynamics_seeds() -> Vec<Vec<u8>> {
    let mut s: Vec<Vec<u8>> = qnav::sim::DynamicsProfile::named()
        .unwrap()
        .iter()
        .map(|p| toml::to_string(p).unwrap().into_bytes())
        .collect();
    // The bundled file's own text, profile by profile as written there.
    let text = qnav::sim::dynamics::PROFILES;
    let mut parts: Vec<String> = Vec::new();
    for line in text.lines() {
        let t = line.trim();
        let top = t.starts_with('[') && !t.trim_matches(['[', ']']).contains('.');
        if top || parts.is_empty() {
            parts.push(String::new());
        }
        // `[noisy.sensor]` is `[sensor]` in a file of one profile.
        let line = match t.strip_prefix('[').and_then(|r| r.split_once('.')) {
            Some((_, sub)) => format!("[{sub}"),
            None if top => format!("name = {:?}", t.trim_matches(['[', ']'])),
            None => line.to_owned(),
        };
        let last = parts.last_mut().unwrap();
        last.push_str(&line);
        last.push('\n');
    }
    s.extend(parts.into_iter().map(String::into_bytes));
    s.push(text.as_bytes().to_vec());
    s
}

pub(super) fn dynamics_case(dir: &Path, input: &[u8]) -> bool {
    in_file(dir, "profile.toml", input, |p| {
        qnav::sim::DynamicsProfile::load(p).is_ok()
    })
}

pub(super) fn set_seeds() -> Vec<Vec<u8>> {
    let p = qnav::sim::DynamicsProfile::noisy();
    let tree = toml::Table::try_from(&p).unwrap();
    let mut s = Vec::new();
    for (k, v) in &tree {
        match v {
            toml::Value::Table(sub) => {
                for (k2, v2) in sub {
                    s.push(format!("{k}.{k2}={v2}"));
                }
            }
            v => s.push(format!("{k}={v}")),
        }
    }
    s.push("physics.wheel_friction_left=0.4".into());
    s.push("physics.solver_iterations = 2".into());
    s.into_iter().map(String::into_bytes).collect()
}

pub(super) fn set_case(input: &[u8]) -> bool {
    let text = String::from_utf8_lossy(input);
    let mut accepted = false;
    for mut p in [
        qnav::sim::DynamicsProfile::paper(),
        qnav::sim::DynamicsProfile::noisy(),
    ] {
        accepted |= p.set(&text).is_ok();
    }
    accepted
}

/// Two small trained policies, tabular (color-rlpr) and tile-coded (color-grlpr), trained once.
pub(super) fn policy_seeds() -> &'static [Vec<u8>] {
    static SEEDS: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let world = dir.path().join("tiny.toml");
        std::fs::write(&world, common::TINY_WORLD).unwrap();
        let world = world.display().to_string();
        [qnav::ReprKind::ColorRlpr, qnav::ReprKind::ColorGrlpr]
            .into_iter()
            .map(|kind| {
                let config = qnav::TrainConfig {
                    episodes: 20,
                    test_every: 20,
                    ..qnav::TrainConfig::paper(&world, kind).unwrap()
                };
                let out = dir.path().join(kind.name());
                qnav::train(&config, &out, &qnav::TrainOptions::default()).unwrap();
                let policy = std::fs::read(out.join("policy.qnav")).unwrap();
                eprintln!(
                    "fuzz policy: seed {} of {} bytes",
                    kind.name(),
                    policy.len()
                );
                policy
            })
            .collect()
    })
}

pub(super) fn policy_case(dir: &Path, input: &[u8]) -> bool {
    in_file(dir, "policy.qnav", input, |p| {
        qnav::run::policy_file::PolicyFile::load(p).is_ok()
    })
}

pub(super) fn map_yaml_seeds() -> Vec<Vec<u8>> {
    let mut s: Vec<Vec<u8>> = ["qnav-room", "tb3_world", "depot"]
        .iter()
        .map(|m| std::fs::read(common::repo_path(&format!("worlds/maps/{m}/{m}.yaml"))).unwrap())
        .collect();
    s.push(
        b"# quoted, commented, every key\nimage: \"a b.png\"  # the image\nmode: 'raw'\n\
          resolution: 0.1\norigin: [1, -2.5, 0.3]\nnegate: true\noccupied_thresh: 1\n\
          free_thresh: 0\nextra: [x, y]\n"
            .to_vec(),
    );
    s
}

pub(super) fn map_yaml_case(input: &[u8]) -> bool {
    qnav::world::map_yaml::parse(&String::from_utf8_lossy(input), Path::new("fuzz.yaml")).is_ok()
}

/// A small room (24 x 20 cells) with a block, a speck and a gap to unknown cells, as binary and
/// ASCII PGM, 16-bit PGM and PNG: small enough that each case also runs the whole import.
pub(super) fn map_image_seeds() -> Vec<Vec<u8>> {
    let (w, h) = (24usize, 20usize);
    let px: Vec<u8> = (0..w * h)
        .map(|k| {
            let (x, y) = (k % w, k / w);
            match (x, y) {
                (0 | 23, _) | (_, 0 | 19) if !(x == 0 && (8..11).contains(&y)) => 0,
                (0, _) => 205,
                (8..13, 6..10) | (18, 14) => 0,
                _ => 254,
            }
        })
        .collect();
    let mut p5 = format!("P5\n{w} {h}\n255\n").into_bytes();
    p5.extend_from_slice(&px);
    let mut p2 = format!("P2\n# ascii\n{w} {h}\n255\n").into_bytes();
    for row in px.chunks(w) {
        let line: Vec<String> = row.iter().map(u8::to_string).collect();
        p2.extend_from_slice(line.join(" ").as_bytes());
        p2.push(b'\n');
    }
    let mut p16 = format!("P5\n{w} {h}\n65535\n").into_bytes();
    p16.extend(px.iter().flat_map(|&p| (u16::from(p) * 257).to_be_bytes()));
    let mut png = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut png, w as u32, h as u32);
        enc.set_color(png::ColorType::GrayscaleAlpha);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().unwrap();
        let ga: Vec<u8> = px
            .iter()
            .flat_map(|&p| [p, if p == 205 { 0 } else { 255 }])
            .collect();
        wr.write_image_data(&ga).unwrap();
    }
    vec![p5, p2, p16, png]
}

/// Decodes the image, and imports it when it decodes (a few thousand cells at most, so that a
/// case stays fast): tracing, fitting and placing must not panic either.
pub(super) fn map_image_case(input: &[u8]) -> bool {
    use qnav::world::{map_image, map_yaml, occupancy};
    use qnav::worldgen::import;
    let Ok(image) = map_image::decode(input, Path::new("fuzz.pgm")) else {
        return false;
    };
    if image.width * image.height > 4096 {
        return true;
    }
    let yaml = "image: fuzz.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n\
                occupied_thresh: 0.65\nfree_thresh: 0.196\n";
    let meta = map_yaml::parse(yaml, Path::new("fuzz.yaml")).unwrap();
    let grid = occupancy::OccupancyGrid::from_image(&meta, &image);
    let _ = import::import_grid(&meta, &grid, &import::ImportConfig::default());
    true
}
