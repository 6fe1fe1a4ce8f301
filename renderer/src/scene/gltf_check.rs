//! Checks of a glTF document that the `gltf` crate leaves to its readers, made before anything
//! is read: the node graph is a forest (a node that is its own descendant would be walked
//! forever), and every accessor weft reads — positions, normals, texture coordinates,
//! indices — exists, has the type the reader assumes, a byte stride no smaller than its
//! element, and lies inside its buffer view, which lies inside its buffer. The crate panics
//! (or loops) on each of these; here they are one-line errors naming the file.

use crate::error::{Error, Result};
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;
use std::path::Path;

/// Every check above, on the document's JSON.
pub fn check(root: &gltf::json::Root, path: &Path) -> Result<()> {
    check_forest(root, path)?;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let at = |what: &str| format!("mesh {m} primitive {p}: {what}");
            for (semantic, index) in &prim.attributes {
                let allowed: &[(Type, &[ComponentType])] = match semantic {
                    Checked::Valid(gltf::json::mesh::Semantic::Positions)
                    | Checked::Valid(gltf::json::mesh::Semantic::Normals) => {
                        &[(Type::Vec3, &[ComponentType::F32])]
                    }
                    Checked::Valid(gltf::json::mesh::Semantic::TexCoords(_)) => &[(
                        Type::Vec2,
                        &[ComponentType::F32, ComponentType::U8, ComponentType::U16],
                    )],
                    _ => continue, // not read by weft
                };
                check_accessor(root, index.value(), allowed, path, &at("attribute"))?;
            }
            if let Some(i) = &prim.indices {
                let allowed: &[(Type, &[ComponentType])] = &[(
                    Type::Scalar,
                    &[ComponentType::U8, ComponentType::U16, ComponentType::U32],
                )];
                check_accessor(root, i.value(), allowed, path, &at("indices"))?;
            }
        }
    }
    Ok(())
}

/// Each node is reached at most once from the scenes' roots and the nodes' children (glTF
/// requires the node hierarchy to be a set of disjoint trees).
fn check_forest(root: &gltf::json::Root, path: &Path) -> Result<()> {
    let n = root.nodes.len();
    let mut parent_count = vec![0u32; n];
    for (i, node) in root.nodes.iter().enumerate() {
        for c in node.children.iter().flatten() {
            let c = c.value();
            if c >= n {
                return Err(Error::file(
                    path,
                    format!("node {i} has a missing child {c}"),
                ));
            }
            parent_count[c] += 1;
            if parent_count[c] > 1 || c == i {
                return Err(Error::file(
                    path,
                    format!("node {c} has more than one parent (glTF nodes must form trees)"),
                ));
            }
        }
    }
    // With at most one parent each, a node not reachable from a parentless root is on a cycle.
    let mut reached = vec![false; n];
    let mut stack: Vec<usize> = (0..n).filter(|&i| parent_count[i] == 0).collect();
    while let Some(i) = stack.pop() {
        reached[i] = true;
        stack.extend(root.nodes[i].children.iter().flatten().map(|c| c.value()));
    }
    if let Some(i) = reached.iter().position(|r| !r) {
        return Err(Error::file(
            path,
            format!("node {i} is its own descendant (glTF nodes must form trees)"),
        ));
    }
    for s in &root.scenes {
        for r in &s.nodes {
            if r.value() >= n {
                return Err(Error::file(
                    path,
                    format!("a scene lists missing node {}", r.value()),
                ));
            }
        }
    }
    Ok(())
}

fn component_size(c: ComponentType) -> u64 {
    match c {
        ComponentType::I8 | ComponentType::U8 => 1,
        ComponentType::I16 | ComponentType::U16 => 2,
        ComponentType::U32 | ComponentType::F32 => 4,
    }
}

