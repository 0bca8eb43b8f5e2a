"""YAML input with limits: no duplicate keys, bounded alias expansion, bounded size.

:func:`load_yaml` is the one YAML reader of hri-formal (scenarios, AUV scenarios,
vehicle data). On top of ``yaml.safe_load`` it

- rejects a key that occurs twice in one mapping, naming the key and both lines;
- refuses documents whose aliases (``*name``) would expand to more than
  :data:`MAX_EXPANDED_NODES` nodes beyond the nodes written in the file (a "YAML bomb"),
  or that refer to themselves, before anything is built from them;
- reads at most :data:`~hri_formal.core.files.MAX_INPUT_BYTES` bytes, as UTF-8.

Every failure is a :class:`~hri_formal.errors.ScenarioError` naming the file and the line.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from hri_formal.core.files import MAX_INPUT_BYTES, read_text
from hri_formal.core.messages import clip, excerpt
from hri_formal.errors import ScenarioError

__all__ = ["load_yaml", "parse_yaml", "MAX_EXPANDED_NODES"]

#: Most nodes that aliases may add to a document when expanded.
MAX_EXPANDED_NODES = 1_000_000

_Loader: type[yaml.SafeLoader] = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _DuplicateKey(Exception):
    def __init__(self, key: str, first: int, second: int):
        self.key, self.first, self.second = key, first, second


class _StrictLoader(_Loader):  # type: ignore[misc, valid-type]
    """A safe loader that refuses duplicate keys."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            if isinstance(key_node, yaml.ScalarNode) and key_node.tag != "tag:yaml.org,2002:merge":
                key = self.construct_object(key_node, deep=deep)
                try:
                    if key in seen:
                        raise _DuplicateKey(
                            excerpt(key, 40), seen[key], key_node.start_mark.line + 1
                        )
                    seen[key] = key_node.start_mark.line + 1
                except TypeError:  # an unhashable key: the base class reports it
                    pass
        return super().construct_mapping(node, deep=deep)


def _expanded_size(root: yaml.Node) -> tuple[int, int]:
    """Return (nodes written, nodes after alias expansion); raise on a cycle or a bomb.

    A node object that occurs several times in the graph is an alias target; its size
    counts once per occurrence in the expanded size.
    """
    written: set[int] = set()
    size: dict[int, int] = {}
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    open_: set[int] = set()
    while stack:
        node, done = stack.pop()
        nid = id(node)
        if done:
            open_.discard(nid)
            total = 1
            for child in _children(node):
                total += size[id(child)]
                if total > 10 * MAX_EXPANDED_NODES:
                    total = 10 * MAX_EXPANDED_NODES  # saturate; it is refused anyway
            size[nid] = total
            continue
        if nid in size:
            continue
        if nid in open_:
            raise _Recursive(node)
        open_.add(nid)
        written.add(nid)
        stack.append((node, True))
        stack.extend((c, False) for c in _children(node) if id(c) not in size)
    return len(written), size[id(root)]


class _Recursive(Exception):
    def __init__(self, node: yaml.Node):
        self.node = node


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    return []


def parse_yaml(text: str, source: str) -> Any:
    """Parse YAML text with the limits of this module.

    Parameters
    ----------
    text : str
    source : str
        The file name, for messages.

    Returns
    -------
    Any
        The document (None for an empty one).

    Raises
    ------
    ScenarioError
    """
    loader = _StrictLoader(text)
    try:
        try:
            node = loader.get_single_node()
        except yaml.YAMLError as exc:
            raise ScenarioError(_yaml_message(exc), source) from None
        except RecursionError:
            raise ScenarioError("invalid YAML: nested too deeply", source) from None
        if node is None:
            return None
        try:
            # Without an anchor ('&name') there is no alias: nothing to expand.
            written, expanded = _expanded_size(node) if "&" in text else (0, 0)
        except _Recursive as rec:
            line = rec.node.start_mark.line + 1
            raise ScenarioError(
                f"invalid YAML: line {line}: an alias refers to the node that contains it",
                source,
            ) from None
        if expanded - written > MAX_EXPANDED_NODES:
            raise ScenarioError(
                f"invalid YAML: its aliases expand to more than {MAX_EXPANDED_NODES:,} "
                f"extra nodes ({written:,} written): refused",
                source,
            )
        try:
            return loader.construct_document(node)
        except _DuplicateKey as dup:
            raise ScenarioError(
                f"invalid YAML: duplicate key {dup.key} at lines {dup.first} and {dup.second}",
                source,
            ) from None
        except yaml.YAMLError as exc:
            raise ScenarioError(_yaml_message(exc), source) from None
        except RecursionError:
            raise ScenarioError("invalid YAML: nested too deeply", source) from None
    finally:
        loader.dispose()


def _yaml_message(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None)
    where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
    problem = str(getattr(exc, "problem", None) or exc)
    return f"invalid YAML: {where}{clip(problem, 300)}"


def load_yaml(path: str | Path, what: str = "file", max_bytes: int = MAX_INPUT_BYTES) -> Any:
    """Read a YAML file with the limits of this module (see :func:`parse_yaml`).

    Raises
    ------
    ScenarioError
        When the file cannot be read (:func:`~hri_formal.core.files.read_text`) or parsed.
    """
    return parse_yaml(read_text(path, what, max_bytes=max_bytes), str(path))
