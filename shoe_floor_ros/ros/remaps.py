"""The remap rules of a process's ROS arguments, handed on to a process it starts for a node.

A node that starts a helper process for part of its work (the fused ``alert_chain`` and its
model process, ``nodes/alert_chain_models.py``) gives it its own name and namespace; for the
helper's topics to land where the node's do, it also needs the node's topic remaps
(``--ros-args -r <from>:=<to>``, from the command line or the graph file's ``remaps``). Rule
syntax as rcl's: ``[<node name>:]<from>:=<to>``; a rule without a node prefix applies to every
node of the process, one prefixed with the node's name is re-addressed to the helper, one for
another node is not handed on, and the ``__node`` / ``__name`` / ``__ns`` rules are not either
(the helper is named explicitly). The rules are read from the process's command line
(``sys.argv``, as ``shoe-floor graph`` and ``ros2 run`` give them), not from arguments a
program passed to ``rclpy.init`` or a ``Node``'s ``cli_args``.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

REMAP_FLAGS = ("-r", "--remap")
#: a node-name prefix: a valid node name followed by ':' that starts neither '://' (a
#: ``rostopic://`` URL) nor ':=' (then the name is the rule's topic: ``alerts:=/x``)
_NODE_PREFIX = re.compile(r"^(?P<node>[A-Za-z_][A-Za-z0-9_]*):(?![/=])(?P<rule>.+)$")
NAME_RULES = ("__node", "__name", "__ns")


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


def split_rule(rule: str) -> tuple[str | None, str, str]:
    """``[<node>:]<from>:=<to>`` -> (node or None, from, to); from and to are "" if there is no
    ``:=``."""
    m = _NODE_PREFIX.match(rule)
    body = rule if m is None else m["rule"]
    lhs, sep, rhs = body.partition(":=")
    return (None if m is None else m["node"]), (lhs if sep else ""), rhs


def rules_for_helper(rules: Sequence[str], node_name: str, helper_name: str,
                     node_fqn: str = "") -> list[str]:
    """``rules`` of node ``node_name``'s process as they apply to a helper node ``helper_name``
    in a process of its own (see the module docstring). A private name (``~``, ``~/x``) on
    either side means the node's: it is written out as ``node_fqn`` (``/left/alert_chain``),
    which in the helper would mean the helper's own (a rule with one is not handed on without
    ``node_fqn``)."""
    out: list[str] = []
    for rule in rules:
        node, lhs, rhs = split_rule(rule)
        if (node is not None and node != node_name) or not lhs or lhs in NAME_RULES:
            continue            # addressed to another node of the process, malformed, or a name
        sides = [lhs, rhs]
        for k, side in enumerate(sides):
            if side == "~" or side.startswith("~/"):
                if not node_fqn:
                    break
                sides[k] = node_fqn.rstrip("/") + side[1:]
        else:
            rule = ":=".join(sides)
            out.append(f"{helper_name}:{rule}" if node is not None else rule)
    return out


def helper_ros_args(argv: Sequence[str], node_name: str, helper_name: str,
                    node_fqn: str = "") -> list[str]:
    """``--ros-args -r …`` for the helper's command line (empty when there is nothing to hand on)."""
    rules = rules_for_helper(remap_rules(argv), node_name, helper_name, node_fqn)
    return ["--ros-args", *(a for r in rules for a in ("-r", r))] if rules else []
