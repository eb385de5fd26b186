"""The bulk read writes retyped values as JSON text itself (``yaml_lines._json_literal``): the
text must be what ``json.dumps`` writes and read back as the same value."""

from __future__ import annotations

import json
import math

from hypothesis import given
from hypothesis import strategies as st

from actgen.loaders.yaml_lines import _json_literal


@given(st.one_of(st.none(), st.booleans(), st.integers(), st.floats(allow_nan=True, allow_infinity=True)))
def test_a_literal_is_what_json_writes_and_reads_back(value):
    text = _json_literal(value)
    assert text == json.dumps(value)
    back = json.loads(text)
    assert back.__class__ is value.__class__
    assert (math.isnan(back) and math.isnan(value)) if isinstance(value, float) and math.isnan(value) else back == value


def test_text_and_dates_are_left_to_the_item_by_item_pass():
    import datetime

    assert _json_literal("0.5") is None
    assert _json_literal(datetime.date(2026, 12, 17)) is None
