//! Where a write to a path lands: the chain of symlinks from it, the file at its end (links are written
//! through), and whether a hop of it names an open file descriptor (which a rename must not replace).

use std::path::{Path, PathBuf};

/// `path` and the paths its chain of symlinks leads to, in order: each hop the link before it names
/// (a relative link resolved against its directory), at most 40 links deep (the kernel's own limit).
/// The chain ends at a path that is no link, or that cannot be read.
fn link_chain(path: &Path) -> impl Iterator<Item = PathBuf> {
    std::iter::successors(Some(path.to_path_buf()), |hop| {
        let next = std::fs::read_link(hop).ok()?;
        Some(match hop.parent() {
            Some(dir) if next.is_relative() => dir.join(next),
            _ => next,
        })
    })
    .take(41)
}

/// The file a write to `path` replaces: `path` itself, or the final target of the symlink at `path`
/// (links are written through). A dangling link's target is created.
pub(super) fn write_target(path: &Path) -> PathBuf {
    link_chain(path).last().expect("the chain starts at the path")
}

/// The first hop of `path` or of its chain of symlinks that names an open file descriptor
/// (`/dev/stdout`, `/dev/fd/N`, `/proc/self/fd/N`), if any. Renaming a file over such a path would not
/// write to the descriptor: it would replace whatever file the descriptor's owner opened.
pub(super) fn descriptor_hop(path: &Path) -> Option<PathBuf> {
    let names_descriptor = |p: &Path| {
        let text = p.to_string_lossy();
        let parts: Vec<&str> = text.split('/').collect();
        matches!(text.as_ref(), "/dev/stdin" | "/dev/stdout" | "/dev/stderr")
            || text.starts_with("/dev/fd/")
            || (parts.len() >= 4 && parts[0].is_empty() && parts[1] == "proc" && parts[3] == "fd")
    };
    link_chain(path).take(40).find(|hop| names_descriptor(hop))
}
