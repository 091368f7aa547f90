"""The category specs of every bundled task hold in an unperturbed run on talos."""

from __future__ import annotations

import pytest

from tests._category_specs import broken_category_specs


@pytest.mark.slow
def test_every_category_spec_holds_unperturbed_on_talos() -> None:
    assert broken_category_specs("talos") == []
