"""Malformed input: unusable input exits 2 with exactly one line on stderr, never a traceback.

The command runs in a subprocess, as a user would run it.  A broken line *after* a
valid header is not unusable input but a forged or damaged trace: REJECTED (exit 1)
with a "format" violation naming the line.
"""

from __future__ import annotations

import gzip
import json
import random
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import graspcert
from graspcert import scenarios, verifier
from tests.support.traces import lines, produce, verify_cli


@pytest.fixture(scope="module")
def good(tmp_path_factory: pytest.TempPathFactory) -> list[dict[str, object]]:
    return produce(graspcert.load_scenario("two-link-reach"),
                   tmp_path_factory.mktemp("good") / "t.jsonl")


def header_with(good: list[dict[str, object]], **changes: object) -> str:
    return json.dumps({**good[0], **changes})


def _write(tmp_path: Path, name: str, content: bytes | str) -> Path:
    p = tmp_path / name
    if isinstance(content, str):
        p.write_text(content, "utf-8")
    else:
        p.write_bytes(content)
    return p


def _unusable_cases(good: list[dict[str, object]]) -> dict[str, bytes | str]:
    rng = random.Random(7)
    hdr = json.loads(header_with(good))
    huge = json.loads(header_with(good))
    huge["scenario"]["space"]["points"] = [10**30, 10**30]
    rest = "".join(x + "\n" for x in lines(good[1:]))
    return {
        "empty": b"",
        "only-newline": b"\n",
        "binary": bytes(rng.randrange(256) for _ in range(4000)),
        "binary-png": b"\x89PNG\r\n\x1a\n" + bytes(rng.randrange(256) for _ in range(500)),
        "corrupt-gzip": b"\x1f\x8b\x08\x00" + bytes(rng.randrange(256) for _ in range(300)),
        "invalid-json": '{"type": "header", "format": "graspcert-trace",\n',
        "json-array": "[1, 2, 3]\n",
        "json-string": '"header"\n',
        "json-null": "null\n",
        "nan": '{"type":"header","format":"graspcert-trace","version":NaN}\n',
        "wrong-type-version": header_with(good, version="1") + "\n" + rest,
        "bool-version": header_with(good, version=True) + "\n" + rest,
        "huge-version-float": '{"type":"header","format":"graspcert-trace","version":1e999}\n',
        "huge-version-int": '{"type":"header","format":"graspcert-trace","version":'
                            + "9" * 5000 + "}\n",
        "huge-lattice": json.dumps(huge) + "\n" + rest,
        "deep-array": "[" * 100_000 + "]" * 100_000 + "\n",
        "deep-object": '{"a":' * 50_000 + "1" + "}" * 50_000 + "\n",
        "missing-header": rest,
        "other-format": header_with(good, format="lrat") + "\n" + rest,
        "unknown-version": header_with(good, version=2) + "\n" + rest,
        "not-utf8": b"\xff\xfe" + json.dumps(hdr).encode("utf-16-le") + b"\n",
    }


CASES = ["empty", "only-newline", "binary", "binary-png", "corrupt-gzip", "invalid-json",
         "json-array", "json-string", "json-null", "nan", "wrong-type-version", "bool-version",
         "huge-version-float", "huge-version-int", "huge-lattice", "deep-array", "deep-object",
         "missing-header", "other-format", "unknown-version", "not-utf8"]


@pytest.mark.parametrize("case", CASES)
def test_unusable_input_exits_2_with_one_line(case: str, good: list[dict[str, object]],
                                              tmp_path: Path) -> None:
    cases = _unusable_cases(good)
    assert sorted(cases) == sorted(CASES)
    content = cases[case]
    p = _write(tmp_path, f"{case}.jsonl", content)
    res = verify_cli(str(p))
    assert res.returncode == 2, (res.stdout, res.stderr)
    err = res.stderr.splitlines()
    assert len(err) == 1, res.stderr
    assert err[0].startswith("graspcert-verify: error: ")
    assert "Traceback" not in res.stderr and res.stdout == ""
    with pytest.raises(verifier.UnusableTrace):
        verifier.check(p)


def test_missing_file_and_directory(tmp_path: Path) -> None:
    for target in (tmp_path / "nope.jsonl", tmp_path):
        res = verify_cli(str(target))
        assert res.returncode == 2
        assert len(res.stderr.splitlines()) == 1 and "Traceback" not in res.stderr


