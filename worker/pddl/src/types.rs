//! The type hierarchy of a domain: `object` at the root, declared types, parents declared by
//! use, `either` unions, and the subtype relation.

use rustc_hash::FxHashMap;
use smol_str::SmolStr;

use crate::ast::{Domain, Name, TypeRef, fold};

/// A type's index in its [`TypeTable`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TypeId(pub u32);

/// The root type, `object`.
pub const OBJECT: TypeId = TypeId(0);

/// All types of a domain and their subtype relation.
#[derive(Clone, Debug)]
pub struct TypeTable {
    names: Vec<SmolStr>,
    index: FxHashMap<SmolStr, TypeId>,
    parents: Vec<Vec<TypeId>>,
    /// For each type, itself and all its ancestors, sorted.
    ancestors: Vec<Vec<TypeId>>,
    /// Types that are their own ancestors (reported by the checker; treated as roots).
    cyclic: Vec<TypeId>,
}

impl TypeTable {
    /// Builds the table from `(:types ...)`. A type is declared by being listed or by being
    /// some type's parent. Unknown names elsewhere are the checker's business.
    pub fn new(domain: &Domain) -> TypeTable {
        let mut t = TypeTable {
            names: vec![SmolStr::new_static("object")],
            index: FxHashMap::default(),
            parents: vec![Vec::new()],
            ancestors: Vec::new(),
            cyclic: Vec::new(),
        };
        t.index.insert(SmolStr::new_static("object"), OBJECT);
        for decl in &domain.types {
            let child = t.intern(&decl.name);
            let parents: Vec<TypeId> = match &decl.parent {
                None => vec![OBJECT],
                Some(p) => p.names().iter().map(|n| t.intern(n)).collect(),
            };
            for p in parents {
                if child != OBJECT && !t.parents[child.0 as usize].contains(&p) {
                    t.parents[child.0 as usize].push(p);
                }
            }
        }
        for i in 0..t.names.len() {
            if i != 0 && t.parents[i].is_empty() {
                t.parents[i].push(OBJECT);
            }
        }
        t.close();
        t
    }

    fn intern(&mut self, name: &Name) -> TypeId {
        let key = name.key();
        if let Some(&id) = self.index.get(&key) {
            return id;
        }
        let id = TypeId(self.names.len() as u32);
        self.names.push(key.clone());
        self.parents.push(Vec::new());
        self.index.insert(key, id);
        id
    }

    fn close(&mut self) {
        let n = self.names.len();
        self.ancestors = vec![Vec::new(); n];
        for start in 0..n {
            let mut seen = vec![false; n];
            let mut stack = vec![TypeId(start as u32)];
            while let Some(ty) = stack.pop() {
                if seen[ty.0 as usize] {
                    continue;
                }
                seen[ty.0 as usize] = true;
                for &p in &self.parents[ty.0 as usize] {
                    if p.0 as usize == start {
                        self.cyclic.push(TypeId(start as u32));
                    }
                    stack.push(p);
                }
            }
            seen[0] = true;
            self.ancestors[start] = (0..n).filter(|&i| seen[i]).map(|i| TypeId(i as u32)).collect();
        }
    }

    /// The type called `name` (case-insensitive), if declared.
    pub fn get(&self, name: &str) -> Option<TypeId> {
        self.index.get(&fold(name)).copied()
    }

    /// The types a [`TypeRef`] names, skipping undeclared ones; `None` means `object`.
    pub fn resolve(&self, ty: Option<&TypeRef>) -> Vec<TypeId> {
        match ty {
            None => vec![OBJECT],
            Some(t) => t.names().iter().filter_map(|n| self.get(&n.text)).collect(),
        }
    }

    /// The name of a type (case-folded).
    pub fn name(&self, id: TypeId) -> &str {
        &self.names[id.0 as usize]
    }

    /// All type names, `object` first.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.names.iter().map(SmolStr::as_str)
    }

    /// Number of types, `object` included.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether only `object` exists.
    pub fn is_empty(&self) -> bool {
        self.names.len() <= 1
    }

    /// Whether `sub` is `sup` or a descendant of it.
    pub fn is_subtype(&self, sub: TypeId, sup: TypeId) -> bool {
        sup == OBJECT || self.ancestors[sub.0 as usize].binary_search(&sup).is_ok()
    }

    /// The direct parents of a type.
    pub fn parents(&self, id: TypeId) -> &[TypeId] {
        &self.parents[id.0 as usize]
    }

    /// Types that are their own ancestors.
    pub fn cyclic(&self) -> &[TypeId] {
        &self.cyclic
    }

    /// Whether an object declared with types `of` (each of which it belongs to) belongs to
    /// one of `to`.
    pub fn object_fits(&self, of: &[TypeId], to: &[TypeId]) -> bool {
        of.iter().any(|&a| to.iter().any(|&b| self.is_subtype(a, b)))
    }

    /// Whether every value of a variable ranging over the union `of` is in the union `to`.
    pub fn variable_fits(&self, of: &[TypeId], to: &[TypeId]) -> bool {
        of.iter().all(|&a| to.iter().any(|&b| self.is_subtype(a, b)))
    }

    /// Whether some object could be in both unions (one type is a subtype of the other).
    pub fn overlaps(&self, a: &[TypeId], b: &[TypeId]) -> bool {
        a.iter().any(|&x| b.iter().any(|&y| self.is_subtype(x, y) || self.is_subtype(y, x)))
    }

    /// Shows a union of types: `block` or `(either a b)`.
    pub fn show(&self, ids: &[TypeId]) -> String {
        match ids {
            [] => "object".to_string(),
            [one] => self.name(*one).to_string(),
            many => {
                let names: Vec<&str> = many.iter().map(|&i| self.name(i)).collect();
                format!("(either {})", names.join(" "))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parser::parse_domain;

    #[test]
    fn hierarchy_with_implicit_parents() {
        let d = parse_domain(
            "(define (domain d) (:types truck plane - vehicle vehicle package - physobj \
             city) (:predicates))",
        )
        .value;
        let t = TypeTable::new(&d);
        let id = |n: &str| t.get(n).unwrap();
        assert!(t.is_subtype(id("truck"), id("physobj")));
        assert!(t.is_subtype(id("truck"), OBJECT));
        assert!(!t.is_subtype(id("physobj"), id("truck")));
        assert!(!t.is_subtype(id("city"), id("physobj")));
        assert!(t.variable_fits(&[id("truck"), id("plane")], &[id("vehicle")]));
        assert!(!t.variable_fits(&[id("truck"), id("city")], &[id("vehicle")]));
        assert!(t.object_fits(&[id("truck"), id("city")], &[id("vehicle")]));
        assert!(t.overlaps(&[id("vehicle")], &[id("truck")]));
        assert!(!t.overlaps(&[id("city")], &[id("truck")]));
        assert!(t.cyclic().is_empty());
        assert_eq!(t.get("TRUCK"), Some(id("truck")));
    }

    #[test]
    fn cycles_are_found() {
        let d = parse_domain("(define (domain d) (:types a - b b - a))").value;
        let t = TypeTable::new(&d);
        assert_eq!(t.cyclic().len(), 2);
    }
}
