//! Real-world URDF quirks, each reproduced on one small arm: what public robot
//! descriptions do that urdfdom, Pinocchio and MoveIt read without complaint (zero-mass
//! frames, inertias that round to impossible values, unknown velocity limits, binary STL
//! files whose header starts with `solid`, ...).
//!
//! [`QUIRK_ARM`] is the arm without any quirk: three revolute joints (`j1` about z, `j2`
//! and `j3` about y), boxes, a cylinder and `package://quirk_arm/...` meshes, a fixed
//! end-effector frame `ee_link`. [`write_package`] writes its package folder (the meshes
//! and `package.xml`); each [`Quirk`] is a list of text edits of the arm that add one
//! quirk, and, where the loader reads it with a note, a fragment of that note.

use crate::TempDir;
use std::path::PathBuf;

/// The arm without quirks (its meshes from [`write_package`]).
pub const QUIRK_ARM: &str = r#"<?xml version="1.0"?>
<robot name="quirk_arm">
  <link name="base_link">
    <visual><geometry><box size="0.3 0.3 0.1"/></geometry><material name="grey"><color rgba="0.5 0.5 0.5 1"/></material></visual>
    <collision><origin xyz="0 0 0.05"/><geometry><box size="0.3 0.3 0.1"/></geometry></collision>
    <inertial><origin xyz="0 0 0.05"/><mass value="5"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.08"/></inertial>
  </link>
  <link name="shoulder">
    <collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.06" length="0.2"/></geometry></collision>
    <inertial><origin xyz="0 0 0.1"/><mass value="3"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial>
  </link>
  <link name="upper_arm">
    <collision><geometry><mesh filename="package://quirk_arm/meshes/upper_arm.stl"/></geometry></collision>
    <inertial><origin xyz="0.2 0 0"/><mass value="2"/><inertia ixx="0" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial>
  </link>
  <link name="forearm">
    <collision><geometry><mesh filename="package://quirk_arm/meshes/forearm.dae"/></geometry></collision>
    <inertial><origin xyz="0.15 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/></inertial>
  </link>
  <link name="ee_link"/>
  <joint name="j1" type="revolute">
    <origin xyz="0 0 0.1"/>
    <parent link="base_link"/><child link="shoulder"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="100"/>
  </joint>
  <joint name="j2" type="revolute">
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <parent link="shoulder"/><child link="upper_arm"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="2" effort="100"/>
  </joint>
  <joint name="j3" type="revolute">
    <origin xyz="0.4 0 0"/>
    <parent link="upper_arm"/><child link="forearm"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" velocity="3" effort="50"/>
  </joint>
  <joint name="ee_joint" type="fixed">
    <origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/>
    <parent link="forearm"/><child link="ee_link"/>
  </joint>
</robot>
"#;

/// One quirk: its name, the text edits (`from`, `to`) that add it to [`QUIRK_ARM`], and
/// a fragment of the note the loader writes about it, if it writes one.
pub struct Quirk {
    /// A short name, also the variant's file name (`NAME.urdf`).
    pub name: &'static str,
    /// Replacements applied in order; each `from` must be in the text.
    pub edits: Vec<(&'static str, String)>,
    /// A fragment of the loader's note about it.
    pub note: Option<&'static str>,
}

impl Quirk {
    /// The arm with this quirk.
    pub fn text(&self) -> String {
        let mut text = QUIRK_ARM.to_string();
        for (from, to) in &self.edits {
            assert!(
                text.contains(from),
                "quirk {}: '{from}' is not in the arm",
                self.name
            );
            text = text.replacen(from, to, 1);
        }
        text
    }
}

fn quirk(name: &'static str, edits: &[(&'static str, &str)], note: Option<&'static str>) -> Quirk {
    Quirk {
        name,
        edits: edits.iter().map(|(f, t)| (*f, t.to_string())).collect(),
        note,
    }
}