def test_a_scenario_given_as_trace_gets_a_hint() -> None:
    """A newcomer's slip: verify a scenario file instead of its trace."""
    res = verify_cli(str(scenarios.path("two-link-detour")))
    assert res.returncode == 2 and len(res.stderr.splitlines()) == 1
    assert "looks like TOML, such as a scenario file" in res.stderr
    assert "graspcert run" in res.stderr


def test_bad_command_line() -> None:
    for args in ([], ["--frobnicate", "x"]):
        res = verify_cli(*args)
        assert res.returncode == 2 and len(res.stderr.splitlines()) == 1


def test_json_mode_unusable(tmp_path: Path) -> None:
    p = _write(tmp_path, "e.jsonl", b"")
    res = verify_cli("--json", str(p))
    assert res.returncode == 2 and len(res.stderr.splitlines()) == 1
    assert json.loads(res.stdout)["status"] == "UNUSABLE"


@pytest.mark.parametrize("bad", [
    "garbage",
    "[1,2]",
    '{"seq": 1, "type": "select", "target": [1e999, 2], "index": 0, "n_bt": 3}',
    '{"seq": 1, "type": "select", "target": [' + "9" * 5000 + ', 2], "index": 0, "n_bt": 3}',
    '{"seq": 1, "type": "select", "target": [1, 2], "index": 0, "n_bt": 3, "n_bt": 3}',
    "[" * 100_000 + "]" * 100_000,
    '{"seq": 1, "type": "teleport"}',
    '{"seq": "1", "type": "select", "target": [33, 43], "index": 0, "n_bt": 3}',
])
def test_malformed_line_after_header_is_rejected(bad: str, good: list[dict[str, object]],
                                                 tmp_path: Path) -> None:
    text = lines(good)
    text.insert(1, bad)
    p = _write(tmp_path, "t.jsonl", "\n".join(text) + "\n")
    res = verify_cli(str(p))
    assert res.returncode == 1, res.stderr
    assert res.stdout.startswith("REJECTED") and "Traceback" not in res.stderr
    assert "format at seq 1: line 2" in res.stderr


def test_undecodable_and_blank_lines_after_header(good: list[dict[str, object]],
                                                  tmp_path: Path) -> None:
    text = "\n".join(lines(good)).encode()
    first, rest = text.split(b"\n", 1)
    p = _write(tmp_path, "t.jsonl", first + b"\n\xff\xfe\xfd\n" + rest + b"\n")
    report = verifier.check(p)
    assert not report.accepted and report.violations[0].invariant == "format"
    assert "not UTF-8" in report.violations[0].message
    blank = _write(tmp_path, "b.jsonl", first + b"\n\n" + rest + b"\n\n\n")
    report = verifier.check(blank)
    assert [v.check for v in report.violations] == ["blank-line"]


def test_gzip_cut_short_is_rejected(good: list[dict[str, object]], tmp_path: Path) -> None:
    data = gzip.compress(("\n".join(lines(good)) + "\n").encode(), mtime=0)
    p = _write(tmp_path, "t.jsonl.gz", data[: len(data) - 30])
    res = verify_cli(str(p))
    assert res.returncode in (1, 2) and "Traceback" not in res.stderr
    if res.returncode == 2:
        assert len(res.stderr.splitlines()) == 1


@pytest.mark.parametrize("where", [0.3, 0.5, 0.7, 0.9])
def test_a_damaged_byte_in_gzip_is_one_line(tmp_path: Path, where: float) -> None:
    """A flipped byte inside the deflate data garbles every later line; gzip tells only
    at its CRC, so the verifier decompresses first and says it once (issue 22: it was
    one violation per garbled line, 30 on this trace)."""
    text = (Path(__file__).resolve().parents[2] / "traces" / "examples" /
            "four-joint-maze.jsonl").read_bytes()
    data = bytearray(gzip.compress(text, mtime=0))
    data[int(len(data) * where)] ^= 0x40
    p = _write(tmp_path, "t.jsonl.gz", bytes(data))
    res = verify_cli(str(p))
    assert res.returncode == 2, res.stdout + res.stderr
    assert len(res.stderr.splitlines()) == 1 and "corrupt gzip data" in res.stderr
    assert "Traceback" not in res.stderr


def test_header_only_is_truncated(good: list[dict[str, object]], tmp_path: Path) -> None:
    p = _write(tmp_path, "h.jsonl", lines(good)[0] + "\n")
    res = verify_cli(str(p))
    assert res.returncode == 1 and "truncated" in res.stderr


