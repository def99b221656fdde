//! The inducer's type hierarchy: `object`, under it `movable` (tracked objects) and `place`,
//! and under those the kinds of the scene's objects and places.

/// A type, as an index into [`Types`].
pub(crate) type TypeId = usize;

/// The root type.
pub(crate) const OBJECT: TypeId = 0;
/// Things the trajectory tracks (they can be held).
pub(crate) const MOVABLE: TypeId = 1;
/// Places: fixtures, mounts, surfaces, containers, and anything named but not tracked.
pub(crate) const PLACE: TypeId = 2;

/// A tree of named types.
#[derive(Clone, Debug)]
pub(crate) struct Types {
    names: Vec<String>,
    parents: Vec<Option<TypeId>>,
}

impl Types {
    /// `object`, `movable` and `place`.
    pub(crate) fn new() -> Types {
        Types {
            names: vec!["object".into(), "movable".into(), "place".into()],
            parents: vec![None, Some(OBJECT), Some(OBJECT)],
        }
    }

    /// The type called `name` under `parent`, added if new. A name that is taken by an
    /// object (`reserved`) gets a `_kind` suffix so that types and objects never share a
    /// name.
    pub(crate) fn intern(&mut self, name: &str, parent: TypeId, reserved: &[&str]) -> TypeId {
        let mut name = name.to_string();
        if reserved.contains(&name.as_str()) {
            name.push_str("_kind");
        }
        if let Some(id) = self.names.iter().position(|n| *n == name) {
            return id;
        }
        self.names.push(name);
        self.parents.push(Some(parent));
        self.names.len() - 1
    }

    /// The type's name.
    pub(crate) fn name(&self, t: TypeId) -> &str {
        self.names.get(t).map_or("object", String::as_str)
    }

    /// The type's parent (`None` for `object`).
    pub(crate) fn parent(&self, t: TypeId) -> Option<TypeId> {
        self.parents.get(t).copied().flatten()
    }

    /// How many types there are.
    pub(crate) fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether `a` is `b` or below it.
    pub(crate) fn is_sub(&self, a: TypeId, b: TypeId) -> bool {
        let mut t = Some(a);
        while let Some(x) = t {
            if x == b {
                return true;
            }
            t = self.parent(x);
        }
        false
    }

    /// Whether one of `a` and `b` is below the other (an object of one may be of the other).
    pub(crate) fn overlap(&self, a: TypeId, b: TypeId) -> bool {
        self.is_sub(a, b) || self.is_sub(b, a)
    }

    /// The most specific type above both.
    pub(crate) fn lca(&self, a: TypeId, b: TypeId) -> TypeId {
        let mut t = Some(a);
        while let Some(x) = t {
            if self.is_sub(b, x) {
                return x;
            }
            t = self.parent(x);
        }
        OBJECT
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hierarchy_answers_subtype_and_common_ancestor() {
        let mut t = Types::new();
        let item = t.intern("item", MOVABLE, &[]);
        let surface = t.intern("surface", PLACE, &[]);
        assert_eq!(t.intern("item", MOVABLE, &[]), item);
        assert!(t.is_sub(item, MOVABLE) && t.is_sub(item, OBJECT) && !t.is_sub(item, PLACE));
        assert_eq!(t.lca(item, surface), OBJECT);
        assert_eq!(t.lca(item, item), item);
        assert_eq!(t.lca(item, MOVABLE), MOVABLE);
        assert!(t.overlap(MOVABLE, item) && !t.overlap(item, surface));
        let clash = t.intern("tube", PLACE, &["tube"]);
        assert_eq!(t.name(clash), "tube_kind");
    }
}
