//! Unit tests of the xacro expander.

use super::*;

fn ex(text: &str, args: &XacroArgs) -> Result<String> {
    expand(text, Path::new("t.urdf"), args).map(Cow::into_owned)
}

#[test]
fn expands_in_place_keeping_lines() {
    let text = "<robot name='r' xmlns:xacro='x'>\n\
                <xacro:arg name='ns' default=''/>\n\
                <xacro:property name='ns' value='$(arg ns)'/>\n\
                <xacro:property name='sep'\n value='0.160'/>\n\
                <xacro:property name='half' value='${sep/2}'></xacro:property>\n\
                <link name='${ns}base'>${half} $(find p) $ x</link>\n\
                </robot>";
    let out = ex(text, &XacroArgs::new().with("ns", "tb3_")).unwrap();
    assert_eq!(out.lines().count(), text.lines().count());
    let link = out.lines().nth(6).unwrap();
    assert_eq!(link, "<link name='tb3_base'>0.08 $(find p) $ x</link>");
    assert!(!out.contains("xacro:"), "{out}");
    let out = ex(text, &XacroArgs::new()).unwrap();
    assert!(out.contains("<link name='base'>"), "{out}");
}

#[test]
fn errors_name_the_line() {
    let e = ex(
        "<robot name='r'>\n<xacro:property name='a'>\n<x/></xacro:property></robot>",
        &XacroArgs::new(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("line 2") && e.contains("`value`"), "{e}");
    let e = ex(
        "<robot name='r'>\n<xacro:property name='a' value='1'>\n<x/></xacro:property></robot>",
        &XacroArgs::new(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("line 2") && e.contains("has content"), "{e}");
    let e = ex(
        "<robot name='r'>\n\n<l a='$(arg q)'/></robot>",
        &XacroArgs::new(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("line 3") && e.contains("$(arg q)"), "{e}");
    let e = ex("<robot name='r'/>", &XacroArgs::new().with("q", "1"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("`q`") && e.contains("declares no"), "{e}");
    let e = ex(
        "<robot name='r'><xacro:arg name='q'/></robot>",
        &XacroArgs::new(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("no default"), "{e}");
    assert_eq!(
        xacro_command(Path::new("a/b.urdf.xacro")),
        "run `xacro b.urdf.xacro > b.urdf` first and load b.urdf"
    );
}
