"""A missing optional dependency says what needs it and what to install."""

from __future__ import annotations

import sys

import pytest

from fieldscout._optional import require
from fieldscout.errors import MissingDependencyError


def test_a_missing_extra_names_the_extra_and_the_package(monkeypatch):
    monkeypatch.setitem(sys.modules, "folium", None)  # makes ``import folium`` fail
    with pytest.raises(MissingDependencyError) as err:
        require("folium", "a web map")
    assert str(err.value) == ("a web map needs folium, which is not installed: "
                              "pip install 'fieldscout[geo]' (or pip install folium)")
    assert (err.value.package, err.value.extra) == ("folium", "geo")


def test_a_missing_package_outside_the_extras_is_named_alone():
    pattern = r"^reading it needs no_such_package_x, .*: pip install no_such_package_x$"
    with pytest.raises(MissingDependencyError, match=pattern):
        require("no_such_package_x", "reading it")


def test_an_installed_module_is_returned():
    assert require("json", "writing JSON").dumps([1]) == "[1]"
