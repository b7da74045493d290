"""The compiled backend's tests share one cache folder per session, so each closed loop compiles once."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session", autouse=True)
def compile_cache(tmp_path_factory: pytest.TempPathFactory):
    with pytest.MonkeyPatch.context() as patch:
        folder = tmp_path_factory.mktemp("pinforce-cache")
        patch.setenv("PINFORCE_CACHE_DIR", str(folder))
        yield folder
