"""A failure reason as a campaign shows it: one line, cut at a word, never mid-word."""

from __future__ import annotations


def clip(text: str, limit: int) -> str:
    """``text`` on one line (its runs of white space made single spaces) and at most
    ``limit`` characters: when longer, cut at the last space before the limit (or at the
    limit when the text has no space in its second half), with "…" in place of the rest."""
    line = " ".join(text.split())
    if len(line) <= limit:
        return line
    head = line[:max(1, limit - 1)]
    at = head.rfind(" ")
    if at > len(head) // 2:
        head = head[:at]
    return head.rstrip(" ,;:") + "…"
