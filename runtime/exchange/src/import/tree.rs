//! The URDF's link tree, checked: every link the child of at most one
//! joint (no closed loop), no mimic joint, one root, every link reached;
//! and where each element is in the file, for messages.

/// The tree of a parsed URDF, by index into its links and joints.
pub struct Tree {
    /// Each joint's parent and child link.
    pub ends: Vec<(usize, usize)>,
    /// The joint whose child each link is (`None` for the root).
    pub parent_joint: Vec<Option<usize>>,
    pub root: usize,
    /// The links parents first.
    pub order: Vec<usize>,
}

/// Where things are in the URDF file, for messages.
pub struct Source<'a> {
    pub path: &'a str,
    pub text: &'a str,
}

impl Source<'_> {
    /// `path:line` of the element `<tag ... name="NAME"`.
    pub fn at(&self, tag: &str, name: &str) -> String {
        format!("{}:{}", self.path, line_of(self.text, tag, name))
    }
}

/// The line (1-based) of the element `<tag ... name="NAME"`, for messages.
pub fn line_of(text: &str, tag: &str, name: &str) -> usize {
    let quoted = [format!("name=\"{name}\""), format!("name='{name}'")];
    let mut at = 0;
    while let Some(i) = text[at..].find(&format!("<{tag}")) {
        let start = at + i;
        let end = text[start..].find('>').map_or(text.len(), |e| start + e);
        if quoted.iter().any(|q| text[start..end].contains(q.as_str())) {
            return text[..start].matches('\n').count() + 1;
        }
        at = start + 1;
    }
    1
}

impl Tree {
    pub fn new(robot: &urdf_rs::Robot, src: &Source) -> Result<Tree, String> {
        let mut parent_joint = vec![None; robot.links.len()];
        let mut ends: Vec<(usize, usize)> = Vec::with_capacity(robot.joints.len());
        let link_index = |name: &str| robot.links.iter().position(|l| l.name == name);
        for (j, joint) in robot.joints.iter().enumerate() {
            let end = |link: &str| {
                link_index(link).ok_or_else(|| {
                    format!(
                        "{}: joint `{}`: no link `{link}`",
                        src.at("joint", &joint.name),
                        joint.name
                    )
                })
            };
            let (parent, child) = (end(&joint.parent.link)?, end(&joint.child.link)?);
            ends.push((parent, child));
            if let Some(other) = parent_joint[child] {
                let other: &urdf_rs::Joint = &robot.joints[other];
                return Err(format!(
                    "{}: joint `{}`: link `{}` is already the child of joint `{}`: a closed loop, which a spec's frame tree cannot hold",
                    src.at("joint", &joint.name),
                    joint.name,
                    joint.child.link,
                    other.name
                ));
            }
            parent_joint[child] = Some(j);
            if joint.mimic.is_some() {
                return Err(format!(
                    "{}: joint `{}` mimics another: a spec has no mimic joints (make it an input of its own)",
                    src.at("joint", &joint.name),
                    joint.name
                ));
            }
        }
        let roots: Vec<usize> = (0..robot.links.len())
            .filter(|&i| parent_joint[i].is_none())
            .collect();
        if roots.len() != 1 {
            let names: Vec<&str> = roots
                .iter()
                .map(|&i| robot.links[i].name.as_str())
                .collect();
            return Err(format!(
                "{}: expected one root link, found {}: {}",
                src.path,
                names.len(),
                names.join(", ")
            ));
        }
        let root = roots[0];
        let mut order = vec![root];
        let mut k = 0;
        while k < order.len() {
            let p = order[k];
            for &(parent, child) in &ends {
                if parent == p {
                    order.push(child);
                }
            }
            k += 1;
        }
        if order.len() != robot.links.len() {
            return Err(format!(
                "{}: some links are not connected to the root `{}`",
                src.path, robot.links[root].name
            ));
        }
        Ok(Tree {
            ends,
            parent_joint,
            root,
            order,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines() {
        let text = "<robot>\n<link name=\"a\"/>\n<joint name=\"j\" type=\"fixed\">\n";
        assert_eq!(line_of(text, "joint", "j"), 3);
        assert_eq!(line_of(text, "link", "a"), 2);
    }
}
