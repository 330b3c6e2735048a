"""YAML with libyaml's C emitter/parser when PyYAML has it (much faster: docs/performance.md),
else the pure-Python safe dumper/loader; the two produce the same documents.

:func:`load_bounded` is the loader for text from users and files: before anything is built it
reads the event stream (flat, no recursion) and refuses a document that is too large, nested
too deep, or whose aliases would expand to too many nodes (a "billion laughs" bomb) or refer
to themselves; each refusal is one line naming the source and the limit.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import yaml

_Dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
#: the safe loader class to subclass (libyaml's C parser when available); typed as the
#: pure-Python class, whose interface libyaml's mirrors
if TYPE_CHECKING:
    SafeLoader = yaml.SafeLoader
else:
    SafeLoader = _Loader

#: default limits of :func:`load_bounded`
MAX_BYTES = 4 * 1024 * 1024      # characters of the document
MAX_NODES = 200_000              # scalars + collections after expanding every alias
MAX_DEPTH = 64                   # nesting of mappings/sequences


def safe_dump(data, **kw) -> str:
    return yaml.dump(data, Dumper=_Dumper, **kw)


def safe_load(text):
    """Trusted text only (e.g. what this package wrote); user input: :func:`load_bounded`."""
    return yaml.load(text, Loader=_Loader)


def check_events(text: str, loader=yaml.SafeLoader, *, max_nodes: int = MAX_NODES,
                 max_depth: int = MAX_DEPTH) -> str | None:
    """Why ``text`` must not be constructed (one phrase), or None if within the limits.

    Walks the parser's events once, keeping the expanded size of every anchored node, so an
    alias costs what it would expand to, without expanding anything. YAML syntax errors
    raise :class:`yaml.YAMLError` as the parser reports them."""
    sizes: dict[str, int] = {}     # anchor -> expanded node count (complete nodes only)
    open_anchors: set[str] = set()
    stack: list[list] = [[0, None]]  # [count, anchor] per open collection
    for ev in yaml.parse(text, Loader=loader):
        if isinstance(ev, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            if len(stack) > max_depth:
                line = ev.start_mark.line + 1 if ev.start_mark else "?"
                return f"nested deeper than {max_depth} levels (line {line})"
            if ev.anchor:
                open_anchors.add(ev.anchor)
            stack.append([1, ev.anchor])
            continue
        if isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            count, anchor = stack.pop()
            if anchor:
                sizes[anchor] = count
                open_anchors.discard(anchor)
            stack[-1][0] += count
        elif isinstance(ev, yaml.ScalarEvent):
            if ev.anchor:
                sizes[ev.anchor] = 1
            stack[-1][0] += 1
        elif isinstance(ev, yaml.AliasEvent):
            line = ev.start_mark.line + 1 if ev.start_mark else "?"
            if ev.anchor in open_anchors:
                return f"alias *{ev.anchor} refers to the node that contains it (line {line})"
            stack[-1][0] += sizes.get(ev.anchor or "", 1)   # an alias always names one
        else:
            continue
        if any(frame[0] > max_nodes for frame in stack):
            return (f"aliases and nodes expand to more than {max_nodes:,} values (an alias "
                    f"bomb?)")
    return None


def load_bounded(text: str, source: str, error: type[Exception], *, loader=None,
                 max_bytes: int = MAX_BYTES, max_nodes: int = MAX_NODES,
                 max_depth: int = MAX_DEPTH):
    """Parse ``text`` from ``source`` (a file name, ``--set ...``) within the limits.

    Raises ``error`` (one line naming ``source``) for a document over a limit; YAML syntax
    errors raise :class:`yaml.YAMLError` for the caller to word."""
    loader = loader or _Loader
    if len(text) > max_bytes:
        raise error(f"{source}: {len(text):,} characters, more than the {max_bytes:,} "
                    f"allowed for a YAML document")
    why = check_events(text, loader, max_nodes=max_nodes, max_depth=max_depth)
    if why is not None:
        raise error(f"{source}: YAML refused: {why}")
    return yaml.load(text, Loader=loader)  # noqa: S506 - a safe loader (the callers' own)
