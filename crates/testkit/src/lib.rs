//! Test support shared by loadplan's crates: where the workspace and the shared robot
//! models are, temporary folders, and reference formulas written independently of the
//! code under test (plain arrays, no nalgebra).
//!
//! ```
//! let dir = loadplan_testkit::TempDir::new("example");
//! let path = dir.write("scene.toml", "name = \"empty\"\n");
//! assert!(path.starts_with(dir.path()));
//! ```

pub mod chains;
pub mod quirks;
pub mod two_link;

use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The workspace root (the folder with the top-level `Cargo.toml`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("workspace root exists")
}

/// The project's own loading arm, `robots/loader6/loader6.urdf`.
pub fn loader6_urdf() -> PathBuf {
    workspace_root().join("robots/loader6/loader6.urdf")
}

/// The example task, `scenes/loading_task.toml`, with its robot, limits and scene paths
/// made absolute, so that an edited copy can be written anywhere.
pub fn example_task_text() -> String {
    let root = workspace_root();
    std::fs::read_to_string(root.join("scenes/loading_task.toml"))
        .expect("the example task is readable")
        .replace("\"../robots/", &format!("\"{}/robots/", root.display()))
        .replace(
            "\"loading_cell.toml\"",
            &format!("\"{}\"", root.join("scenes/loading_cell.toml").display()),
        )
}

/// The folder of real robot models, `../shared/robots` beside the workspace.
///
/// Returns `None` (after printing one line) when it is missing on a developer's machine,
/// so a test can return early; under `CI=true` a missing folder fails the test.
pub fn shared_robots() -> Option<PathBuf> {
    let dir = workspace_root().join("../shared/robots");
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!(
            "CI=true but {} is missing: CI must provide ../shared",
            dir.display()
        );
    }
    eprintln!(
        "skipped: {} not found (a fresh clone without ../shared)",
        dir.display()
    );
    None
}

/// One shared robot model: its folder name and its URDF.
#[derive(Clone, Debug)]
pub struct SharedRobot {
    /// Folder name, for example `abb_irb2400`.
    pub name: String,
    /// The URDF file in that folder.
    pub urdf: PathBuf,
}

/// Every model in the shared folder (each subfolder with one `.urdf`), sorted by name.
pub fn shared_robot_list(dir: &Path) -> Vec<SharedRobot> {
    let mut robots: Vec<SharedRobot> = std::fs::read_dir(dir)
        .expect("shared robots folder is readable")
        .filter_map(|e| {
            let folder = e.ok()?.path();
            let urdf = std::fs::read_dir(&folder)
                .ok()?
                .filter_map(|f| f.ok().map(|f| f.path()))
                .find(|p| p.extension().is_some_and(|x| x == "urdf"))?;
            Some(SharedRobot {
                name: folder.file_name()?.to_string_lossy().into_owned(),
                urdf,
            })
        })
        .collect();
    robots.sort_by(|a, b| a.name.cmp(&b.name));
    robots
}

/// OPW parameters in the convention of Brandstoetter, Angerer and Hofbaur (2014) and the
/// opw_kinematics library: `q_opw[i] = sign_corrections[i] * q_urdf[i] - offsets[i]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct OpwReference {
    /// Shoulder offset along x.
    pub a1: f64,
    /// Elbow offset (forearm axis from axis 3).
    pub a2: f64,
    /// Lateral offset along y.
    pub b: f64,
    /// Height of axis 2 above the base.
    pub c1: f64,
    /// Upper arm length.
    pub c2: f64,
    /// Forearm length, axis 3 to the wrist centre.
    pub c3: f64,
    /// Wrist centre to the tool flange.
    pub c4: f64,
    /// Joint offsets, radians.
    pub offsets: [f64; 6],
    /// Sign corrections, +1 or -1.
    pub sign_corrections: [f64; 6],
}

/// The OPW parameters of the shared arms, from `opw.toml` in the shared robots folder.
pub fn opw_references(dir: &Path) -> BTreeMap<String, OpwReference> {
    let text = std::fs::read_to_string(dir.join("opw.toml")).expect("opw.toml is readable");
    toml::from_str(&text).expect("opw.toml parses")
}