/// Every quirk, each on its own.
pub fn quirks() -> Vec<Quirk> {
    vec![
        quirk(
            "zero_mass_frame",
            &[(
                r#"<link name="ee_link"/>"#,
                r#"<link name="ee_link"><inertial><mass value="0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>"#,
            )],
            Some("makes a link massless, its inertia ignored: ee_link"),
        ),
        quirk(
            "inertia_rounding_of_zero",
            &[(
                r#"<inertia ixx="0" ixy="0""#,
                r#"<inertia ixx="-4.4e-16" ixy="0""#,
            )],
            None,
        ),
        quirk(
            "inertia_not_positive_definite",
            &[(
                r#"iyy="0.03" iyz="0" izz="0.03""#,
                r#"iyy="0.03" iyz="0.05" izz="0.03""#,
            )],
            Some("the inertia tensor is not positive definite"),
        ),
        quirk(
            "inertia_triangle_inequality",
            &[(
                r#"iyy="0.01" iyz="0" izz="0.005""#,
                r#"iyy="0.01" iyz="0" izz="0.03""#,
            )],
            Some("the two smaller must add up to at least the largest"),
        ),
        quirk(
            "velocity_zero",
            &[(
                r#"lower="-2" upper="2" velocity="2""#,
                r#"lower="-2" upper="2" velocity="0""#,
            )],
            Some("velocity=\"0\": the velocity limit is unknown"),
        ),
        quirk(
            "limit_without_velocity",
            &[(r#"upper="2.5" velocity="3" "#, r#"upper="2.5" "#)],
            Some("no velocity attribute: the velocity limit is unknown"),
        ),
        quirk(
            "binary_stl_with_solid_header",
            &[("meshes/upper_arm.stl", "meshes/upper_arm_solid_header.stl")],
            None,
        ),
        quirk(
            "mass_without_inertia",
            &[(
                r#"<mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/>"#,
                r#"<mass value="1"/>"#,
            )],
            Some("has a <mass> but no <inertia>: a point mass"),
        ),
        quirk(
            "inertial_without_origin",
            &[(
                r#"<inertial><origin xyz="0 0 0.05"/><mass value="5"/>"#,
                r#"<inertial><mass value="5"/>"#,
            )],
            None,
        ),
        quirk(
            "dynamics_and_safety_controller",
            &[(
                r#"<limit lower="-3" upper="3" velocity="2" effort="100"/>"#,
                r#"<limit lower="-3" upper="3" velocity="2" effort="100"/>
    <dynamics damping="0.5" friction="0.1"/>
    <safety_controller soft_lower_limit="-2.9" soft_upper_limit="2.9" k_position="100" k_velocity="10"/>
    <calibration rising="0.0"/>"#,
            )],
            None,
        ),
        quirk(
            "gazebo_and_transmission_blocks",
            &[(
                "</robot>",
                r#"  <gazebo reference="shoulder"><material>Gazebo/Grey</material><selfCollide>true</selfCollide></gazebo>
  <gazebo><plugin name="control" filename="libgazebo_ros_control.so"><robotNamespace>/arm</robotNamespace></plugin></gazebo>
  <transmission name="t1">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="j1"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="m1"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
</robot>"#,
            )],
            None,
        ),
        quirk(
            "material_defined_once_used_by_name",
            &[
                (
                    r#"<material name="grey"><color rgba="0.5 0.5 0.5 1"/></material></visual>"#,
                    r#"<material name="grey"/></visual>"#,
                ),
                (
                    r#"<robot name="quirk_arm">"#,
                    r#"<robot name="quirk_arm">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>"#,
                ),
            ],
            None,
        ),
        quirk(
            "upper_case_mesh_extensions",
            &[
                ("meshes/upper_arm.stl", "meshes/UPPER_ARM.STL"),
                ("meshes/forearm.dae", "meshes/FOREARM.DAE"),
            ],
            None,
        ),
        quirk(
            "mesh_with_scale",
            &[(
                r#"meshes/forearm.dae"/>"#,
                r#"meshes/forearm_mm.dae" scale="0.001 0.001 0.001"/>"#,
            )],
            None,
        ),
        quirk(
            "several_collision_elements",
            &[(
                r#"<geometry><cylinder radius="0.06" length="0.2"/></geometry></collision>"#,
                r#"<geometry><cylinder radius="0.06" length="0.2"/></geometry></collision>
    <collision name="motor"><origin xyz="0 0.08 0.2"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision name="cable"><origin xyz="-0.07 0 0.1"/><geometry><capsule radius="0.01" length="0.15"/></geometry></collision>"#,
            )],
            None,
        ),
        quirk(
            "floating_frame_joint",
            &[(
                r#"<joint name="ee_joint" type="fixed">"#,
                r#"<joint name="ee_joint" type="floating">"#,
            )],
            Some("a floating joint: held at its origin"),
        ),
        quirk(
            "urdf_1_1_quaternion",
            &[
                (
                    r#"<robot name="quirk_arm">"#,
                    r#"<robot name="quirk_arm" version="1.1">"#,
                ),
                (
                    r#"<origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/>"#,
                    r#"<origin xyz="0.3 0 0" quat_xyzw="0 0.7071067811865476 0 0.7071067811865476"/>"#,
                ),
            ],
            None,
        ),
        quirk(
            "limit_without_lower",
            &[(r#"lower="-2.5" upper="2.5""#, r#"upper="2.5""#)],
            Some("no 'lower' attribute: 0, as urdfdom reads it"),
        ),
        quirk(
            "mimic_of_a_missing_joint",
            &[(
                r#"<limit lower="-2.5" upper="2.5" velocity="3" effort="50"/>"#,
                r#"<limit lower="-2.5" upper="2.5" velocity="3" effort="50"/><mimic joint="j3_twin" multiplier="1"/>"#,
            )],
            Some(
                "mimics 'j3_twin', which is not a joint of this robot: it is read as an independent joint",
            ),
        ),
    ]
}

/// The arm's package folder in `dir`: `dir/quirk_arm/package.xml` and its meshes (the
/// upper arm as binary STL with a plain header, and again with a header that starts with
/// `solid` and in upper case; the forearm as COLLADA, in upper case, and in millimetres).
/// Returns the folder to search for packages (`dir`).
pub fn write_package(dir: &TempDir) -> PathBuf {
    let upper = box_triangles([0.2, 0.0, 0.0], [0.22, 0.05, 0.05]);
    let forearm = box_triangles([0.15, 0.0, 0.0], [0.17, 0.04, 0.04]);
    let forearm_mm: Vec<[[f64; 3]; 3]> = forearm
        .iter()
        .map(|t| t.map(|p| p.map(|c| 1000.0 * c)))
        .collect();
    dir.write(
        "quirk_arm/package.xml",
        "<package format=\"2\"><name>quirk_arm</name></package>\n",
    );
    dir.write("quirk_arm/meshes/upper_arm.stl", binary_stl(&upper, b""));
    dir.write(
        "quirk_arm/meshes/upper_arm_solid_header.stl",
        binary_stl(&upper, b"solid upper_arm exported by a CAD tool"),
    );
    dir.write("quirk_arm/meshes/UPPER_ARM.STL", binary_stl(&upper, b""));
    dir.write("quirk_arm/meshes/forearm.dae", collada(&forearm));
    dir.write("quirk_arm/meshes/FOREARM.DAE", collada(&forearm));
    dir.write("quirk_arm/meshes/forearm_mm.dae", collada(&forearm_mm));
    dir.path().to_path_buf()
}

/// The 12 triangles of a box with the given centre and half extents (metres), wound
/// outward.
pub fn box_triangles(centre: [f64; 3], half: [f64; 3]) -> Vec<[[f64; 3]; 3]> {
    let corner = |i: usize| {
        std::array::from_fn(|k| centre[k] + if (i >> k) & 1 == 1 { half[k] } else { -half[k] })
    };
    let faces = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    faces
        .iter()
        .flat_map(|f| {
            [
                [corner(f[0]), corner(f[1]), corner(f[2])],
                [corner(f[0]), corner(f[2]), corner(f[3])],
            ]
        })
        .collect()
}

/// `triangles` as binary STL, the 80-byte header starting with `header` (zeros after it).
pub fn binary_stl(triangles: &[[[f64; 3]; 3]], header: &[u8]) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out[..header.len()].copy_from_slice(header);
    out.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
    for t in triangles {
        out.extend_from_slice(&[0u8; 12]); // normal: readers compute their own
        for p in t {
            for c in p {
                out.extend_from_slice(&(*c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    }
    out
}

/// `triangles` as one COLLADA 1.4 triangle mesh.
pub fn collada(triangles: &[[[f64; 3]; 3]]) -> String {
    let positions: Vec<String> = triangles
        .iter()
        .flatten()
        .flatten()
        .map(|c| c.to_string())
        .collect();
    let n = 3 * triangles.len();
    let indices: Vec<String> = (0..n).map(|i| i.to_string()).collect();
    format!(
        r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="m" name="m"><mesh>
      <source id="m-positions"><float_array id="m-positions-array" count="{count}">{positions}</float_array>
        <technique_common><accessor source="#m-positions-array" count="{n}" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="m-vertices"><input semantic="POSITION" source="#m-positions"/></vertices>
      <triangles count="{t}"><input semantic="VERTEX" source="#m-vertices" offset="0"/><p>{indices}</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes><visual_scene id="scene"><node id="n"><instance_geometry url="#m"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
"##,
        count = 3 * n,
        positions = positions.join(" "),
        t = triangles.len(),
        indices = indices.join(" "),
    )
}