def test_incomplete_header_is_rejected_not_unusable(good: list[dict[str, object]],
                                                    tmp_path: Path) -> None:
    hdr = json.loads(header_with(good))
    del hdr["stencil"]
    text = [json.dumps(hdr), *lines(good[1:])]
    p = _write(tmp_path, "h.jsonl", "\n".join(text) + "\n")
    res = verify_cli(str(p))
    assert res.returncode == 1 and "header.stencil: missing" in res.stderr


def test_several_traces_exit_precedence(good: list[dict[str, object]], tmp_path: Path) -> None:
    ok = _write(tmp_path, "ok.jsonl", "\n".join(lines(good)) + "\n")
    bad = _write(tmp_path, "bad.jsonl", "\n".join(lines(good[:-1])) + "\n")
    empty = _write(tmp_path, "empty.jsonl", b"")
    assert verify_cli(str(ok), str(ok)).returncode == 0
    assert verify_cli(str(ok), str(bad)).returncode == 1
    res = verify_cli(str(bad), str(empty), str(ok))
    assert res.returncode == 2
    assert res.stdout.count("ACCEPTED") == 1 and res.stdout.count("REJECTED") == 1


def _paths(o: object, path: tuple[object, ...] = ()) -> list[tuple[object, ...]]:
    out = [path] if path else []
    if isinstance(o, dict):
        for k, v in o.items():
            out += _paths(v, (*path, k))
    elif isinstance(o, list):
        for i, v in enumerate(o):
            out += _paths(v, (*path, i))
    return out


JUNK: list[object] = [0, 1, -1, 2, 10**20, -(10**30), 1.5, None, True, "x", [], [0], [0, 0],
                      [[0, 0]], {}, 60, 61]


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_arbitrary_corruption_never_crashes(good: list[dict[str, object]],
                                            data: st.DataObject) -> None:
    """Any field of any record set to junk, or deleted: a verdict, never an exception."""
    recs = json.loads(json.dumps(good))
    for _ in range(data.draw(st.integers(1, 3))):
        i = data.draw(st.integers(0, len(recs) - 1))
        paths = _paths(recs[i])
        path = data.draw(st.sampled_from(paths))
        holder: Any = recs[i]
        for k in path[:-1]:
            holder = holder[k]
        if data.draw(st.booleans()):
            holder[path[-1]] = data.draw(st.sampled_from(JUNK))
        elif isinstance(holder, dict):
            del holder[path[-1]]
    try:
        report = verifier.check_lines(lines(recs))
    except verifier.UnusableTrace:
        return
    assert all("\n" not in v.message for v in report.violations)
    json.dumps(report.as_dict())


@pytest.mark.parametrize("text", [
    '{"a": 1}', '{"a": 1}\n', '{"a": 1}\r\n', ' {"a": 1}', '\t{"a": 1}\n', '{"a": 1} ',
    '{"a": 1}\n\n', '{"a": 1}\x0c', '{"a": 1} x', '{"a": 1}{"b": 2}', '[1, 2]', '7',
    '{"a": 1, "a": 2}', '{"a": NaN}', '{"a": -Infinity}', '[1,', '', '\n', '"x"',
    '{"a": 1e999999}', '{"a": ' + '9' * 5000 + '}', '[' * 100_000 + ']' * 100_000])
def test_a_line_reads_as_the_strict_decoder_reads_it(text: str,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """parse_line's scan without json's wrapper changes nothing: every line gives the
    value, or the FormatError message, that decoding it in full gives (leading and
    trailing whitespace, a second value, repeated keys, NaN, huge numbers, nesting)."""
    from graspcert.verifier import records

    def read() -> tuple[str, object]:
        try:
            return ("value", records.parse_line(text))
        except records.FormatError as e:
            return ("error", str(e))

    fast = read()

    def fails(t: str, i: int) -> tuple[object, int]:
        raise ValueError("the scan is off")

    monkeypatch.setattr(records, "_SCAN", fails)  # every line decoded in full
    assert fast == read()


def test_a_cut_string_is_named_once() -> None:
    """json says "Unterminated string starting at"; the message adds the column once."""
    from graspcert.verifier.records import FormatError, parse_line
    with pytest.raises(FormatError) as e:
        parse_line('{"seq": 1, "type": "sen')
    assert str(e.value) == "not valid JSON (Unterminated string starting at column 20)"
