"""Scenario YAML read on libyaml's parser against PyYAML's Python parser, the reference it stands in for."""

from __future__ import annotations

from typing import Any

import pytest
import yaml
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from baloco.exceptions import ScenarioError
from baloco.model import yaml12
from builders import examples

pytestmark = pytest.mark.skipif(not yaml.__with_libyaml__, reason="PyYAML built without libyaml")

_SCALARS = (
    st.none()
    | st.booleans()
    | st.integers(-(10**12), 10**12)
    | st.floats(allow_nan=False)
    | st.text(st.characters(codec="utf-8", exclude_categories=("Cs", "Cc")), max_size=12)
)
_KEYS = st.text(st.characters(codec="utf-8", exclude_categories=("Cs", "Cc")), min_size=1, max_size=8)
_DOCUMENTS = st.recursive(
    _SCALARS, lambda inner: st.lists(inner, max_size=4) | st.dictionaries(_KEYS, inner, max_size=4), max_leaves=20
)


def _outcome(text: str) -> tuple[str, Any]:
    try:
        return "value", yaml12.read_yaml(text, "t.yaml")
    except ScenarioError as error:
        return "error", str(error)


def _is_syntax_error(outcome: tuple[str, Any]) -> bool:
    return outcome[0] == "error" and "expected valid YAML" in outcome[1]


def _python_outcome(text: str) -> tuple[str, Any]:
    with pytest.MonkeyPatch.context() as patched:
        patched.setattr(yaml12, "_LOADER", yaml12.PythonLoader)
        return _outcome(text)


@settings(max_examples=examples(200))
@given(_DOCUMENTS, st.sampled_from([True, False, None]))
def test_dumped_documents_read_to_the_python_parsers_values(document: Any, flow: bool | None) -> None:
    """Any document PyYAML writes, in block, flow or mixed style, reads to the same value on libyaml's parser as
    on PyYAML's Python parser, or is refused with the same message (a YAML 1.1 writer leaves ``0E0`` unquoted,
    a number key in YAML 1.2)."""
    text = yaml.safe_dump(document, default_flow_style=flow, allow_unicode=True)
    expected = _python_outcome(text)
    assert _outcome(text) == expected


@settings(max_examples=examples(300))
@given(
    _DOCUMENTS,
    st.lists(
        st.tuples(st.integers(0, 10**6), st.sampled_from([*":-[]{},?&*!|>'\"#%@\t\n \x00\\", "\ud800"])),
        min_size=1,
        max_size=4,
    ),
)
def test_edited_documents_are_read_or_refused_as_the_python_parser_does(
    document: Any, edits: list[tuple[int, str]]
) -> None:
    """A document with YAML's special characters inserted is refused with the Python parser's message, or read to
    its value, whichever parser reads it first; the one difference allowed is libyaml's parsing a document that
    the Python scanner refuses (a tab as a separator, which YAML 1.2 allows), whose value is then read or refused
    by baloco's own checks."""
    text = yaml.safe_dump({"walk": document}, default_flow_style=False, allow_unicode=True)
    for position, character in edits:
        at = position % (len(text) + 1)
        text = text[:at] + character + text[at:]
    expected = _python_outcome(text)
    got = _outcome(text)
    assume(not (_is_syntax_error(expected) and not _is_syntax_error(got)))
    assert got == expected


def test_a_nesting_libyaml_refuses_is_refused_at_baloco_s_limit_with_its_key() -> None:
    """A document nested beyond libyaml's own limit (1000 levels) is refused where the Python parser refuses it:
    at :data:`~baloco.model.yaml12.MAX_DEPTH` levels, naming the key."""
    kind, message = _outcome("walk:\n  x: " + "[" * 2000 + "]" * 2000 + "\n")
    assert kind == "error" and message.startswith("t.yaml: walk.x") and f"at most {yaml12.MAX_DEPTH} nested" in message
