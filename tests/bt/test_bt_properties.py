"""Property tests over generated trees: build (and ticking) never crashes; export/import is the identity."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bt import SymbolicWorld, build, from_btcpp_xml, to_btcpp_xml
from schemas import Action, BTNode, Condition, Selector, Sequence
from specs import load_domain, load_scene

DOMAIN = load_domain()
SCENE = load_scene()
OBJECTS = SCENE.ids()
IDENT = st.from_regex(r"[a-z][a-z0-9_]{0,8}", fullmatch=True)
NAME = st.text(alphabet=st.characters(codec="utf-8", exclude_categories=("Cs", "Cc", "Cn")), max_size=12)


def _domain_leaf() -> st.SearchStrategy[BTNode]:
    """Leaves the domain knows, with the right arity and any scene objects (kinds may be wrong)."""
    conditions = st.sampled_from(DOMAIN.predicates).flatmap(
        lambda p: st.tuples(*[st.sampled_from(OBJECTS)] * p.arity).map(lambda a: Condition(predicate=p.name, args=a))
    )
    actions = st.sampled_from(DOMAIN.actions).flatmap(
        lambda d: st.tuples(*[st.sampled_from(OBJECTS)] * len(d.params)).map(lambda a: Action(action=d.name, args=a))
    )
    return st.one_of(conditions, actions)


def _free_leaf() -> st.SearchStrategy[BTNode]:
    """Leaves with arbitrary names and arguments (unknown actions, wrong arity …)."""

    def args(name: str) -> st.SearchStrategy[tuple[str, ...]]:
        # one arity per name: without a domain the ports are inferred from use
        return st.lists(IDENT, min_size=len(name) % 4, max_size=len(name) % 4).map(tuple)

    return st.one_of(
        IDENT.flatmap(lambda p: args(p).map(lambda a: Condition(predicate=p, args=a))),
        IDENT.map(lambda s: "act_" + s).flatmap(lambda p: args(p).map(lambda a: Action(action=p, args=a))),
    )


def _trees(leaves: st.SearchStrategy[BTNode]) -> st.SearchStrategy[BTNode]:
    return st.recursive(
        leaves,
        lambda kids: st.one_of(
            st.builds(lambda n, c: Sequence(name=n, children=tuple(c)), NAME, st.lists(kids, min_size=1, max_size=4)),
            st.builds(lambda n, c: Selector(name=n, children=tuple(c)), NAME, st.lists(kids, min_size=1, max_size=4)),
        ),
        max_leaves=25,
    )


FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FAST
@given(_trees(st.one_of(_domain_leaf(), _free_leaf())), st.integers(1, 3))
def test_build_and_tick_never_crash(tree: BTNode, ticks_per_action: int) -> None:
    world = SymbolicWorld(DOMAIN, SCENE, ticks_per_action=ticks_per_action)
    behaviour = build(tree, world)
    for _ in range(6):
        behaviour.tick_once()
    assert behaviour.status.name in ("RUNNING", "SUCCESS", "FAILURE")
    behaviour.stop(behaviour.status.INVALID)
    assert world.running == ()  # halting the tree halts every action that ran


@FAST
@given(_trees(_domain_leaf()))
def test_export_import_is_identity_with_domain_ports(tree: BTNode) -> None:
    assert from_btcpp_xml(to_btcpp_xml(tree, DOMAIN)).subtrees == (tree,)


@FAST
@given(_trees(_free_leaf()))
def test_export_import_is_identity_without_a_domain(tree: BTNode) -> None:
    text = to_btcpp_xml(tree)
    assert from_btcpp_xml(text).subtrees == (tree,)
