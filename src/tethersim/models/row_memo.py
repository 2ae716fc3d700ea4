"""Quantities computed once per output row.

A model's `observables(t, y)` reads the same things through several paths: the law's
input, the reel state, the geometry, each observable's own helper. Inside
`with self.output_row(t, y):` a helper that asks `self.once(name, t, y, compute)`
computes its value at the first call and returns the same object after it; outside
a row (the right-hand side, events) it just computes. The values are the same
objects, so the row is the same bits as without the memo; nothing is kept after the
row, so a state changed in place is read afresh.
"""
from __future__ import annotations

from contextlib import contextmanager


class RowMemo:
    _instant = None  # (t, y, {name: value}) while a row is computed

    @contextmanager
    def output_row(self, t, y):
        self._instant = (t, y, {})
        try:
            yield
        finally:
            self._instant = None

    def once(self, name, t, y, compute):
        """compute(), or its value already computed at this (t, y) in this row (t None:
        a quantity of the state alone)."""
        instant = self._instant
        if instant is None or instant[1] is not y or (t is not None and instant[0] != t):
            return compute()
        memo = instant[2]
        if name not in memo:
            memo[name] = compute()
        return memo[name]
