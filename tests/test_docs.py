"""What the docs cite exists: every test file and test named, every source module and example."""

from __future__ import annotations

import re

from helpers import ROOT

DOCS = [ROOT / "README.md", ROOT / "robots" / "planar3" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
CITED_FILE = re.compile(r"`((?:tests|src|examples|benchmarks)/[\w/.-]+\.(?:py|toml))(?:::(\w+))?")
CITED_TEST = re.compile(r"`(test_\w+\.py)::(\w+)")


def test_every_cited_file_and_test_exists() -> None:
    missing = []
    for doc in DOCS:
        text = doc.read_text()
        for path, test in CITED_FILE.findall(text):
            target = ROOT / path
            if not target.is_file():
                missing.append(f"{doc.name}: {path}")
            elif test and not re.search(rf"^(async )?def {test}\(", target.read_text(), re.M):
                missing.append(f"{doc.name}: {path}::{test}")
        for name, test in CITED_TEST.findall(text):  # a test cited by file name alone
            files = list((ROOT / "tests").rglob(name))
            if not any(re.search(rf"^def {test}\(", f.read_text(), re.M) for f in files):
                missing.append(f"{doc.name}: {name}::{test}")
    assert missing == []
