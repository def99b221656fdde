//! Enumerating bindings: every assignment of objects to typed variables, the one loop that
//! relaxed reachability (variables no body atom binds) and instantiation (quantifiers and
//! quantified effects) share.

use std::ops::ControlFlow;

use pddl::types::TypeId;

use super::lifted::{Lifted, Var};

/// The objects of any of `types` (a variable's type, or the members of its `either`),
/// sorted, each once.
pub(crate) fn objects_of(lifted: &Lifted, types: &[TypeId]) -> Vec<u32> {
    let mut objs: Vec<u32> = Vec::new();
    for t in types {
        objs.extend(&lifted.type_objects[t.0 as usize]);
    }
    objs.sort_unstable();
    objs.dedup();
    objs
}

/// How many bindings [`for_each_binding`] enumerates over `domains` (saturating).
pub(crate) fn count(domains: &[Vec<u32>]) -> u64 {
    domains.iter().fold(1u64, |total, d| total.saturating_mul(d.len() as u64))
}

/// Calls `f` with `env` binding `vars[i]` to each object of `domains[i]`, for every
/// combination, in odometer order: the first variable varies fastest, objects in their
/// domain's order. With no variables `f` is called once; with an empty domain never (and
/// `env` is not touched). `f` may stop the enumeration with `Break`; then, as after the
/// last combination, the variables are unbound again. Returns whether `f` stopped it; an
/// error from `f` is returned at once, leaving the variables bound.
pub(crate) fn for_each_binding<E>(
    vars: &[Var],
    domains: &[Vec<u32>],
    env: &mut [Option<u32>],
    mut f: impl FnMut(&mut [Option<u32>]) -> Result<ControlFlow<()>, E>,
) -> Result<bool, E> {
    debug_assert_eq!(vars.len(), domains.len());
    if domains.iter().any(Vec::is_empty) {
        return Ok(false);
    }
    let mut counters = vec![0usize; vars.len()];
    let stopped = 'combinations: loop {
        for (i, &v) in vars.iter().enumerate() {
            env[v as usize] = Some(domains[i][counters[i]]);
        }
        if f(env)?.is_break() {
            break true;
        }
        // Next combination.
        let mut i = 0;
        loop {
            if i == vars.len() {
                break 'combinations false;
            }
            counters[i] += 1;
            if counters[i] < domains[i].len() {
                break;
            }
            counters[i] = 0;
            i += 1;
        }
    };
    for &v in vars {
        env[v as usize] = None;
    }
    Ok(stopped)
}

#[cfg(test)]
mod tests {
    use super::*;

    type Seen = Vec<Vec<Option<u32>>>;

    fn bindings(vars: &[Var], domains: &[Vec<u32>], stop_after: usize) -> (Seen, Vec<Option<u32>>) {
        let mut env = vec![None; 4];
        let mut seen = Vec::new();
        let _ = for_each_binding::<()>(vars, domains, &mut env, |env| {
            seen.push(env.to_vec());
            Ok(if seen.len() == stop_after {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            })
        });
        (seen, env)
    }

    #[test]
    fn every_combination_once_the_first_variable_fastest() {
        let (seen, after) = bindings(&[2, 0], &[vec![5, 6], vec![7, 8, 9]], usize::MAX);
        let pairs: Vec<(u32, u32)> =
            seen.iter().map(|e| (e[2].unwrap_or(99), e[0].unwrap_or(99))).collect();
        assert_eq!(pairs, [(5, 7), (6, 7), (5, 8), (6, 8), (5, 9), (6, 9)]);
        assert_eq!(after, [None; 4]);
        assert_eq!(count(&[vec![5, 6], vec![7, 8, 9]]), 6);
    }

    #[test]
    fn no_variables_once_an_empty_domain_never_and_break_unbinds() {
        assert_eq!(bindings(&[], &[], usize::MAX).0.len(), 1);
        assert_eq!(bindings(&[1, 3], &[vec![1], vec![]], usize::MAX).0.len(), 0);
        let (seen, after) = bindings(&[1], &[vec![4, 5, 6]], 2);
        assert_eq!(seen.len(), 2);
        assert_eq!(after, [None; 4]);
        let mut env = vec![None; 2];
        let err = for_each_binding(&[0], &[vec![3]], &mut env, |_| Err("stop"));
        assert_eq!((err, env), (Err("stop"), vec![Some(3), None]));
    }
}