/// The loader6 arm's OPW parameters as documented in its URDF header.
pub fn loader6_opw() -> OpwReference {
    OpwReference {
        a1: 0.20,
        a2: -0.12,
        b: 0.0,
        c1: 0.65,
        c2: 0.85,
        c3: 0.80,
        c4: 0.15,
        offsets: [0.0, -std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
        sign_corrections: [1.0, -1.0, 1.0, 1.0, 1.0, 1.0],
    }
}

/// Closed-form OPW forward kinematics (the published formula, as in opw_kinematics):
/// the tool position (metres) and rotation matrix (row-major, tool axes as columns) in
/// the base frame for URDF joint values `q`.
pub fn opw_forward(p: &OpwReference, q: &[f64; 6]) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut t = [0.0; 6];
    for i in 0..6 {
        t[i] = q[i] * p.sign_corrections[i] - p.offsets[i];
    }
    let psi3 = p.a2.atan2(p.c3);
    let k = (p.a2 * p.a2 + p.c3 * p.c3).sqrt();
    let cx1 = p.c2 * t[1].sin() + k * (t[1] + t[2] + psi3).sin() + p.a1;
    let cy1 = p.b;
    let cz1 = p.c2 * t[1].cos() + k * (t[1] + t[2] + psi3).cos();
    let c0 = [
        cx1 * t[0].cos() - cy1 * t[0].sin(),
        cx1 * t[0].sin() + cy1 * t[0].cos(),
        cz1 + p.c1,
    ];
    let (s1, c1) = t[0].sin_cos();
    let (s2, c2) = t[1].sin_cos();
    let (s3, c3) = t[2].sin_cos();
    let (s4, c4) = t[3].sin_cos();
    let (s5, c5) = t[4].sin_cos();
    let (s6, c6) = t[5].sin_cos();
    let r0c = [
        [
            c1 * c2 * c3 - c1 * s2 * s3,
            -s1,
            c1 * c2 * s3 + c1 * s2 * c3,
        ],
        [s1 * c2 * c3 - s1 * s2 * s3, c1, s1 * c2 * s3 + s1 * s2 * c3],
        [-s2 * c3 - c2 * s3, 0.0, -s2 * s3 + c2 * c3],
    ];
    let rce = [
        [c4 * c5 * c6 - s4 * s6, -c4 * c5 * s6 - s4 * c6, c4 * s5],
        [s4 * c5 * c6 + c4 * s6, -s4 * c5 * s6 + c4 * c6, s4 * s5],
        [-s5 * c6, s5 * s6, c5],
    ];
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|m| r0c[i][m] * rce[m][j]).sum();
        }
    }
    let position = [
        c0[0] + p.c4 * r[0][2],
        c0[1] + p.c4 * r[1][2],
        c0[2] + p.c4 * r[2][2],
    ];
    (position, r)
}

/// A folder under the system's temporary folder, removed when dropped.
#[derive(Debug)]
pub struct TempDir {
    path: PathBuf,
}

