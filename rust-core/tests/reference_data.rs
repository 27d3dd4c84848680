//! The built-in Panda (`model::panda_joints`) against the reference data vendored in the
//! repository: the URDF of the ROS package (`ros1_wrapper/urdf/panda.urdf`, franka_description)
//! and the Franka limit table (`reference/franka_limits.md`). Either disagreeing fails here.
//! The files are read as text with a few lines of parsing of our own, independent of the model.

use reactive_grasp::model::{JointDesc, JointKind, PANDA_JOINT_NAMES, panda_joints};

const URDF: &str = include_str!("../../ros1_wrapper/urdf/panda.urdf");
const LIMITS_MD: &str = include_str!("../../reference/franka_limits.md");

/// The value of `attr="..."` inside the first `<tag .../>` element of `block`.
fn attribute<'a>(block: &'a str, tag: &str, attr: &str) -> Option<&'a str> {
    let start = block.find(&format!("<{tag} "))?;
    let element = &block[start..start + block[start..].find('>')?];
    let key = format!(" {attr}=\"");
    let from = element.find(&key)? + key.len();
    Some(&element[from..from + element[from..].find('"')?])
}

fn numbers<const K: usize>(text: &str) -> [f64; K] {
    let v: Vec<f64> = text.split_whitespace().map(|x| x.parse().unwrap()).collect();
    v.try_into().unwrap_or_else(|v: Vec<f64>| panic!("expected {K} numbers, got {v:?}"))
}

/// The `<joint name="...">...</joint>` element of the URDF.
fn urdf_joint(name: &str) -> &'static str {
    let start = URDF.find(&format!("<joint name=\"{name}\"")).unwrap_or_else(|| panic!("{name} not in panda.urdf"));
    &URDF[start..start + URDF[start..].find("</joint>").unwrap()]
}

const CHAIN: [&str; 10] = [
    "panda_joint1",
    "panda_joint2",
    "panda_joint3",
    "panda_joint4",
    "panda_joint5",
    "panda_joint6",
    "panda_joint7",
    "panda_joint8",
    "panda_hand_joint",
    "panda_hand_tcp_joint",
];

#[test]
fn built_in_panda_is_the_vendored_urdf() {
    let joints: [JointDesc; 10] = panda_joints();
    let mut parent = "panda_link0".to_string();
    for (name, j) in CHAIN.iter().zip(joints.iter()) {
        let block = urdf_joint(name);
        // The chain is the one walked from panda_link0 to panda_hand_tcp.
        assert_eq!(attribute(block, "parent", "link").unwrap(), parent, "{name}: parent link");
        parent = attribute(block, "child", "link").unwrap().to_string();
        let kind = attribute(block, "joint", "type").unwrap();
        assert_eq!(kind, if j.kind == JointKind::Fixed { "fixed" } else { "revolute" }, "{name}: type");
        let xyz: [f64; 3] = numbers(attribute(block, "origin", "xyz").unwrap());
        let rpy: [f64; 3] = numbers(attribute(block, "origin", "rpy").unwrap());
        for k in 0..3 {
            assert!((j.origin_xyz_m[k] - xyz[k]).abs() <= 1e-15, "{name}: origin xyz {:?} vs {xyz:?}", j.origin_xyz_m);
            assert!(
                (j.origin_rpy_rad[k] - rpy[k]).abs() <= 1e-15,
                "{name}: origin rpy {:?} vs {rpy:?}",
                j.origin_rpy_rad
            );
        }
        if j.kind == JointKind::Fixed {
            continue;
        }
        assert_eq!(numbers::<3>(attribute(block, "axis", "xyz").unwrap()), j.axis, "{name}: axis");
        let limit = |a: &str| attribute(block, "limit", a).unwrap().parse::<f64>().unwrap();
        assert_eq!((limit("lower"), limit("upper"), limit("velocity")), (j.q_min, j.q_max, j.qd_max), "{name}: limits");
    }
    assert_eq!(parent, "panda_hand_tcp");
}

#[test]
fn built_in_panda_limits_are_the_franka_table() {
    let rows: Vec<Vec<f64>> = LIMITS_MD
        .lines()
        .filter(|l| l.starts_with("| ") && l.split('|').nth(1).is_some_and(|c| c.trim().parse::<u32>().is_ok()))
        // The limit table (joint + 6 numeric columns), not the DH table (4 columns, "pi/2").
        .filter_map(|l| l.split('|').map(str::trim).filter(|c| !c.is_empty()).map(|c| c.parse().ok()).collect())
        .filter(|r: &Vec<f64>| r.len() == 7)
        .collect();
    assert_eq!(rows.len(), 7, "seven joint rows in franka_limits.md");
    let joints = panda_joints();
    for (i, row) in rows.iter().enumerate() {
        let j = &joints[i];
        assert_eq!(row[0], (i + 1) as f64);
        assert_eq!(
            [row[1], row[2], row[3], row[4], row[5]],
            [j.q_min, j.q_max, j.qd_max, j.qdd_max, j.qddd_max],
            "{}",
            PANDA_JOINT_NAMES[i]
        );
    }
}
