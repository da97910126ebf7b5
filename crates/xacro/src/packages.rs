//! ROS packages on disk: where `$(find pkg)` and `package://pkg/...` point.

use std::path::{Path, PathBuf};

/// The folders searched for ROS packages: `given` (a user's `--package-path`s, a task's
/// `package_paths`), then those in `ROS_PACKAGE_PATH` (colon separated), in order.
pub fn package_search_paths(given: impl IntoIterator<Item = PathBuf>) -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = given.into_iter().collect();
    if let Some(v) = std::env::var_os("ROS_PACKAGE_PATH") {
        paths.extend(std::env::split_paths(&v).filter(|p| !p.as_os_str().is_empty()));
    }
    paths
}

/// The folder of ROS package `package`: the first of `package_paths` that is it or holds
/// it up to three levels down (known by its folder name or its `package.xml`).
pub fn package_folder(package: &str, package_paths: &[PathBuf]) -> Option<PathBuf> {
    package_paths
        .iter()
        .find_map(|dir| find_package(dir, package, 3))
}

fn find_package(dir: &Path, package: &str, depth: u32) -> Option<PathBuf> {
    if is_package(dir, package) {
        return Some(dir.to_path_buf());
    }
    let direct = dir.join(package);
    if direct.is_dir() {
        return Some(direct);
    }
    if depth == 0 {
        return None;
    }
    let mut subdirs: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    subdirs.sort();
    subdirs
        .iter()
        .find_map(|sub| find_package(sub, package, depth - 1))
}

fn is_package(dir: &Path, package: &str) -> bool {
    if dir.file_name().is_some_and(|n| n == package) {
        return true;
    }
    let Ok(manifest) = std::fs::read_to_string(dir.join("package.xml")) else {
        return false;
    };
    roxmltree::Document::parse(&manifest).is_ok_and(|doc| {
        doc.root_element()
            .children()
            .any(|c| c.has_tag_name("name") && c.text().map(str::trim) == Some(package))
    })
}
