"""Behaviour trees on py_trees: schema → reactive tree over a World protocol, symbolic world and
virtual tick, SVR/LCR checks, backchaining synthesis, BT.CPP v4 XML and ascii/dot rendering.

Depends only on :mod:`schemas` and py_trees; never on the simulator.
"""

from bt.btcpp import Imported, from_btcpp_xml, to_btcpp_xml
from bt.build import ActionLeaf, ConditionLeaf, ReactiveSelector, ReactiveSequence, build, halt_tree
from bt.checks import check_lcr, check_plan, check_svr
from bt.diagnostics import Diagnostic, LogicCheck, PlanCheck, StageCheck, diagnostics_json
from bt.errors import BTError
from bt.failure import FailedNode, failed_node
from bt.model import GroundAction, goal_of, ground
from bt.render import to_ascii, to_dot
from bt.symbolic import SymbolicWorld
from bt.synthesize import extend, goal_conditions, synthesize_plan, synthesize_subtree
from bt.virtual_tick import Trace, TraceEvent, virtual_tick
from bt.world import ActionStatus, Outcome, World

__all__ = [
    "ActionLeaf",
    "ActionStatus",
    "BTError",
    "ConditionLeaf",
    "Diagnostic",
    "FailedNode",
    "GroundAction",
    "Imported",
    "LogicCheck",
    "Outcome",
    "PlanCheck",
    "ReactiveSelector",
    "ReactiveSequence",
    "StageCheck",
    "SymbolicWorld",
    "Trace",
    "TraceEvent",
    "World",
    "build",
    "check_lcr",
    "check_plan",
    "check_svr",
    "diagnostics_json",
    "extend",
    "failed_node",
    "from_btcpp_xml",
    "goal_conditions",
    "goal_of",
    "ground",
    "halt_tree",
    "synthesize_plan",
    "synthesize_subtree",
    "to_ascii",
    "to_btcpp_xml",
    "to_dot",
    "virtual_tick",
]
