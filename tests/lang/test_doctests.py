"""The doctests of the sbl_lang modules run (issue 2): their examples are part of the docs."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import sbl_lang

MODULES = ["sbl_lang"] + [f"sbl_lang.{m.name}" for m in pkgutil.iter_modules(sbl_lang.__path__)]


@pytest.mark.parametrize("name", MODULES)
def test_doctests_of(name: str) -> None:
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0


def test_the_language_modules_have_doctests() -> None:
    attempted = {
        name: doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS).attempted
        for name in MODULES
    }
    for name in (
        "sbl_lang",
        "sbl_lang.parser",
        "sbl_lang.printer",
        "sbl_lang.terms",
        "sbl_lang.errors",
    ):
        assert attempted[name] > 0, name
