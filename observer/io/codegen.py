"""Compile small generated functions (fixed frame layouts unrolled into straight-line Python).

The 800 Hz path decodes five or six frames a tick; a loop over ``zip(raw, scales, offsets,
ranges)`` costs about 0.25 us a signal in CPython, unrolled code with the constants inlined about
a quarter of that. Like ``collections.namedtuple`` and ``dataclasses``, the source is generated
from data (here the DBC via cantools) and compiled once; it is registered with ``linecache`` so
tracebacks and ``inspect.getsource`` show it. Constants are written with ``repr`` (exact for
floats), so the arithmetic is the same IEEE operations as the generic code it replaces; tests
check every generated function against cantools.
"""
from __future__ import annotations

import itertools
import linecache
from typing import Any, Callable

_counter = itertools.count()


_cache: dict[tuple, Callable] = {}
_CACHE_MAX = 1024


def compile_function(name: str, source: str, namespace: dict[str, Any]) -> Callable:
    """Compile ``source`` (defining ``name``) with the given globals; returns the function.

    The same source with the same namespace objects gives the same function (a TickAssembler per
    log, e.g. in offline runs, does not recompile its frames). The key holds object ids; the cached
    function's globals keep those objects alive, so an id cannot be reused while it is cached.
    """
    key = (name, source, tuple(sorted((k, id(v)) for k, v in namespace.items())))
    fn = _cache.get(key)
    if fn is not None:
        return fn
    filename = f"<motobs generated {name} #{next(_counter)}>"
    code = compile(source, filename, "exec")
    ns = dict(namespace)
    exec(code, ns)
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    fn = ns[name]
    fn.__source__ = source
    if len(_cache) < _CACHE_MAX:
        _cache[key] = fn
    return fn


def literal(x: float | int) -> str:
    """Exact Python literal of a number (parenthesised: safe after any operator)."""
    if isinstance(x, float):
        if x != x or x in (float("inf"), float("-inf")):
            raise ValueError(f"no literal for non-finite {x!r}")
        return f"({x!r})"
    return f"({int(x)!r})"
