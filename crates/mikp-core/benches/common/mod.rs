//! What the benchmarks share: where the example-robot-data URDFs are.

use std::path::PathBuf;

/// example-robot-data's `robots` folder: `EXAMPLE_ROBOT_DATA_ROBOTS`, or where the Python that
/// `python3` runs has it installed (`pip install example-robot-data`); `None` without it.
pub(crate) fn robots_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("EXAMPLE_ROBOT_DATA_ROBOTS") {
        return Some(PathBuf::from(dir));
    }
    let out = std::process::Command::new("python3")
        .args(["-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"])
        .output()
        .ok()?;
    let dir =
        PathBuf::from(String::from_utf8(out.stdout).ok()?.trim()).join("cmeel.prefix/share/example-robot-data/robots");
    dir.is_dir().then_some(dir)
}
