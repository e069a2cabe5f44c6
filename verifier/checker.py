"""The driver: one streaming pass that feeds a trace's lines to the kernel and ground truth.

It owns everything that is not a rule about the Algorithm's run: reading lines (the
line-level part of invariant 1: strict JSON, typed records, ``seq`` without gaps, the
end record, no blank line, nothing after the end), stopping the semantic checks at a
line it cannot read, the notes, the violation cap, and the report.  Per event it runs

    kernel.check(st, ev)            invariants 1-10      (verifier.kernel)
    truth.check_event(tr, st, ev)   invariant 11         (verifier.truth)
    kernel.advance(st, ev)          the one state transition

and at the end ``truth.check_claim``.  Nothing is patched or guessed.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from typing import Any

from graspcert.verifier import kernel, truth
from graspcert.verifier.fields import FormatError
from graspcert.verifier.header import ENDS_SEMANTICS, check_header
from graspcert.verifier.kernel import Bad, State
from graspcert.verifier.lattice import Point
from graspcert.verifier.records import (
    UnusableTrace,
    open_header,
    parse_line,
    type_event,
)
from graspcert.verifier.report import MAX_VIOLATIONS, Report, Violation, trim
from graspcert.verifier.world.spec import type_header_and_world

# a first line as TOML starts: a comment, a [table], or a key = value
_TOMLISH = re.compile(r"""^\s*(#|\[|[A-Za-z0-9_."'-]+\s*=)""")

class Checker:
    """Feed it the lines of a trace in order; :meth:`finish` gives the :class:`Report`."""

    def __init__(self, *, world: bool = True) -> None:
        self.use_world = world
        self.violations: list[Violation] = []
        self.extra_violations = 0
        self.notes: list[str] = []
        self.header: dict[str, Any] | None = None
        self.st: State | None = None
        self.truth: truth.Truth | None = None
        self.line_no = 0
        self.events = 0
        self.expect_seq = 1
        self.semantic = True
        self.blank_at: int | None = None
        self.ended = False
        self.claim: str | None = None
        self.end_seq: int | None = None

    # ------------------------------------------------------------------ reporting

    def add(self, bad: Bad, ev: dict[str, Any] | None = None) -> None:
        """Record a violation; the first one carries its context."""
        if len(self.violations) >= MAX_VIOLATIONS:
            self.extra_violations += 1
            return
        point = bad.point
        context = self.context(ev, point) if not self.violations else None
        self.violations.append(Violation(bad.invariant, bad.seq, bad.message,
                                         None if point is None else list(point), context,
                                         bad.check))

    def take(self, items: Iterable[Bad | str], ev: dict[str, Any] | None = None) -> None:
        """Violations and notes, in the order they come."""
        for item in items:
            if isinstance(item, str):
                self.notes.append(item)
            else:
                self.add(item, ev)

    def context(self, ev: dict[str, Any] | None, point: Point | None) -> dict[str, Any]:
        """What the first violation shows beside its message: the event and the state."""
        ctx: dict[str, Any] = {}
        if ev is not None:
            ctx["event"] = trim(ev)
        st = self.st
        if st is None:
            return ctx
        ctx["robot"] = list(st.position)
        ctx["q_T"] = None if st.q_t is None else list(st.q_t)
        ctx["B_T"] = trim([list(p) for p in st.targets.live()])
        known = list(st.known)
        if point is not None and len(point) == st.lat.n:
            known.sort(key=lambda q: (max(abs(a - b) for a, b in zip(q, point, strict=True)), q))
        else:
            known.sort()
        ctx["known_forbidden"] = {"count": len(st.known),
                                  "nearest" if point is not None else "first":
                                  [list(p) for p in known[:12]]}
        if st.plan is not None:
            ctx["plan"] = {"robot_at_step": st.at_step,
                           "path": trim([list(p) for p in st.plan])}
        return ctx

    # ------------------------------------------------------------------ lines

    def feed(self, line: str) -> None:
        """One line of the trace (with or without its newline)."""
        self.line_no += 1
        if self.line_no == 1:
            self._start(line)
            return
        if not line.strip():
            if self.blank_at is None:
                self.blank_at = self.line_no
            return
        if self.blank_at is not None:
            self.add(Bad("format", None, f"line {self.blank_at}: blank line (one JSON object "
                         "per line)", None, "blank-line"))
            self.blank_at = None
        self.events += 1
        try:
            rec = parse_line(line)
        except FormatError as e:
            self._unreadable(f"line {self.line_no}: {e}")
            return
        self.event(rec, bools="true" in line or "false" in line)

    def undecodable(self, why: str) -> None:
        """The next line cannot be decoded (not UTF-8)."""
        self.line_no += 1
        if self.line_no == 1:
            raise UnusableTrace(f"line 1: {why}")
        self.events += 1
        self._unreadable(f"line {self.line_no}: {why}")

    def broken(self, why: str) -> None:
        """The input stream broke (corrupt gzip, read error) before the next line."""
        if self.line_no == 0:
            raise UnusableTrace(f"line 1: {why}")
        self._unreadable(f"line {self.line_no + 1}: {why}")

    def _unreadable(self, message: str, rec: Any = None) -> None:
        seq = rec.get("seq") if isinstance(rec, dict) else None
        at = seq if type(seq) is int and seq >= 1 else self.expect_seq
        self.add(Bad("format", at, message, None, "unreadable-line"),
                 rec if isinstance(rec, dict) else None)
        self.expect_seq = at + 1
        self._stop_semantics(message)

    def _stop_semantics(self, why: str) -> None:
        if self.semantic:
            self.semantic = False
            self.notes.append(f"semantic checks stopped at {why.split(':')[0]}: the rest of the "
                              "trace was read for its format only")

    def _start(self, line: str) -> None:
        if not line.strip():
            raise UnusableTrace("empty input, not a trace")
        try:
            rec = parse_line(line)
        except FormatError as e:
            hint = ("; it looks like TOML, such as a scenario file: run a scenario with "
                    "graspcert run, then verify the trace that writes" if _TOMLISH.match(line)
                    else "")
            raise UnusableTrace(f"line 1: {e}{hint}") from None
        self.header = open_header(rec)
        hdr, spec, problems = type_header_and_world(
            rec, bools="true" in line or "false" in line)
        for p in problems:
            self.add(Bad("format", None, f"header: {p}", None, "header"))
        if hdr is None:
            self._stop_semantics("the header: X cannot be read")
            return
        self.st = st = kernel.start(hdr)
        self.truth, opened = truth.open_world(hdr, spec, st.lat, self.use_world)
        self.take(opened)
        usable = True
        for bad in check_header(st):
            usable = usable and bad.check not in ENDS_SEMANTICS
            self.add(bad)
        if self.truth is not None:
            self.take(truth.check_header(self.truth, st))
        if not usable:
            self._stop_semantics("the header: its stencil or lattice cannot be used")

    # ------------------------------------------------------------------ events

    def event(self, rec: Any, *, bools: bool = True) -> None:
        """Check one parsed event record, then apply it (``bools``: see
        :func:`graspcert.verifier.fields.points`)."""
        st = self.st
        if self.ended:
            seq = rec.get("seq") if isinstance(rec, dict) else None
            self.add(Bad("format", seq if type(seq) is int else None,
                         "an event after the end record", None, "after-end"),
                     rec if isinstance(rec, dict) else None)
        if st is None:
            self._format_only(rec)
            return
        try:
            ev = type_event(rec, st.lat.n, bools=bools)
        except FormatError as e:
            self._unreadable(f"line {self.line_no}: {e}", rec)
            return
        self._check_seq(ev["seq"], rec)
        if ev["type"] == "end":
            self.ended = True
            self.claim = ev["claim"]
            self.end_seq = ev["seq"]
        if not self.semantic:
            return
        for bad in kernel.check(st, ev):
            self.add(bad, rec)
        if self.truth is not None:
            for bad in truth.check_event(self.truth, st, ev):
                self.add(bad, rec)
        kernel.advance(st, ev)

    def _format_only(self, rec: Any) -> None:
        """Without a usable header only the sequence and the end record can be checked."""
        if isinstance(rec, dict) and type(rec.get("seq")) is int:
            self._check_seq(rec["seq"], rec)
            if rec.get("type") == "end":
                self.ended = True

    def _check_seq(self, seq: int, rec: dict[str, Any]) -> None:
        """Invariant 1, ``seq``: each event's seq is the previous one's plus one."""
        if seq != self.expect_seq:
            self.add(Bad("format", seq, f"seq {seq} where {self.expect_seq} was due (events are "
                         "numbered 1, 2, 3, ... without gaps)", None, "seq"), rec)
        self.expect_seq = seq + 1

    def finish(self) -> Report:
        """End of input: a trace without its end record is truncated; else the claim's truth."""
        if self.line_no == 0:
            raise UnusableTrace("empty input, not a trace")
        if not self.ended:
            self.add(Bad("format", None, f"no end record after {self.events} events: the trace "
                         "is truncated and proves nothing", None, "truncated"))
        elif (self.semantic and self.st is not None and self.truth is not None
              and self.claim is not None):
            self.take(truth.check_claim(self.truth, self.st, self.claim, self.end_seq))
        if self.truth is not None:
            self.notes.extend(truth.final_notes(self.truth))
        if self.extra_violations:
            self.notes.append(f"{self.extra_violations} more violations not listed")
        return Report(not self.violations, self.violations, self.events, self.header,
                      self.notes, self.truth is not None)