impl TempDir {
    /// Creates a new, empty, uniquely named folder.
    pub fn new(label: &str) -> Self {
        use std::sync::atomic::{AtomicU64, Ordering};
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path =
            std::env::temp_dir().join(format!("loadplan-{label}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).expect("temporary folder can be created");
        Self { path }
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes `contents` to `name` inside the folder and returns its path.
    pub fn write(&self, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
        let file = self.path.join(name);
        if let Some(parent) = file.parent() {
            std::fs::create_dir_all(parent).expect("parent folder can be created");
        }
        std::fs::write(&file, contents).expect("file can be written");
        file
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.path);
    }
}

/// A small deterministic generator (SplitMix64) for test inputs, so tests need no
/// random-number crate and draw the same values on every machine.
#[derive(Clone, Debug)]
pub struct TestRng(u64);

impl TestRng {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// A uniform draw in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A uniform draw in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// A cube of side `2 * half` centred on the origin, as OBJ text (8 vertices, 12
/// triangles wound outward).
pub fn cube_obj(half: f64) -> String {
    let mut obj = String::new();
    for x in [-half, half] {
        for y in [-half, half] {
            for z in [-half, half] {
                obj.push_str(&format!("v {x} {y} {z}\n"));
            }
        }
    }
    for f in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        obj.push_str(&format!(
            "f {} {} {}\nf {} {} {}\n",
            f[0], f[1], f[2], f[0], f[2], f[3]
        ));
    }
    obj
}

/// A one-joint test robot: a 1 m arm turning about z (joint `turn`, +-3.2 rad, 3 rad/s)
/// with a ball of radius 5 mm at its end (link `arm`).
pub const ROD_URDF: &str = r#"<robot name="rod">
  <link name="base"/>
  <link name="arm"><collision><origin xyz="1 0 0"/><geometry><sphere radius="0.005"/></geometry></collision></link>
  <joint name="turn" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" velocity="3" effort="0"/>
  </joint>
</robot>"#;

/// The rod robot on a slide: joint `turn` about z within `turn` (lower, upper, rad, 3
/// rad/s) carries link `hub`, and prismatic joint `lift` raises link `arm`, a ball of
/// radius 5 mm 1 m out, by up to 0.3 m along z (1 m/s). `more` (links and joints) is
/// added to the robot as it is.
pub fn lifted_rod_urdf(turn: [f64; 2], more: &str) -> String {
    format!(
        r#"<robot name="lifted rod">
  <link name="base"/>
  <link name="hub"/>
  <link name="arm"><collision><origin xyz="1 0 0"/><geometry><sphere radius="0.005"/></geometry></collision></link>
  <joint name="turn" type="revolute">
    <parent link="base"/><child link="hub"/><axis xyz="0 0 1"/>
    <limit lower="{}" upper="{}" velocity="3" effort="0"/>
  </joint>
  <joint name="lift" type="prismatic">
    <parent link="hub"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.3" velocity="1" effort="0"/>
  </joint>
{more}</robot>"#,
        turn[0], turn[1]
    )
}

/// A scene for [`ROD_URDF`]: one box `plate`, 0.2 m square and `thickness` metres thick,
/// its middle 1 m out at `angle` (radians about z), standing across the ball's path.
pub fn rod_plate_scene(angle: f64, thickness: f64) -> String {
    format!(
        "[[obstacle]]\nname = \"plate\"\ntype = \"box\"\nsize = [0.2, {thickness}, 0.2]\nxyz = [{}, {}, 0.0]\nrpy = [0.0, 0.0, {angle}]\n",
        angle.cos(),
        angle.sin()
    )
}

/// Keeps every core of the machine busy until dropped: for tests that a result does not
/// depend on how fast or how busy the machine is.
#[derive(Debug)]
pub struct BusyCores {
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    threads: Vec<std::thread::JoinHandle<()>>,
}

impl BusyCores {
    /// Starts one spinning thread per core.
    pub fn start() -> Self {
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
        let threads = (0..cores)
            .map(|_| {
                let stop = stop.clone();
                std::thread::spawn(move || {
                    let mut x = 1u64;
                    while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                        x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
                        std::hint::black_box(x);
                    }
                })
            })
            .collect();
        Self { stop, threads }
    }
}

impl Drop for BusyCores {
    fn drop(&mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

/// A closed triangle mesh as binary STL: a torus with `rings x sectors x 2` triangles
/// (major radius `big`, tube radius `small`, metres, about the z axis), wound outward.
pub fn torus_stl(big: f64, small: f64, rings: usize, sectors: usize) -> Vec<u8> {
    let point = |i: usize, j: usize| {
        let u = std::f64::consts::TAU * (i % rings) as f64 / rings as f64;
        let v = std::f64::consts::TAU * (j % sectors) as f64 / sectors as f64;
        let r = big + small * v.cos();
        [r * u.cos(), r * u.sin(), small * v.sin()]
    };
    let mut triangles = Vec::with_capacity(2 * rings * sectors);
    for i in 0..rings {
        for j in 0..sectors {
            let (a, b, c, d) = (
                point(i, j),
                point(i + 1, j),
                point(i + 1, j + 1),
                point(i, j + 1),
            );
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    quirks::binary_stl(&triangles, b"")
}
