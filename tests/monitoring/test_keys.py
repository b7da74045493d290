"""The [monitor], [passivity] and [adaptation] tables: defaults, checks, listing."""

from __future__ import annotations

import pytest

from pinforce.errors import ScenarioError
from pinforce.monitoring.keys import TABLES
from pinforce.scenario.listing import list_types
from pinforce.schema import check_table


def test_every_table_is_off_by_default_and_checked() -> None:
    for name, keys in TABLES.items():
        assert check_table(keys, {}, name).enabled is False
    with pytest.raises(ScenarioError, match="unknown key 'monitor"):
        check_table(TABLES["monitor"], {"windw": 0.1}, "monitor")
    with pytest.raises(ScenarioError, match="rate must be"):
        check_table(TABLES["adaptation"], {"rate": -1.0}, "adaptation")


def test_pinforce_types_lists_the_tables_and_the_estimators() -> None:
    text = list_types(["monitor", "passivity", "adaptation"])
    assert "[monitor]" in text and "[passivity]" in text and "[adaptation]" in text
    assert 'estimator "normal"' in text and 'estimator "matrix"' in text