fn check_accessor(
    root: &gltf::json::Root,
    index: usize,
    allowed: &[(Type, &[ComponentType])],
    path: &Path,
    at: &str,
) -> Result<()> {
    let bad = |msg: String| Err(Error::file(path, format!("{at}: accessor {index} {msg}")));
    let Some(a) = root.accessors.get(index) else {
        return bad(format!(
            "does not exist ({} accessors)",
            root.accessors.len()
        ));
    };
    let (Checked::Valid(ty), Checked::Valid(comp)) = (&a.type_, &a.component_type) else {
        return bad("has an invalid type".into());
    };
    let comp = comp.0;
    if !allowed.iter().any(|(t, cs)| t == ty && cs.contains(&comp)) {
        return bad(format!(
            "has type {ty:?} of {comp:?}, which this attribute cannot be"
        ));
    }
    if a.sparse.is_some() {
        return bad("is sparse, which weft does not read".into());
    }
    let Some(view_index) = a.buffer_view.map(|v| v.value()) else {
        return bad("has no buffer view".into());
    };
    let Some(view) = root.buffer_views.get(view_index) else {
        return bad(format!("refers to missing buffer view {view_index}"));
    };
    let Some(buffer) = root.buffers.get(view.buffer.value()) else {
        return bad(format!(
            "'s view refers to missing buffer {}",
            view.buffer.value()
        ));
    };
    let elem = component_size(comp) * ty.multiplicity() as u64;
    let stride = view.byte_stride.map_or(elem, |s| s.0 as u64);
    if stride < elem {
        return bad(format!(
            "has a byte stride of {stride}, smaller than its {elem}-byte element"
        ));
    }
    let view_end = view
        .byte_offset
        .map_or(0, |o| o.0)
        .checked_add(view.byte_length.0);
    if view_end.is_none_or(|e| e > buffer.byte_length.0) {
        return bad("'s buffer view runs past the end of its buffer".into());
    }
    let count = a.count.0;
    if count > 0 {
        let end = (count - 1)
            .checked_mul(stride)
            .and_then(|v| v.checked_add(elem))
            .and_then(|v| v.checked_add(a.byte_offset.map_or(0, |o| o.0)));
        if end.is_none_or(|e| e > view.byte_length.0) {
            return bad(format!(
                "({count} elements) runs past the end of its buffer view"
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn root(json: &str) -> gltf::json::Root {
        gltf::json::deserialize::from_str(json).unwrap()
    }

    #[test]
    fn cycles_and_shared_children_are_refused() {
        let p = Path::new("t.gltf");
        let cyc =
            root(r#"{"asset":{"version":"2.0"},"nodes":[{"children":[1]},{"children":[0]}]}"#);
        let e = check(&cyc, p).unwrap_err().to_string();
        assert!(e.contains("its own descendant"), "{e}");
        let selfish = root(r#"{"asset":{"version":"2.0"},"nodes":[{"children":[0]}]}"#);
        assert!(check(&selfish, p).is_err());
        let ok = root(r#"{"asset":{"version":"2.0"},"nodes":[{"children":[1]},{}]}"#);
        check(&ok, p).unwrap();
    }

    #[test]
    fn accessors_are_checked_against_their_views() {
        let p = Path::new("t.gltf");
        let doc = |stride: u32, ctype: u32, count: u32| {
            root(&format!(
                r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"byteLength":36}}],
                "bufferViews":[{{"buffer":0,"byteLength":36,"byteStride":{stride}}}],
                "accessors":[{{"bufferView":0,"componentType":{ctype},"count":{count},"type":"VEC3"}}],
                "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}]}}"#
            ))
        };
        check(&doc(12, 5126, 3), p).unwrap();
        let e = check(&doc(4, 5126, 3), p).unwrap_err().to_string();
        assert!(e.contains("byte stride of 4"), "{e}");
        let e = check(&doc(12, 5126, 4), p).unwrap_err().to_string();
        assert!(e.contains("runs past the end"), "{e}");
        let e = check(&doc(12, 5121, 3), p).unwrap_err().to_string();
        assert!(e.contains("cannot be"), "{e}");
    }
}
