//! The `<disable_collisions>` pairs of a MoveIt SRDF, and its groups' chains.

use loadplan_robot::{FileError, Location};
use std::path::Path;

/// A pair of links that collision checking skips, with the SRDF's reason.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DisabledPair {
    /// First link.
    pub link1: String,
    /// Second link.
    pub link2: String,
    /// The `reason` attribute (`Adjacent`, `Never`, ...), empty when absent.
    pub reason: String,
    /// Line in the SRDF.
    pub line: u32,
}

/// The SRDF `text` (of `path`) as an XML document.
fn parse<'t>(path: &Path, text: &'t str) -> Result<roxmltree::Document<'t>, FileError> {
    roxmltree::Document::parse(text).map_err(|e| FileError::Parse {
        at: Location::new(path, Some(e.pos().row)),
        message: format!("malformed XML: {e}"),
    })
}

/// The `<chain base_link=".." tip_link=".."/>` of the SRDF's `<group name="group">`, as
/// (base link, tip link); `None` where the group has no chain (a group of joints, links
/// or subgroups) or the SRDF no such group.
pub fn read_group_chain(path: &Path, group: &str) -> Result<Option<(String, String)>, FileError> {
    let text = FileError::read_text(path)?;
    let doc = parse(path, &text)?;
    let Some(chain) = doc
        .descendants()
        .filter(|n| n.has_tag_name("group") && n.attribute("name") == Some(group))
        .flat_map(|g| g.children())
        .find(|n| n.has_tag_name("chain"))
    else {
        return Ok(None);
    };
    let attr = |name: &str| {
        chain
            .attribute(name)
            .map(str::to_string)
            .ok_or_else(|| FileError::Parse {
                at: Location::new(path, Some(doc.text_pos_at(chain.range().start).row)),
                message: format!("group '{group}': <chain> without its '{name}' attribute"),
            })
    };
    Ok(Some((attr("base_link")?, attr("tip_link")?)))
}

/// Reads every `<disable_collisions link1=".." link2=".." reason=".."/>` of an SRDF.
pub fn read_disabled_pairs(path: &Path) -> Result<Vec<DisabledPair>, FileError> {
    let text = FileError::read_text(path)?;
    let doc = parse(path, &text)?;
    let mut pairs = Vec::new();
    for node in doc
        .descendants()
        .filter(|n| n.has_tag_name("disable_collisions"))
    {
        let line = doc.text_pos_at(node.range().start).row;
        let attr = |name: &str| {
            node.attribute(name)
                .map(str::to_string)
                .ok_or_else(|| FileError::Parse {
                    at: Location::new(path, Some(line)),
                    message: format!("<disable_collisions> without its '{name}' attribute"),
                })
        };
        pairs.push(DisabledPair {
            link1: attr("link1")?,
            link2: attr("link2")?,
            reason: node.attribute("reason").unwrap_or("").to_string(),
            line,
        });
    }
    Ok(pairs)
}
