"""The remap rules of a process's ROS arguments, handed on to a process it starts for a node.

A node that starts a helper process for part of its work (the fused ``alert_chain`` and its
model process, ``nodes/alert_chain_models.py``) gives it its own name and namespace; for the
helper's topics to land where the node's do, it also needs the node's topic remaps
(``--ros-args -r <from>:=<to>``, from the command line or the graph file's ``remaps``). Rule
syntax as rcl's: ``[<node name>:]<from>:=<to>``; a rule without a node prefix applies to every
node of the process, one prefixed with the node's name is re-addressed to the helper, one for
another node is not handed on, and the ``__node`` / ``__name`` / ``__ns`` rules are not either
(the helper is named explicitly).
"""

from __future__ import annotations

import re
from collections.abc import Sequence

REMAP_FLAGS = ("-r", "--remap")
#: a node-name prefix (a valid node name followed by ':' that does not start '://')
_NODE_PREFIX = re.compile(r"^(?P<node>[A-Za-z_][A-Za-z0-9_]*):(?!//)(?P<rule>.+)$")
_NAME_RULES = ("__node", "__name", "__ns")


def remap_rules(argv: Sequence[str]) -> list[str]:
    """Every ``-r`` / ``--remap`` rule inside the ``--ros-args`` sections of ``argv``, in order."""
    rules: list[str] = []
    in_ros = False
    it = iter(argv)
    for tok in it:
        if tok == "--ros-args":
            in_ros = True
        elif tok == "--" and in_ros:
            in_ros = False
        elif in_ros and tok in REMAP_FLAGS:
            rule = next(it, None)
            if rule is not None:
                rules.append(rule)
    return rules


def rules_for_helper(rules: Sequence[str], node_name: str, helper_name: str) -> list[str]:
    """``rules`` of node ``node_name``'s process as they apply to a helper node ``helper_name``
    in a process of its own (see the module docstring)."""
    out: list[str] = []
    for rule in rules:
        m = _NODE_PREFIX.match(rule)
        if m is not None:
            if m["node"] != node_name:
                continue                      # addressed to another node of the process
            rule = m["rule"]
        if rule.partition(":=")[0] in _NAME_RULES:
            continue
        out.append(f"{helper_name}:{rule}" if m is not None else rule)
    return out


def helper_ros_args(argv: Sequence[str], node_name: str, helper_name: str) -> list[str]:
    """``--ros-args -r …`` for the helper's command line (empty when there is nothing to hand on)."""
    rules = rules_for_helper(remap_rules(argv), node_name, helper_name)
    return ["--ros-args", *(a for r in rules for a in ("-r", r))] if rules else []
