//! Regions of a world file: parsed, refused with the file and field named, written back, cover
//! the annotated worlds' free space without overlaps, and change nothing a training run does.

use crate::common::{ok, repo_path};
use qnav::world::file::{parse, parse_annotated, to_toml_annotated};
use qnav::world::regions::{RegionKind, cover};
use std::path::Path;

const ROOM: &str = r#"
name = "room"
[goal]
center = [3.0, 0.5]
radius_m = 0.3
[[walls]]
a = [0.0, 0.0]
b = [4.0, 0.0]
[[walls]]
a = [4.0, 0.0]
b = [4.0, 1.0]
[[walls]]
a = [4.0, 1.0]
b = [0.0, 1.0]
[[walls]]
a = [0.0, 1.0]
b = [0.0, 0.0]
[[starts]]
x = 0.5
y = 0.5
heading_deg = 0.0
"#;

fn with(regions: &str) -> String {
    format!("{ROOM}\n{regions}")
}

#[test]
fn regions_are_read_and_written_back_and_the_world_is_the_same_without_them() {
    let text = with(
        r#"
[[regions]]
name = "west"
kind = "corridor"
polygon = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]

[[regions]]
name = "east"
kind = "curve"
polygon = [[2.0, 0.0], [4.0, 0.0], [4.0, 1.0], [2.0, 1.0]]
"#,
    );
    let path = Path::new("room.toml");
    let (world, regions) = parse_annotated(&text, path).unwrap();
    assert_eq!(
        world,
        parse(ROOM, path).unwrap(),
        "regions are not the world's"
    );
    assert_eq!(regions.len(), 2);
    assert_eq!(
        (regions[1].name.as_str(), regions[1].kind),
        ("east", RegionKind::Curve)
    );
    let again = parse_annotated(&to_toml_annotated(&world, &regions, None), path).unwrap();
    assert_eq!(again, (world.clone(), regions.clone()));
    let c = cover(&world, &regions, 0.1, 0.05);
    assert_eq!((c.covered, c.overlapping), (1.0, 0.0));
}

#[test]
fn bad_regions_are_refused_naming_the_file_and_field() {
    let square = "[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]";
    for (regions, field, says) in [
        (
            "[[regions]]\nname = \"a\"\nkind = \"corridor\"\npolygon = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]".to_owned(),
            "regions[0].polygon",
            "enclosing",
        ),
        (
            "[[regions]]\nname = \"a\"\nkind = \"corridor\"\npolygon = [[0.0, 0.0], [9.0, 0.0], [1.0, 1.0]]".to_owned(),
            "regions[0].polygon[1]",
            "off the map",
        ),
        (
            "[[regions]]\nname = \"a\"\nkind = \"corridor\"\npolygon = [[0.0, 0.0], [2.0, 0.0], [0.0, 1.0], [1.0, 1.0]]".to_owned(),
            "regions[0].polygon",
            "cross",
        ),
        (
            format!(
                "[[regions]]\nname = \"a\"\nkind = \"curve\"\npolygon = {square}\n[[regions]]\nname = \"a\"\nkind = \"curve\"\npolygon = {square}"
            ),
            "regions[1].name",
            "already",
        ),
        (
            format!("[[regions]]\nname = \"a\"\nkind = \"bend\"\npolygon = {square}"),
            "regions[0]",
            "unknown variant",
        ),
        (
            format!("[[regions]]\nname = \" \"\nkind = \"curve\"\npolygon = {square}"),
            "regions[0].name",
            "empty",
        ),
        (
            "[[regions]]\nname = \"a\"\nkind = \"curve\"\npolygon = [[0.0, 0.0, 1.0], [1.0, 0.0], [1.0, 1.0]]".to_owned(),
            "regions[0].polygon[0]",
            "two numbers",
        ),
    ] {
        let err = parse_annotated(&with(&regions), Path::new("w.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("w.toml") && err.contains(field) && err.contains(says),
            "{field}: {err}"
        );
    }
}

#[test]
fn the_annotated_worlds_regions_cover_their_free_space_without_overlaps() {
    // corridors: 7 corridors, 4 curves, 2 junctions; unknown: 9 stretches of the ring and the diagonal,
    // 6 curves, 3 junctions, the hall.
    for (name, corridors, curves, least) in [("corridors", 7, 4, 0.999), ("unknown", 10, 6, 0.995)]
    {
        let (world, regions) = qnav::bundled::world_annotated(name).unwrap();
        let count = |k: RegionKind| regions.iter().filter(|r| r.kind == k).count();
        assert_eq!(
            (count(RegionKind::Corridor), count(RegionKind::Curve)),
            (corridors, curves),
            "{name}"
        );
        let c = cover(&world, &regions, world.robot_radius_m, 0.05);
        assert!(c.points > 1000, "{name}: {c:?}");
        assert!(c.covered >= least, "{name}: {c:?}");
        assert_eq!(c.overlapping, 0.0, "{name}: {c:?}");
        // Every start lies in a region.
        for (i, s) in world.starts.iter().enumerate() {
            assert!(
                qnav::world::regions::region_of(&regions, &s.position()).is_some(),
                "{name}: starts[{i}]"
            );
        }
    }
}

#[test]
fn world_render_draws_the_regions_with_their_names() {
    let dir = tempfile::tempdir().unwrap();
    ok(
        dir.path(),
        &["world", "render", "corridors", "--output", "c.svg"],
    );
    let svg = std::fs::read_to_string(dir.path().join("c.svg")).unwrap();
    assert!(
        svg.contains(">curve-bottom-left<") && svg.contains(">crossbar<"),
        "names drawn"
    );
    assert!(
        svg.contains(RegionKind::Curve.fill()),
        "light fills by kind"
    );
    assert!(svg.contains("13 regions"), "the caption counts them");
}

#[test]
fn a_world_trains_to_the_same_policy_bit_for_bit_with_and_without_its_regions() {
    // The same file with and without its [[regions]], at the same relative path in two
    // directories, so that every field of the runs' configurations but the world's absolute
    // path is the same.
    let text = std::fs::read_to_string(repo_path("worlds/corridors.toml")).unwrap();
    let bare = text[..text.find("[[regions]]").unwrap()].to_owned();
    assert_ne!(bare, text);
    let mut policies = Vec::new();
    for t in [&text, &bare] {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("w.toml"), t).unwrap();
        ok(
            dir.path(),
            &[
                "train",
                "--quiet",
                "--world",
                "w.toml",
                "--repr",
                "color-grlpr",
                "--episodes",
                "40",
                "--seed",
                "7",
                "--out",
                "run",
            ],
        );
        let run = dir.path().join("run");
        // The policy names its world by absolute path, which differs between the directories;
        // its checksum covers it. Everything learnt is compared.
        let mut policy: serde_json::Value =
            serde_json::from_slice(&std::fs::read(run.join("policy.qnav")).unwrap()).unwrap();
        let p = policy.as_object_mut().unwrap();
        let world = p.remove("world").unwrap();
        assert!(world.as_str().unwrap().ends_with("w.toml"), "{world}");
        p.remove("checksum").unwrap();
        policies.push((policy, std::fs::read(run.join("curve.csv")).unwrap()));
    }
    assert!(
        policies[0] == policies[1],
        "the regions changed the training"
    );
}
